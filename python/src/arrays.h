// numpy arrays in and out of the bindings: the one place that decides which arrays are used in
// place, which are converted (one copy) and which are refused, and that validates configurations
// as the CLI validates the rows of a CSV.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "manipcd/core/types.h"
#include "manipcd/robot/robot_model.h"

namespace manipcd::python {

namespace py = pybind11;

/// A validated (N, dof) batch of configurations, row-major float64.
struct Batch {
  /// The array read: the caller's own array when it was float64 and C-contiguous, else the copy.
  py::array array;
  bool copied = false;
  std::size_t rows = 0, dof = 0;
  std::span<const double> values() const {
    return {static_cast<const double*>(array.data()), rows * dof};
  }
};

/// Takes `obj` as an (N, dof) batch named `what` in messages. A numpy array of dtype float64,
/// C-contiguous, aligned and in native byte order is used in place; any other floating-point
/// dtype (float16, float32, longdouble) or memory order costs one conversion copy. Anything else
/// (not a numpy array, a non-float dtype, another shape) throws Error. Every row is then checked
/// with RobotModel::checkConfiguration (finite, within the joint limits; values within 1e-9 of a
/// limit are snapped onto it, which costs the copy if none was made).
Batch asBatch(const py::handle& obj, const RobotModel& robot, const std::string& what);

/// A float32, C-contiguous, aligned (N, dof) array read in place as float rows (GpuChecker's
/// float overload: half the bytes over PCIe), its rows validated as asBatch validates them (an
/// Error names a bad row); std::nullopt for anything else, and for a batch with a row that
/// validation would snap onto a limit (the snapped values are doubles): asBatch decides those.
std::optional<std::span<const float>> asFloatRowsInPlace(const py::handle& obj, const RobotModel& robot,
                                                         const std::string& what);

/// How many conversion copies asBatch has made in this process (Python's manipcd._batch_copies):
/// the tests' proof that a float64 C-contiguous batch is read in place and any other costs one.
std::uint64_t batchCopies();

/// An (N, 3) array of points (world frame, metres; any floating-point dtype and memory order,
/// N may be 0) as the checkers' PointsSoA. Throws Error naming `what` for anything else; the
/// values themselves (finite, within kMaxCoordinate) are checked by the checker's update.
PointsSoA asPoints(const py::handle& obj, const std::string& what);

/// One configuration `what` of size dof: a 1-D numpy array of floating-point dtype, or a sequence
/// of numbers; validated as above. Throws Error otherwise.
std::vector<double> asConfiguration(const py::handle& obj, const RobotModel& robot,
                                    const std::string& what);

/// An (M, dof) float64 array holding `rows` (each of size dof).
py::array_t<double> rowsToArray(const std::vector<std::vector<double>>& rows, int dof);

/// A (3,) float64 array.
template <class V>
py::array_t<double> vec3(const V& v) {
  py::array_t<double> a(3);
  for (int i = 0; i < 3; ++i) a.mutable_at(i) = v[i];
  return a;
}

}  // namespace manipcd::python
