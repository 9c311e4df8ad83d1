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

/// Row i of a batch checked as RobotModel::checkConfiguration checks it (throws Error naming
/// what[i]); true when the checked values (q) differ from the row's (snapped onto a limit).
/// Rows inside the limits skip checkConfiguration (and the message it needs).
template <typename T>
bool rowChanged(const T* row, std::size_t i, const RobotModel& robot, const std::vector<double>& lower,
                const std::vector<double>& upper, const std::string& what, std::vector<double>& q) {
  const std::size_t dof = lower.size();
  bool plain = true;
  for (std::size_t j = 0; j < dof; ++j) {
    const double v = static_cast<double>(row[j]);
    plain = plain && std::isfinite(v) && v >= lower[j] && v <= upper[j];
  }
  if (plain) return false;
  std::copy(row, row + dof, q.begin());
  robot.checkConfiguration(q, what + "[" + std::to_string(i) + "]", 0, false);
  for (std::size_t j = 0; j < dof; ++j)
    if (q[j] != static_cast<double>(row[j])) return true;
  return false;
}

void jointLimits(const RobotModel& robot, std::vector<double>& lower, std::vector<double>& upper) {
  lower.resize(static_cast<std::size_t>(robot.numDof()));
  upper.resize(lower.size());
  for (int j = 0; j < robot.numDof(); ++j) {
    const Joint& joint = robot.joints()[robot.dofJoints()[j]];
    lower[j] = joint.lower;
    upper[j] = joint.upper;
  }
}

}  // namespace

std::optional<std::span<const float>> asFloatRowsInPlace(const py::handle& obj, const RobotModel& robot,
                                                         const std::string& what) {
  if (!py::isinstance<py::array>(obj)) return std::nullopt;
  const auto in = py::reinterpret_borrow<py::array>(obj);
  constexpr int kFloat32CAligned = py::array::c_style | kAligned;
  if (!py::isinstance<py::array_t<float, kFloat32CAligned>>(in) || (in.flags() & kFloat32CAligned) != kFloat32CAligned ||
      in.ndim() != 2 || in.shape(1) != robot.numDof())
    return std::nullopt;
  const std::size_t rows = static_cast<std::size_t>(in.shape(0)), dof = static_cast<std::size_t>(robot.numDof());
  const float* data = static_cast<const float*>(in.data());
  std::vector<double> lower, upper, q(dof);
  jointLimits(robot, lower, upper);
  for (std::size_t i = 0; i < rows; ++i)
    if (rowChanged(data + i * dof, i, robot, lower, upper, what, q)) return std::nullopt;
  return std::span<const float>(data, rows * dof);
}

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
  std::vector<double> lower, upper, q(static_cast<std::size_t>(dof));
  jointLimits(robot, lower, upper);
  for (std::size_t i = 0; i < b.rows; ++i) {
    const double* row = arr.data() + i * static_cast<std::size_t>(dof);
    if (rowChanged(row, i, robot, lower, upper, what, q)) {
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

PointsSoA asPoints(const py::handle& obj, const std::string& what) {
  if (!py::isinstance<py::array>(obj))
    fail(what, "expected an (N, 3) array of float64 points, got a " +
                   std::string(py::str(obj.get_type().attr("__name__"))) + " object");
  const auto in = py::reinterpret_borrow<py::array>(obj);
  requireFloat(in, what);
  if (in.ndim() != 2 || in.shape(1) != 3) fail(what, "expected an (N, 3) array of points, got shape " + shapeText(in));
  const Float64Array arr = Float64Array::ensure(in);
  if (!arr) throw py::error_already_set();
  const std::size_t n = static_cast<std::size_t>(arr.shape(0));
  PointsSoA p;
  p.x.resize(n);
  p.y.resize(n);
  p.z.resize(n);
  const double* d = arr.data();
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = d[3 * i];
    p.y[i] = d[3 * i + 1];
    p.z[i] = d[3 * i + 2];
  }
  return p;  // the values are checked by updatePointCloud, which names a bad point
}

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
