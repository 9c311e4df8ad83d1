// Checker, GpuChecker and Result: single checks and batches of configurations.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <type_traits>

#include "arrays.h"
#include "bindings.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_checker.h"

namespace manipcd::python {

namespace {

// Records of the numpy structured arrays (field names are the Python API).
struct PairRecord {
  std::int32_t link, obstacle, other_link;
};
struct BatchPairRecord {
  std::int32_t link, obstacle, other_link;
  std::int64_t sample;
};
struct ContactRecord {
  std::int32_t link, obstacle, other_link;
  std::int64_t sample;
  double p_W[3];
  double normal_W[3];
  double depth;
};

}  // namespace

Request makeRequest(const std::string& method, double margin, bool self_collision, bool certified,
                    const std::string& contacts, bool use_index) {
  Request r;
  r.method = parseMethod(method);  // its message names --method, as the CLI prints it
  r.margin = margin;
  r.self_collision = self_collision;
  r.certified = certified;
  r.use_index = use_index;
  if (contacts == "none")
    r.contacts = ContactMode::kNone;
  else if (contacts == "per_pair")
    r.contacts = ContactMode::kPerPair;
  else if (contacts == "all")
    r.contacts = ContactMode::kAll;
  else
    fail("contacts", "'" + contacts + "' is not none, per_pair or all");
  return r;
}

namespace {

// Every method name of the C++ enum, in enum order: methodName() names each value and answers
// "?" past the last one, so a method added to Method reaches Python without an edit here.
py::tuple methodNames() {
  py::list names;
  for (int m = 0;; ++m) {
    const std::string name = methodName(static_cast<Method>(m));
    if (name == "?") break;
    names.append(name);
  }
  return py::tuple(names);
}

py::array_t<PairRecord> pairArray(const std::vector<PairHit>& pairs) {
  py::array_t<PairRecord> a(static_cast<py::ssize_t>(pairs.size()));
  auto v = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < pairs.size(); ++i)
    v(static_cast<py::ssize_t>(i)) = {pairs[i].link, pairs[i].obstacle, pairs[i].other_link};
  return a;
}

py::array_t<ContactRecord> contactArray(const std::vector<Contact>& contacts) {
  py::array_t<ContactRecord> a(static_cast<py::ssize_t>(contacts.size()));
  auto v = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const Contact& c = contacts[i];
    ContactRecord& r = v(static_cast<py::ssize_t>(i));
    r.link = c.link;
    r.obstacle = c.obstacle;
    r.other_link = c.other_link;
    r.sample = c.point;
    for (int k = 0; k < 3; ++k) {
      r.p_W[k] = c.p_W[k];
      r.normal_W[k] = c.normal_W[k];
    }
    r.depth = c.depth;
  }
  return a;
}

py::list pairNames(const PyResult& r) {
  py::list out;
  for (const PairHit& p : r.result.pairs)
    out.append(py::make_tuple(r.names->links[p.link], p.obstacle >= 0
                                                          ? r.names->obstacles[p.obstacle]
                                                          : r.names->links[p.other_link]));
  return out;
}

py::array_t<bool> verdictArray(const std::uint8_t* v, std::size_t n) {
  py::array_t<bool> a(static_cast<py::ssize_t>(n));
  bool* out = a.mutable_data();
  for (std::size_t i = 0; i < n; ++i) out[i] = v[i] != 0;
  return a;
}

void requireThreads(int threads) {
  if (threads < 0) fail("threads", "must be >= 0 (0: one per hardware thread)");
}

constexpr const char* kBatchDoc =
    R"doc(Verdicts of N configurations: Q is an (N, dof) numpy array (radians / metres).
Returns an (N,) bool array, True where the row collides, equal to check(row, ...).colliding
(contacts are not computed). With return_pairs=True returns (verdicts, pairs): pairs is an (N,)
structured array (link, obstacle, other_link, sample) holding the first colliding pair of each
row as check() reports it, link = -1 for a free row (sample is -1 here; GpuChecker fills it).

Memory: a float64, C-contiguous, aligned array is read in place (no copy); any other
floating-point dtype (float32, float16, longdouble) or memory order (Fortran, strided views)
costs one converted copy. Anything else (a list, an integer or bool dtype, another shape) raises
manipcd.Error, as does a row with a NaN, an infinity or a joint outside its limits (naming the
row). batch_input(Q) returns the array this call reads. The GIL is released while the rows are
checked, and the array must not be written meanwhile. threads: 0 = one per hardware thread.
lanes: configurations per SIMD register for the default method (0 = the widest this CPU runs,
1 = one check per row, 2/4/8 = that width; batch_lanes() lists them). Verdicts do not depend
on it.)doc";

// The GIL-free part of Checker.check_batch.
py::object checkBatch(const PyChecker& c, const py::handle& Q, const std::string& method,
                      double margin, bool self_collision, bool certified, int threads,
                      bool return_pairs, int lanes) {
  requireThreads(threads);
  const Request req = makeRequest(method, margin, self_collision, certified);
  const Batch b = asBatch(Q, c.checker.robot(), "Q");
  const std::span<const double> q = b.values();
  if (!return_pairs) {
    std::vector<std::uint8_t> v;
    {
      const QueryScope scope(c);
      v = c.checker.checkBatch(q, req, threads, lanes);
    }
    return verdictArray(v.data(), v.size());
  }
  std::vector<std::uint8_t> v;
  std::vector<PairHit> first(b.rows);
  {
    const QueryScope scope(c);
    v = c.checker.checkBatch(q, first, req, threads, lanes);
  }
  py::array_t<BatchPairRecord> pairs(static_cast<py::ssize_t>(b.rows));
  auto pv = pairs.mutable_unchecked<1>();
  for (std::size_t i = 0; i < b.rows; ++i)
    pv(static_cast<py::ssize_t>(i)) = {first[i].link, first[i].obstacle, first[i].other_link, -1};
  return py::make_tuple(verdictArray(v.data(), v.size()), pairs);
}

// GpuChecker.check_batch (kAuto false) and check_batch_auto (true).
template <bool kAuto>
py::object gpuCheckBatch(const PyGpuChecker& c, const py::handle& Q, const std::string& method,
                         double margin, bool self_collision, bool certified, bool return_pairs) {
  const Request req = makeRequest(method, margin, self_collision, certified);
  const RobotModel& robot = c.checker.robot();
  // float32 rows go to the device as they are (half the bytes); anything else as asBatch has it.
  // (check_batch_auto: the CPU side takes float64, so float32 rows are converted there.)
  const std::optional<std::span<const float>> f32 =
      kAuto ? std::nullopt : asFloatRowsInPlace(Q, robot, "Q");
  std::optional<Batch> b;
  if (!f32) b = asBatch(Q, robot, "Q");
  const std::size_t rows = f32 ? f32->size() / static_cast<std::size_t>(robot.numDof()) : b->rows;
  std::vector<std::uint8_t> v(rows, 0);
  std::vector<gpu::BatchHit> hits(return_pairs ? rows : 0);
  {
    const QueryScope scope(c);
    if (f32) c.checker.checkBatch(*f32, v, req, hits);
    else if (kAuto) c.checker.checkBatchAuto(b->values(), v, req, hits);
    else c.checker.checkBatch(b->values(), v, req, hits);
  }
  if (!return_pairs) return verdictArray(v.data(), v.size());
  py::array_t<BatchPairRecord> pairs(static_cast<py::ssize_t>(rows));
  auto pv = pairs.mutable_unchecked<1>();
  for (std::size_t i = 0; i < rows; ++i)
    pv(static_cast<py::ssize_t>(i)) = {hits[i].pair.link, hits[i].pair.obstacle,
                                       hits[i].pair.other_link, hits[i].point};
  return py::make_tuple(verdictArray(v.data(), v.size()), pairs);
}

template <class C>
PyResult checkOne(const C& c, const RobotModel& robot, const py::handle& q_obj,
                  const std::string& method, double margin, bool self_collision, bool certified,
                  const std::string& contacts, bool use_index) {
  const Request req = makeRequest(method, margin, self_collision, certified, contacts, use_index);
  const std::vector<double> q = asConfiguration(q_obj, robot, "q");
  PyResult out;
  out.names = c.names;
  const QueryScope scope(c);
  out.result = c.checker.check(q, req);
  return out;
}

constexpr const char* kCheckDoc = R"doc(Checks one configuration q (dof values, radians / metres).
method: one of manipcd.METHODS (by default manipcd.DEFAULT_METHOD, the C++ Request's default);
margin: metres added around every link; self_collision: test the pairs of the set I;
certified: no contact of the exact geometry is missed (method points only); contacts: 'none'
(verdict and first pair only), 'per_pair' (the deepest contact of every colliding pair) or 'all'.
Raises manipcd.Error for a bad q (wrong size, NaN, outside the joint limits) or bad options.)doc";

// C.update_point_cloud(obstacle, points) for Checker and GpuChecker. The GIL is kept throughout,
// so no query of `c` can start meanwhile; one already running on another thread (busy) makes it
// raise instead of racing it, as the C++ update is not safe beside queries.
template <class C>
void updatePointCloud(C& c, const py::handle& obstacle, const py::handle& points) {
  const std::string what = "update_point_cloud";
  int index = -1;
  if (py::isinstance<py::str>(obstacle)) {
    const std::string name = obstacle.cast<std::string>();
    const std::vector<std::string>& names = c.names->obstacles;
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) fail(what, "no obstacle named '" + name + "' in the scene");
    index = static_cast<int>(it - names.begin());
  } else if (py::isinstance<py::int_>(obstacle) && !py::isinstance<py::bool_>(obstacle)) {
    index = obstacle.cast<int>();
  } else {
    fail(what, "obstacle must be an index (int) or a name (str)");
  }
  PointsSoA p = asPoints(points, "points");
  if (c.busy.load() > 0)
    fail(what, "a query of this checker is running on another thread; replace the cloud between queries");
  if constexpr (std::is_same_v<C, PyChecker>)
    c.checker.updatePointCloud(index, std::move(p));
  else
    c.checker.updatePointCloud(index, p);
}

constexpr const char* kUpdateCloudDoc = R"doc(Replaces the points of a point-cloud obstacle (by
index into obstacle_names, or by name) with `points`, an (N, 3) array in the world frame (metres;
N may be 0: the cloud then meets nothing), as a camera's new frame: every later query answers
for the new cloud as a checker built with it would. Raises manipcd.Error, the checker unchanged,
for an obstacle that is not a point cloud, a non-finite or out-of-range point (named by its
row), a scene above the point limit, or while a query of this checker runs on another thread.)doc";

// Checker._time_check_batch: the C++ Checker::checkBatch alone, timed in C++, for the overhead
// benchmark (python/bench/).
std::vector<double> timeCheckBatch(const PyChecker& c, const py::handle& Q,
                                   const std::string& method, int threads, int repeats) {
  const Request req = makeRequest(method, 0.0, true, false);
  const Batch b = asBatch(Q, c.checker.robot(), "Q");
  if (repeats < 1) fail("repeats", "must be >= 1");
  const QueryScope scope(c);
  std::vector<double> s;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto v = c.checker.checkBatch(b.values(), req, threads);
    s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return s;
}

// The record dtypes, the method names and the testing hook.
void bindConstants(py::module_& m) {
  // Structured dtypes of the records (registered with numpy at import).
  PYBIND11_NUMPY_DTYPE(PairRecord, link, obstacle, other_link);
  PYBIND11_NUMPY_DTYPE(BatchPairRecord, link, obstacle, other_link, sample);
  PYBIND11_NUMPY_DTYPE(ContactRecord, link, obstacle, other_link, sample, p_W, normal_W, depth);
  m.attr("DEFAULT_METHOD") = kDefaultMethod;
  m.attr("METHODS") = methodNames();
  m.def("_batch_copies", &batchCopies,
        "Conversion copies made of batch inputs so far in this process (testing only).");
}

// manipcd.Result.
void bindResult(py::module_& m) {
  py::class_<PyResult>(m, "Result", "The outcome of one check.")
      .def_property_readonly("colliding", [](const PyResult& r) { return r.result.colliding; })
      .def_property_readonly(
          "pairs", [](const PyResult& r) { return pairArray(r.result.pairs); },
          "Colliding pairs as a structured array (link, obstacle, other_link): indices into "
          "link_names / obstacle_names; obstacle = -1 for a self pair, other_link = -1 for an "
          "obstacle pair. Only the first pair with contacts='none'.")
      .def_property_readonly("pair_names", &pairNames,
                             "The pairs as (link name, obstacle or other link name) tuples.")
      .def_property_readonly(
          "contacts", [](const PyResult& r) { return contactArray(r.result.contacts); },
          "Contacts as a structured array (link, obstacle, other_link, sample, p_W (3,), "
          "normal_W (3,), depth), Bullet's convention: p_W lies on the obstacle, normal_W points "
          "from the obstacle toward the link, depth < 0 is penetration (metres, world frame); "
          "sample is the obstacle sample index (-1 for self pairs).")
      .def_property_readonly(
          "tests", [](const PyResult& r) { return r.result.tests; }, "Point or LP tests performed.")
      .def("__bool__", [](const PyResult& r) { return r.result.colliding; })
      .def("__repr__", [](const PyResult& r) {
        return std::string("<manipcd.Result ") + (r.result.colliding ? "colliding" : "free") +
               ", " + std::to_string(r.result.pairs.size()) + " pairs, " +
               std::to_string(r.result.contacts.size()) + " contacts>";
      });
}

// manipcd.Checker (bind_queries.cpp adds its swept checks).
void bindCpuChecker(py::module_& m) {
  py::class_<PyChecker>(m, "Checker",
                        "Checks configurations of one robot against one static scene (CPU). The "
                        "scene's self_collision_pairs replace the robot's set I, as in the CLI. "
                        "Every query is thread-safe; update_point_cloud raises while a query runs on another "
                        "thread.")
      .def(py::init([](const RobotModel& robot, const Scene& scene) {
             py::gil_scoped_release release;
             return std::make_unique<PyChecker>(robot, scene);
           }),
           py::arg("robot"), py::arg("scene"))
      .def(
          "check",
          [](const PyChecker& c, const py::handle& q, const std::string& method, double margin,
             bool self_collision, bool certified, const std::string& contacts, bool use_index) {
            return checkOne(c, c.checker.robot(), q, method, margin, self_collision, certified,
                            contacts, use_index);
          },
          py::arg("q"), py::kw_only(), py::arg("method") = kDefaultMethod, py::arg("margin") = 0.0,
          py::arg("self_collision") = true, py::arg("certified") = false,
          py::arg("contacts") = "none", py::arg("use_index") = true, kCheckDoc)
      .def("update_point_cloud", &updatePointCloud<PyChecker>, py::arg("obstacle"), py::arg("points"),
           kUpdateCloudDoc)
      .def("_busy", [](const PyChecker& c) { return c.busy.load() > 0; },
           "Whether a query of this checker runs without the GIL now (for the tests).")
      .def("check_batch", &checkBatch, py::arg("Q"), py::kw_only(),
           py::arg("method") = kDefaultMethod, py::arg("margin") = 0.0,
           py::arg("self_collision") = true, py::arg("certified") = false, py::arg("threads") = 0,
           py::arg("return_pairs") = false, py::arg("lanes") = 0, kBatchDoc)
      .def(
          "batch_input",
          [](const PyChecker& c, const py::handle& Q) {
            const Batch b = asBatch(Q, c.checker.robot(), "Q");
            return py::make_tuple(b.array, b.copied);
          },
          py::arg("Q"),
          "(array, copied): the float64 array check_batch(Q) reads, and whether it is a copy "
          "(False: Q itself is read in place). Raises manipcd.Error where check_batch would.")
      .def("_time_check_batch", &timeCheckBatch, py::arg("Q"), py::arg("method") = kDefaultMethod,
           py::arg("threads") = 0, py::arg("repeats") = 1,
           "Seconds taken by each of `repeats` calls of the C++ Checker::checkBatch on Q, timed in "
           "C++ (benchmarking only).")
      .def_property_readonly(
          "robot", [](const PyChecker& c) { return c.checker.robot(); },
          "A copy of the robot the checker uses (scene's set I applied).")
      .def_property_readonly("link_names", [](const PyChecker& c) { return c.names->links; })
      .def_property_readonly("obstacle_names",
                             [](const PyChecker& c) { return c.names->obstacles; })
      .def_property_readonly("dof", [](const PyChecker& c) { return c.checker.robot().numDof(); });
}

// gpu_available, gpu_description, batch_lanes: what this build and machine run.
void bindBackends(py::module_& m) {
  m.def(
      "gpu_available", [] { return gpu::gpuAvailable(); },
      "True when this build has the CUDA backend and a usable device.");
  m.def("gpu_description", &gpu::gpuDescription);
  m.def(
      "batch_lanes",
      [] {
        const BatchLanes b = batchLanes();
        return py::make_tuple(b.widths, b.best, b.description);
      },
      "(widths, best, description): the lane widths Checker.check_batch runs on this CPU (1 = one "
      "check per row), the default, and its name (e.g. 'AVX2, 4 lanes').");
}

// manipcd.GpuChecker.
// GpuChecker.crossover(): the calibration (without the GIL) as a dict.
py::dict crossoverDict(const PyGpuChecker& c) {
  gpu::GpuChecker::Crossover x;
  {
    const QueryScope scope(c);
    x = c.checker.crossover();
  }
  py::dict d;
  d["min_batch"] = x.min_batch == SIZE_MAX ? py::object(py::none()) : py::int_(x.min_batch);
  d["sizes"] = x.sizes;
  d["cpu_us"] = x.cpu_us;
  d["gpu_us"] = x.gpu_us;
  d["how"] = x.how;
  return d;
}

void bindGpuChecker(py::module_& m) {
  py::class_<PyGpuChecker>(
      m, "GpuChecker",
      "The C++ gpu::GpuChecker: the points method on the GPU (float kernels: a sample within about "
      "1e-5 m of a box face may get the other verdict). Without a usable device (or a build "
      "without CUDA) it prints one "
      "line to stderr at construction and every call is answered by the CPU Checker; uses_gpu "
      "then is False. Calls are serialised: use one GpuChecker per thread for concurrent queries.")
      .def(py::init([](const RobotModel& robot, const Scene& scene) {
             py::gil_scoped_release release;
             return std::make_unique<PyGpuChecker>(robot, scene);
           }),
           py::arg("robot"), py::arg("scene"))
      .def_property_readonly("uses_gpu", [](const PyGpuChecker& c) { return c.checker.usesGpu(); })
      .def_property_readonly(
          "status", [](const PyGpuChecker& c) { return c.checker.status(); },
          "The device, or why the CPU answers.")
      .def_property(
          "culling", [](const PyGpuChecker& c) { return c.checker.culling(); },
          [](PyGpuChecker& c, bool on) { c.checker.setCulling(on); },
          "Spatial culling of check_batch (same verdicts; on by default).")
      .def(
          "check",
          [](const PyGpuChecker& c, const py::handle& q, const std::string& method, double margin,
             bool self_collision, bool certified, const std::string& contacts) {
            return checkOne(c, c.checker.robot(), q, method, margin, self_collision,
                            certified, contacts, true);
          },
          py::arg("q"), py::kw_only(), py::arg("method") = kDefaultMethod, py::arg("margin") = 0.0,
          py::arg("self_collision") = true, py::arg("certified") = false,
          py::arg("contacts") = "none",
          "As Checker.check (same default method, the C++ Request's); the GPU answers what its "
          "C++ GpuChecker runs there (method points with contacts='none'), the CPU the rest.")
      .def(
          "check_batch", &gpuCheckBatch<false>, py::arg("Q"), py::kw_only(), py::arg("method") = kDefaultMethod,
          py::arg("margin") = 0.0, py::arg("self_collision") = true, py::arg("certified") = false,
          py::arg("return_pairs") = false,
          "As Checker.check_batch (same input rules and default method; no threads argument: one "
          "device stream). Requests the C++ GpuChecker does not run on the device are answered "
          "by the CPU, as there. With return_pairs the pairs' sample field holds the deciding "
          "sample. A float32 C-contiguous Q is read in place and sent to the device as float "
          "(half the bytes; each value widened exactly to float64 there, so the verdicts are those "
          "of the float values); rows in pinned memory (manipcd.HostPin) skip the staging copy.")
      .def("update_point_cloud", &updatePointCloud<PyGpuChecker>, py::arg("obstacle"), py::arg("points"),
           kUpdateCloudDoc)
      .def(
          "check_batch_auto", &gpuCheckBatch<true>, py::arg("Q"), py::kw_only(), py::arg("method") = kDefaultMethod,
          py::arg("margin") = 0.0, py::arg("self_collision") = true, py::arg("certified") = false,
          py::arg("return_pairs") = false,
          "check_batch on whichever is faster for this many rows (crossover()): the CPU Checker "
          "below min_batch, the GPU from it; the same answers either way. The first call pays the "
          "calibration (80 timed batches of up to 16,384 configurations).")
      .def(
          "crossover", &crossoverDict,
          "Where check_batch on the GPU overtakes the CPU Checker (exact mode, this robot and "
          "scene, this machine) as a dict: min_batch (None: never), the batch sizes measured and the "
          "CPU's and GPU's microseconds for each (lists), and how it was measured. Calibrated on the "
          "first call.")
      .def_property_readonly("link_names", [](const PyGpuChecker& c) { return c.names->links; })
      .def_property_readonly("obstacle_names",
                             [](const PyGpuChecker& c) { return c.names->obstacles; })
      .def_property_readonly(
          "dof", [](const PyGpuChecker& c) { return c.checker.robot().numDof(); });
}

}  // namespace

/// manipcd.HostPin: keeps the array alive as long as its pages are locked.
struct PyHostPin {
  py::object array;
  std::unique_ptr<gpu::HostPin> pin;
};

void bindHostPin(py::module_& m) {
  py::class_<PyHostPin>(m, "HostPin",
                        "Page-locks a numpy array's memory (cudaHostRegister) while this object lives, so "
                        "GpuChecker.check_batch moves its rows to the device by DMA without a staging copy. "
                        "Pin a buffer reused batch after batch (pinning takes time in proportion to the size). "
                        "Without a usable GPU, or when the driver refuses, nothing is pinned: pinned is False "
                        "and why says why.")
      .def(py::init([](const py::array& a) {
             if (!(a.flags() & py::array::c_style)) fail("HostPin", "the array must be C-contiguous");
             auto p = std::make_unique<PyHostPin>();
             p->array = a;
             p->pin = std::make_unique<gpu::HostPin>(a.data(), static_cast<std::size_t>(a.nbytes()));
             return p;
           }),
           py::arg("array"))
      .def_property_readonly("pinned", [](const PyHostPin& p) { return p.pin->pinned(); })
      .def_property_readonly("why", [](const PyHostPin& p) { return p.pin->why(); });
}

void bindChecker(py::module_& m) {
  bindConstants(m);
  bindResult(m);
  bindCpuChecker(m);
  bindBackends(m);
  bindGpuChecker(m);
  bindHostPin(m);
}

}  // namespace manipcd::python
