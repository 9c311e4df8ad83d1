#include "arrays.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>

#include "manipcd/core/error.h"

namespace manipcd::python {

namespace {

// NPY_ARRAY_ALIGNED: a misaligned float64 buffer (a view into a packed record, say) is converted
// too, so that the checker only ever reads aligned doubles.
constexpr int kAligned = 0x0100;
using Float64Array = py::array_t<double, py::array::c_style | py::array::forcecast | kAligned>;

std::atomic<std::uint64_t> g_batch_copies{0};

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

std::string dtypeText(const py::array& a) { return py::str(a.dtype()).cast<std::string>(); }

void requireFloat(const py::array& a, const std::string& what) {
  if (a.dtype().kind() != 'f')
    fail(what, "dtype " + dtypeText(a) +
                   " is not a floating-point type; pass float64 values (radians / metres)");
}

}  // namespace

Batch asBatch(const py::handle& obj, const RobotModel& robot, const std::string& what) {
  const int dof = robot.numDof();
  const std::string expected = "expected an (N, " + std::to_string(dof) + ") array";
  if (!py::isinstance<py::array>(obj))
    fail(what, expected + " of float64 configurations, got a " +
                   std::string(py::str(obj.get_type().attr("__name__"))) + " object");
  const auto in = py::reinterpret_borrow<py::array>(obj);
  requireFloat(in, what);
  if (in.ndim() != 2 || in.shape(1) != dof) fail(what, expected + ", got shape " + shapeText(in));
  Batch b;
  b.rows = static_cast<std::size_t>(in.shape(0));
  b.dof = static_cast<std::size_t>(dof);
  // Already float64, C-contiguous and aligned: PyArray_FromAny hands back the same buffer.
  Float64Array arr = Float64Array::ensure(in);
  if (!arr) throw py::error_already_set();
  b.copied = b.rows > 0 && arr.data() != in.data();
  if (b.copied) ++g_batch_copies;
  std::vector<double> lower(static_cast<std::size_t>(dof)), upper(lower.size());
  for (int j = 0; j < dof; ++j) {
    const Joint& joint = robot.joints()[robot.dofJoints()[j]];
    lower[j] = joint.lower;
    upper[j] = joint.upper;
  }
  std::vector<double> q(static_cast<std::size_t>(dof));
  for (std::size_t i = 0; i < b.rows; ++i) {
    const double* row = arr.data() + i * static_cast<std::size_t>(dof);
    // Rows that checkConfiguration would pass unchanged skip it (and the message it needs).
    bool plain = true;
    for (int j = 0; j < dof; ++j)
      plain = plain && std::isfinite(row[j]) && row[j] >= lower[j] && row[j] <= upper[j];
    if (plain) continue;
    std::copy(row, row + dof, q.begin());
    robot.checkConfiguration(q, what + "[" + std::to_string(i) + "]", 0, false);
    if (!std::equal(q.begin(), q.end(), row)) {
      // Snapped onto a limit: the checked values must be the snapped ones, as in the CLI.
      if (!b.copied) {
        arr = Float64Array(py::array(arr).attr("copy")());
        b.copied = true;
        ++g_batch_copies;
      }
      std::copy(q.begin(), q.end(), arr.mutable_data() + i * static_cast<std::size_t>(dof));
    }
  }
  b.array = arr;
  return b;
}

std::uint64_t batchCopies() { return g_batch_copies.load(); }

std::vector<double> asConfiguration(const py::handle& obj, const RobotModel& robot,
                                    const std::string& what) {
  const int dof = robot.numDof();
  const std::string expected = "expected " + std::to_string(dof) + " joint values";
  py::array in;
  if (py::isinstance<py::array>(obj)) {
    in = py::reinterpret_borrow<py::array>(obj);
    requireFloat(in, what);
  } else {
    in = py::array_t<double, py::array::forcecast>::ensure(obj);
    if (!in)
      fail(what, expected + " (a sequence of numbers or a float64 array), got a " +
                     std::string(py::str(obj.get_type().attr("__name__"))) + " object");
  }
  if (in.ndim() != 1) fail(what, expected + ", got shape " + shapeText(in));
  const Float64Array arr = Float64Array::ensure(in);
  if (!arr) throw py::error_already_set();
  // A wrong length gets checkConfiguration's message, the one the CLI prints for a CSV row.
  std::vector<double> q(arr.data(), arr.data() + arr.shape(0));
  robot.checkConfiguration(q, what, 0, false);
  return q;
}

py::array_t<double> rowsToArray(const std::vector<std::vector<double>>& rows, int dof) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(dof)});
  for (std::size_t i = 0; i < rows.size(); ++i)
    std::memcpy(a.mutable_data(static_cast<py::ssize_t>(i)), rows[i].data(),
                sizeof(double) * static_cast<std::size_t>(dof));
  return a;
}

}  // namespace manipcd::python
