// Distances, the swept check and planning: the planner-facing queries on top of the checker.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>

#include "arrays.h"
#include "bindings.h"
#include "manipcd/collision/distance.h"
#include "manipcd/collision/swept.h"
#include "manipcd/core/error.h"
#include "manipcd/gpu/gpu_swept.h"
#include "manipcd/ompl/plan.h"

namespace manipcd::python {

namespace {

struct SampleDistanceRecord {
  std::int32_t link, obstacle;
  std::int64_t sample;
  double distance;
  double p_W[3], p_link_W[3], normal_W[3];
};
struct PairDistanceRecord {
  std::int32_t link, other_link;
  double distance;
  double p_W[3], p_link_W[3], normal_W[3];
};

struct PyDistanceQuery {
  DistanceQuery query;
  PyDistanceQuery(const RobotModel& robot, const Scene& scene)
      : query(robotForScene(robot, scene), scene) {}
};

void copy3(double* dst, const Vec3& v) {
  for (int k = 0; k < 3; ++k) dst[k] = v[k];
}

py::array_t<SampleDistanceRecord> sampleDistances(const std::vector<SampleDistance>& d) {
  py::array_t<SampleDistanceRecord> a(static_cast<py::ssize_t>(d.size()));
  auto v = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < d.size(); ++i) {
    SampleDistanceRecord& r = v(static_cast<py::ssize_t>(i));
    r.link = d[i].link;
    r.obstacle = d[i].obstacle;
    r.sample = d[i].point;
    r.distance = d[i].distance;
    copy3(r.p_W, d[i].p_W);
    copy3(r.p_link_W, d[i].p_link_W);
    copy3(r.normal_W, d[i].normal_W);
  }
  return a;
}

py::array_t<PairDistanceRecord> pairDistances(const std::vector<LinkPairDistance>& d) {
  py::array_t<PairDistanceRecord> a(static_cast<py::ssize_t>(d.size()));
  auto v = a.mutable_unchecked<1>();
  for (std::size_t i = 0; i < d.size(); ++i) {
    PairDistanceRecord& r = v(static_cast<py::ssize_t>(i));
    r.link = d[i].link;
    r.other_link = d[i].other_link;
    r.distance = d[i].distance;
    copy3(r.p_W, d[i].p_W);
    copy3(r.p_link_W, d[i].p_link_W);
    copy3(r.normal_W, d[i].normal_W);
  }
  return a;
}

SweptOptions sweptOptions(double delta, int threads) {
  if (!std::isfinite(delta)) fail("delta", "must be finite (<= 0 picks the scene's default)");
  if (threads < 0) fail("threads", "must be >= 0 (0: one per hardware thread)");
  SweptOptions o;
  o.delta = delta;
  o.threads = threads;
  return o;
}

// plan's start or goal: dof floating-point values (limits and collisions are planPath's to
// check; its messages name them).
std::vector<double> planEndpoint(const py::handle& h, int dof, const char* what) {
  if (py::isinstance<py::array>(h) && py::reinterpret_borrow<py::array>(h).dtype().kind() != 'f')
    fail(what, "dtype is not a floating-point type; pass float64 values");
  const auto a = py::array_t<double, py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 1 || a.shape(0) != dof)
    fail(what, "expected " + std::to_string(dof) + " joint values");
  return std::vector<double>(a.data(), a.data() + dof);
}

// manipcd.plan.
planning::PlanResult plan(const PyChecker& c, const py::handle& start_obj,
                          const py::handle& goal_obj, double time_s,
                          std::optional<std::uint32_t> seed, const std::string& method,
                          double margin, bool certified, double delta, bool simplify) {
  planning::PlanOptions o;
  o.request = makeRequest(method, margin, true, certified);
  o.swept = sweptOptions(delta, 1);
  if (!(time_s > 0.0) || !std::isfinite(time_s)) fail("time_s", "must be a finite value > 0");
  if (seed && *seed == 0) fail("seed", "must be > 0");
  o.time_s = time_s;
  o.seed = seed;
  o.simplify = simplify;
  const int dof = c.checker.robot().numDof();
  const std::vector<double> start = planEndpoint(start_obj, dof, "start"),
                            goal = planEndpoint(goal_obj, dof, "goal");
  const QueryScope scope(c);
  return planning::planPath(c.checker, start, goal, o);
}

// manipcd.DistanceResult and manipcd.DistanceQuery.
void bindDistance(py::module_& m) {
  // Structured dtypes of the records (registered with numpy at import).
  PYBIND11_NUMPY_DTYPE(SampleDistanceRecord, link, obstacle, sample, distance, p_W, p_link_W,
                       normal_W);
  PYBIND11_NUMPY_DTYPE(PairDistanceRecord, link, other_link, distance, p_W, p_link_W, normal_W);
  py::class_<DistanceResult>(
      m, "DistanceResult",
      "Signed distances of one configuration (include/manipcd/collision/distance.h): "
      "> 0 apart, <= 0 penetrating; witness p_W on the obstacle (or second "
      "link), p_link_W on the link, normal_W from p_W toward the link.")
      .def_property_readonly(
          "per_link", [](const DistanceResult& d) { return sampleDistances(d.per_link); },
          "One record per collision link: its nearest obstacle sample.")
      .def_property_readonly(
          "link_obstacle", [](const DistanceResult& d) { return sampleDistances(d.link_obstacle); },
          "One record per (collision link, obstacle), link-major.")
      .def_property_readonly(
          "self", [](const DistanceResult& d) { return pairDistances(d.self); },
          "One record per pair of the set I.")
      .def_property_readonly(
          "min_obstacle", [](const DistanceResult& d) { return d.minObstacle().distance; },
          "The smallest link-obstacle distance (inf when none was computed).")
      .def_property_readonly(
          "min_self", [](const DistanceResult& d) { return d.minSelf().distance; },
          "The smallest self-pair distance (inf when none was computed).");

  py::class_<PyDistanceQuery>(m, "DistanceQuery",
                              "Signed distances of the link boxes to the obstacle samples and "
                              "between the link pairs of I. Thread-safe.")
      .def(py::init([](const RobotModel& robot, const Scene& scene) {
             py::gil_scoped_release release;
             return std::make_unique<PyDistanceQuery>(robot, scene);
           }),
           py::arg("robot"), py::arg("scene"))
      .def(
          "compute",
          [](const PyDistanceQuery& d, const py::handle& q_obj, double margin, bool obstacles,
             bool self_collision) {
            const std::vector<double> q = asConfiguration(q_obj, d.query.robot(), "q");
            DistanceRequest req;
            req.margin = margin;
            req.obstacles = obstacles;
            req.self_collision = self_collision;
            py::gil_scoped_release release;
            return d.query.compute(q, req);
          },
          py::arg("q"), py::kw_only(), py::arg("margin") = 0.0, py::arg("obstacles") = true,
          py::arg("self_collision") = true,
          "Distances for q; margin grows the link boxes (metres, >= 0).");
}

// manipcd.SweptResult and the swept checks of manipcd.Checker.
void bindSwept(py::module_& m) {
  py::class_<SweptResult>(m, "SweptResult",
                          "The swept check of one straight joint-space motion "
                          "(include/manipcd/collision/swept.h).")
      .def_readonly("colliding", &SweptResult::colliding)
      .def_readonly("first_colliding_t", &SweptResult::first_colliding_t)
      .def_readonly("last_free_t", &SweptResult::last_free_t)
      .def_readonly("configurations_checked", &SweptResult::configurations_checked)
      .def_readonly("pieces", &SweptResult::pieces)
      .def_readonly("displacement_bound", &SweptResult::displacement_bound)
      .def_readonly("delta", &SweptResult::delta)
      .def_readonly("checked_margin", &SweptResult::checked_margin)
      .def("__bool__", [](const SweptResult& r) { return r.colliding; })
      .def("__repr__", [](const SweptResult& r) {
        return std::string("<manipcd.SweptResult ") + (r.colliding ? "colliding" : "free") + ", " +
               std::to_string(r.configurations_checked) + " configurations>";
      });

  // The swept check belongs to the Checker class that bind_checker.cpp registered.
  auto checker = py::reinterpret_borrow<py::class_<PyChecker>>(m.attr("Checker"));
  checker.def(
      "check_motion",
      [](const PyChecker& c, const py::handle& qa_obj, const py::handle& qb_obj,
         const std::string& method, double margin, bool self_collision, bool certified,
         double delta, int threads) {
        const Request req = makeRequest(method, margin, self_collision, certified);
        const SweptOptions opt = sweptOptions(delta, threads);
        const std::vector<double> qa = asConfiguration(qa_obj, c.checker.robot(), "q_a");
        const std::vector<double> qb = asConfiguration(qb_obj, c.checker.robot(), "q_b");
        const QueryScope scope(c);
        return checkMotion(c.checker, qa, qb, req, opt);
      },
      py::arg("q_a"), py::arg("q_b"), py::kw_only(), py::arg("method") = kDefaultMethod,
      py::arg("margin") = 0.0, py::arg("self_collision") = true, py::arg("certified") = false,
      py::arg("delta") = 0.0, py::arg("threads") = 1,
      "Swept check of the straight motion q_a -> q_b: colliding=False guarantees every "
      "configuration on it is free at `margin` (conservative by delta metres; delta <= 0 picks "
      "the scene's default). Stops at the first colliding chunk.");
  checker.def(
      "check_motions",
      [](const PyChecker& c, const py::handle& from_obj, const py::handle& to_obj,
         const std::string& method, double margin, bool self_collision, bool certified,
         double delta, int threads) {
        const Request req = makeRequest(method, margin, self_collision, certified);
        const SweptOptions opt = sweptOptions(delta, threads);
        const Batch from = asBatch(from_obj, c.checker.robot(), "Q_from");
        const Batch to = asBatch(to_obj, c.checker.robot(), "Q_to");
        if (from.rows != to.rows)
          fail("Q_to", std::to_string(to.rows) + " rows for the " + std::to_string(from.rows) +
                           " rows of Q_from");
        const QueryScope scope(c);
        return checkMotions(c.checker, from.values(), to.values(), req, opt);
      },
      py::arg("Q_from"), py::arg("Q_to"), py::kw_only(), py::arg("method") = kDefaultMethod,
      py::arg("margin") = 0.0, py::arg("self_collision") = true, py::arg("certified") = false,
      py::arg("delta") = 0.0, py::arg("threads") = 0,
      "Swept check of E motions Q_from[e] -> Q_to[e] ((E, dof) arrays, as check_batch takes) in "
      "one batch: a list of E SweptResult, each as check_motion with the same delta.");
}

// manipcd.PlanResult and manipcd.plan.
void bindPlanning(py::module_& m) {
  py::class_<planning::PlanResult>(m, "PlanResult", "A planned path (OMPL RRTConnect).")
      .def_readonly("solved", &planning::PlanResult::solved)
      .def_property_readonly(
          "path",
          [](const planning::PlanResult& r) {
            const int dof = r.path.empty() ? 0 : static_cast<int>(r.path.front().size());
            return rowsToArray(r.path, dof);
          },
          "Waypoints as an (M, dof) array, start to goal; every edge passed the swept check.")
      .def_readonly("edges", &planning::PlanResult::edges)
      .def_readonly("delta", &planning::PlanResult::delta)
      .def_readonly("plan_time_s", &planning::PlanResult::plan_time_s)
      .def_readonly("simplify_time_s", &planning::PlanResult::simplify_time_s)
      .def_readonly("states_checked", &planning::PlanResult::states_checked)
      .def_readonly("motions_checked", &planning::PlanResult::motions_checked)
      .def("__bool__", [](const planning::PlanResult& r) { return r.solved; });

  m.def("plan", &plan, py::arg("checker"), py::arg("start"), py::arg("goal"), py::kw_only(),
        py::arg("time_s") = 5.0, py::arg("seed") = py::none(), py::arg("method") = kDefaultMethod,
        py::arg("margin") = 0.0, py::arg("certified") = false, py::arg("delta") = 0.0,
        py::arg("simplify") = true,
        "Plans a collision-free path from start to goal with OMPL's RRTConnect (every edge checked "
        "by the swept check). Returns a PlanResult; path is an (M, dof) array. seed: OMPL's global "
        "seed, settable once per process. Raises manipcd.Error for a start or goal that is "
        "invalid or colliding.");
}

}  // namespace

void bindQueries(py::module_& m) {
  bindDistance(m);
  bindSwept(m);
  bindPlanning(m);
}

}  // namespace manipcd::python
