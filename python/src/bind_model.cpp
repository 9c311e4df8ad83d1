// Robot, Scene, load_scene, load_scenario: the inputs every query is built from.
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "arrays.h"
#include "bindings.h"
#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"
#include "sim/scenario.h"

namespace manipcd::python {

std::shared_ptr<const Names> Names::of(const RobotModel& robot, const Scene& scene) {
  auto n = std::make_shared<Names>();
  for (const Link& l : robot.links()) n->links.push_back(l.name);
  for (const Obstacle& o : scene.obstacles) n->obstacles.push_back(o.name);
  return n;
}

RobotModel robotForScene(const RobotModel& robot, const Scene& scene) {
  RobotModel r = robot;
  sim::applySceneSelfCollisionPairs(scene, r);
  return r;
}

PyChecker::PyChecker(const RobotModel& robot, const Scene& scene)
    : names(Names::of(robot, scene)), checker(robotForScene(robot, scene), scene) {}

PyGpuChecker::PyGpuChecker(const RobotModel& robot, const Scene& scene)
    : names(Names::of(robot, scene)), checker(robotForScene(robot, scene), scene) {}

namespace {

using Pairs = std::vector<std::pair<std::string, std::string>>;

Pairs selfPairNames(const RobotModel& r) {
  Pairs out;
  for (const auto& [a, b] : r.selfCollisionPairs())
    out.emplace_back(r.links()[a].name, r.links()[b].name);
  return out;
}

py::array_t<double> jointLimits(const RobotModel& r, bool upper) {
  py::array_t<double> a(r.numDof());
  for (int i = 0; i < r.numDof(); ++i) {
    const Joint& j = r.joints()[r.dofJoints()[i]];
    a.mutable_at(i) = upper ? j.upper : j.lower;
  }
  return a;
}

// Robot.forward_kinematics: X_WL of every link as an (L, 4, 4) array.
py::array_t<double> linkPoses(const RobotModel& r, const py::handle& q) {
  const std::vector<double> v = asConfiguration(q, r, "q");
  const std::vector<Iso3> X_WL = forwardKinematics(r, v);
  py::array_t<double> out({static_cast<py::ssize_t>(X_WL.size()), py::ssize_t{4}, py::ssize_t{4}});
  auto o = out.mutable_unchecked<3>();
  for (std::size_t l = 0; l < X_WL.size(); ++l) {
    const Mat4 M = X_WL[l].matrix();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) o(static_cast<py::ssize_t>(l), i, j) = M(i, j);
  }
  return out;
}

// manipcd.Robot.
void bindRobot(py::module_& m) {
  py::class_<RobotModel>(
      m, "Robot",
      "A robot loaded from URDF (and SRDF): links, joints, link boxes (OBBs) and "
      "the self-collision pair set I.")
      .def_static(
          "from_urdf",
          [](const std::filesystem::path& urdf, std::optional<std::filesystem::path> srdf,
             std::optional<std::filesystem::path> package_root) {
            py::gil_scoped_release release;
            return RobotModel::loadUrdf(urdf, srdf, package_root);
          },
          py::arg("urdf"), py::arg("srdf") = py::none(), py::arg("package_root") = py::none(),
          "Loads a URDF. package:// mesh names resolve against package_root when given, else the "
          "nearest directory of that name above the URDF. With srdf, I = all pairs of collision "
          "links minus the SRDF's <disable_collisions>; without, the non-adjacent pairs. Raises "
          "manipcd.Error naming the file on any problem.")
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("dof", &RobotModel::numDof,
                             "Number of joint values in a configuration.")
      .def_property_readonly(
          "link_names",
          [](const RobotModel& r) {
            std::vector<std::string> n;
            for (const Link& l : r.links()) n.push_back(l.name);
            return n;
          },
          "Link names; link indices in results index this list.")
      .def_property_readonly(
          "joint_names",
          [](const RobotModel& r) {
            std::vector<std::string> n;
            for (int j : r.dofJoints()) n.push_back(r.joints()[j].name);
            return n;
          },
          "Names of the actuated joints, in configuration order.")
      .def_property_readonly(
          "lower", [](const RobotModel& r) { return jointLimits(r, false); },
          "Lower joint limits (radians / metres), configuration order; -inf for continuous joints.")
      .def_property_readonly(
          "upper", [](const RobotModel& r) { return jointLimits(r, true); },
          "Upper joint limits (radians / metres), configuration order; +inf for continuous joints.")
      .def_property_readonly(
          "collision_links",
          [](const RobotModel& r) {
            std::vector<std::string> n;
            for (int l : r.collisionLinks()) n.push_back(r.links()[l].name);
            return n;
          },
          "Names of the links that carry a box and are tested.")
      .def_property_readonly("self_collision_pairs", &selfPairNames,
                             "The self-collision set I as (link, link) name pairs.")
      .def_property_readonly("urdf_path", &RobotModel::urdfPath)
      .def(
          "check_configuration",
          [](const RobotModel& r, const py::handle& q) {
            const std::vector<double> v = asConfiguration(q, r, "q");
            return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
          },
          py::arg("q"),
          "Returns q as float64 when it has dof finite values within the joint limits (values "
          "within 1e-9 of a limit snapped onto it); raises manipcd.Error otherwise.")
      .def("forward_kinematics", &linkPoses, py::arg("q"),
           "World pose X_WL of every link as an (L, 4, 4) array (link_names order).")
      .def("__repr__", [](const RobotModel& r) {
        return "<manipcd.Robot '" + r.name() + "', " + std::to_string(r.numDof()) + " dof, " +
               std::to_string(r.links().size()) + " links>";
      });
}

// manipcd.Scene.
void bindScene(py::module_& m) {
  py::class_<Scene>(m, "Scene",
                    "Static obstacles (exact geometry and sample points) and the robot, SRDF and "
                    "trajectory the scene names.")
      .def_property_readonly("name", [](const Scene& s) { return s.name; })
      .def_property_readonly(
          "source", [](const Scene& s) { return s.source; }, "The YAML file.")
      .def_property_readonly("robot_urdf", [](const Scene& s) { return s.robot_urdf; })
      .def_property_readonly("robot_srdf", [](const Scene& s) { return s.robot_srdf; })
      .def_property_readonly(
          "trajectory", [](const Scene& s) { return s.trajectory; },
          "The scene's default trajectory CSV, or None.")
      .def_property_readonly(
          "self_collision_pairs", [](const Scene& s) { return s.self_collision_pairs; },
          "The scene's override of the robot's set I (link name pairs), or None.")
      .def_property_readonly(
          "obstacle_names",
          [](const Scene& s) {
            std::vector<std::string> n;
            for (const Obstacle& o : s.obstacles) n.push_back(o.name);
            return n;
          },
          "Obstacle names; obstacle indices in results index this list.")
      .def_property_readonly("num_points", &Scene::numPoints, "Sample points of all obstacles.")
      .def(
          "load_robot",
          [](const Scene& s) {
            py::gil_scoped_release release;
            return robotForScene(RobotModel::loadUrdf(s.robot_urdf, s.robot_srdf), s);
          },
          "Loads the robot the scene names, with the scene's self_collision_pairs applied.")
      .def("__repr__", [](const Scene& s) {
        return "<manipcd.Scene '" + s.name + "', " + std::to_string(s.obstacles.size()) +
               " obstacles, " + std::to_string(s.numPoints()) + " points>";
      });
}

// load_scene, load_scenario, assets_dir.
void bindLoaders(py::module_& m) {
  m.def(
      "load_scene",
      [](const std::filesystem::path& path_or_builtin) {
        py::gil_scoped_release release;
        return loadScene(sim::resolveScene(path_or_builtin.string()));
      },
      py::arg("path_or_builtin"),
      "Loads a scene YAML (docs/scene-format.md), or a built-in scene by name: 'scene1', "
      "'scene2', 'scene3' (or '1', '2', '3'). Raises manipcd.Error naming the file on any "
      "problem.");
  m.def(
      "load_scenario",
      [](const std::filesystem::path& path_or_builtin) {
        py::gil_scoped_release release;
        sim::Scenario s = sim::loadScenario(path_or_builtin.string());
        return std::make_pair(std::move(s.robot), std::move(s.scene));
      },
      py::arg("path_or_builtin") = "scene1",
      "Loads a scene and the robot it names (self_collision_pairs applied), as the CLI's "
      "--scene does: returns (robot, scene).");
  m.def("assets_dir", &sim::assetsDir,
        "The built-in assets directory ($MANIPCD_ASSETS_DIR, the installed share/manipcd/assets, "
        "or the source tree's assets/).");
}

}  // namespace

void bindModel(py::module_& m) {
  bindRobot(m);
  bindScene(m);
  bindLoaders(m);
}

}  // namespace manipcd::python
