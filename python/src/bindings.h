// What the binding files share: the objects that Python holds and the registration functions,
// one per file (module.cpp calls them in order, lowest layer first).
#pragma once

#include <pybind11/pybind11.h>

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/gpu/gpu_checker.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd::python {

namespace py = pybind11;

/// Link and obstacle names of one checker, shared by every Result it returns, so that a Result
/// can name its pairs without copying strings per check.
struct Names {
  std::vector<std::string> links;      ///< RobotModel::links order
  std::vector<std::string> obstacles;  ///< Scene::obstacles order
  static std::shared_ptr<const Names> of(const RobotModel& robot, const Scene& scene);
};

/// A check's result as Python sees it.
struct PyResult {
  Result result;
  std::shared_ptr<const Names> names;
};

/// A Checker with the names its results refer to (Python's manipcd.Checker).
struct PyChecker {
  std::shared_ptr<const Names> names;
  Checker checker;
  /// Queries of this checker running without the GIL (QueryScope): update_point_cloud, which
  /// keeps the GIL, refuses while one runs, as the C++ update is not safe beside queries.
  mutable std::atomic<int> busy{0};
  PyChecker(const RobotModel& robot, const Scene& scene);
};

/// Python's manipcd.GpuChecker.
struct PyGpuChecker {
  std::shared_ptr<const Names> names;
  gpu::GpuChecker checker;
  mutable std::atomic<int> busy{0};  ///< as PyChecker::busy
  PyGpuChecker(const RobotModel& robot, const Scene& scene);
};

/// The GIL released for a query of checker `c`, the query counted in c.busy from before the
/// release until after the GIL is taken back (members are built in order, destroyed in reverse).
template <class C>
class QueryScope {
 public:
  explicit QueryScope(const C& c) : count_(c.busy) {}

 private:
  struct Count {
    explicit Count(std::atomic<int>& n) : n(n) { ++n; }
    ~Count() { --n; }
    std::atomic<int>& n;
  } count_;
  py::gil_scoped_release release_;
};


/// The C++ Request's default method: the default of every `method=` argument.
inline const std::string kDefaultMethod = methodName(Request{}.method);

/// The robot a checker for `scene` uses: a copy of `robot` with the scene's self_collision_pairs
/// applied, as the CLI applies them (manipcd/scene/scenario.h).
RobotModel robotForScene(const RobotModel& robot, const Scene& scene);

/// Request from the keyword arguments shared by check, check_batch and the swept check. Throws
/// Error naming the argument for an unknown method or contacts mode.
Request makeRequest(const std::string& method, double margin, bool self_collision, bool certified,
                    const std::string& contacts = "none", bool use_index = true);

void bindModel(py::module_& m);
void bindChecker(py::module_& m);
void bindQueries(py::module_& m);
void bindRender(py::module_& m);

}  // namespace manipcd::python
