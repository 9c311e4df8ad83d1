// render and replay: a frame as a numpy image, and the outputs of `manipcd run`.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>

#include "arrays.h"
#include "bindings.h"
#include "manipcd/core/error.h"
#include "manipcd/robot/kinematics.h"
#include "render/osmesa_renderer.h"
#include "render/scene_view.h"
#include "sim/camera_file.h"
#include "sim/replay.h"
#include "sim/run.h"

namespace manipcd::python {

namespace {

void requireSize(const std::pair<int, int>& size) {
  const auto [w, h] = size;
  if (w < 16 || h < 16 || w > 8192 || h > 8192)
    fail("size", "each side must be between 16 and 8192 pixels");
}

Vec3 vec3From(const py::handle& v, const std::string& what) {
  const auto a = py::array_t<double, py::array::forcecast>::ensure(v);
  if (!a || a.ndim() != 1 || a.shape(0) != 3) fail("camera", what + " must be 3 numbers");
  const Vec3 out(a.at(0), a.at(1), a.at(2));
  if (!out.allFinite()) fail("camera", what + " must be finite");
  return out;
}

double numberFrom(const py::handle& v, const std::string& what) {
  try {
    return v.cast<double>();
  } catch (const py::cast_error&) {
    fail("camera", what + " must be a number");
  }
}

// camera: a camera YAML path (sim::loadCameraYaml) or a dict with the YAML's keys.
render::Camera cameraFrom(const py::handle& obj) {
  if (!py::isinstance<py::dict>(obj)) {
    if (!py::isinstance<py::str>(obj) && !py::hasattr(obj, "__fspath__"))
      fail("camera",
           "expected None, a camera YAML path or a dict (eye, target, up, fov, near, far)");
    return sim::loadCameraYaml(obj.cast<std::filesystem::path>());
  }
  render::Camera c;
  for (const auto& [key_obj, value] : obj.cast<py::dict>()) {
    const std::string key = py::str(key_obj);
    if (key == "eye")
      c.eye_W = vec3From(value, key);
    else if (key == "target")
      c.target_W = vec3From(value, key);
    else if (key == "up")
      c.up_W = vec3From(value, key);
    else if (key == "fov")
      c.fov_y_deg = numberFrom(value, key);
    else if (key == "near")
      c.near_m = numberFrom(value, key);
    else if (key == "far")
      c.far_m = numberFrom(value, key);
    else
      fail("camera", "unknown key '" + key + "' (eye, target, up, fov, near, far)");
  }
  if (!(c.fov_y_deg > 0.0 && c.fov_y_deg < 180.0))
    fail("camera", "fov must be in (0, 180) degrees");
  if (!(c.near_m > 0.0 && c.far_m > c.near_m)) fail("camera", "need 0 < near < far");
  if ((c.eye_W - c.target_W).norm() == 0.0) fail("camera", "eye and target must differ");
  return c;
}

py::array_t<std::uint8_t> imageArray(const render::Image& img) {
  py::array_t<std::uint8_t> a({img.height, img.width, 3});
  std::memcpy(a.mutable_data(), img.rgb.data(), img.rgb.size());
  return a;
}

py::array_t<std::uint8_t> renderFrame(const RobotModel& robot_in, const Scene& scene,
                                      const py::handle& q_obj, const py::handle& camera_obj,
                                      std::pair<int, int> size, const PyResult* given) {
  requireSize(size);
  const RobotModel robot = robotForScene(robot_in, scene);
  const std::vector<double> q = asConfiguration(q_obj, robot, "q");
  std::optional<render::Camera> camera;
  if (!camera_obj.is_none()) camera = cameraFrom(camera_obj);
  std::string why;
  if (!render::offscreenRenderingAvailable(&why)) fail("render", why);
  py::gil_scoped_release release;
  sim::StepOutcome step;
  step.X_WL = forwardKinematics(robot, q);
  if (given) {
    step.result = given->result;
  } else {
    // No result given: the default method with every contact, what the replay's checker engine
    // reports by default.
    Request request;
    request.contacts = ContactMode::kAll;
    const Checker checker(robot, scene);
    step.result = checker.check(q, request);
  }
  const auto [w, h] = size;
  if (!camera) camera = sim::frameReplay(robot, scene, {&step, 1}, double(w) / double(h));
  const render::RobotMeshes meshes = render::RobotMeshes::load(robot);
  render::FrameContent fc;
  fc.robot = &robot;
  fc.meshes = &meshes;
  fc.scene = &scene;
  fc.X_WL = step.X_WL;
  fc.result = &step.result;
  fc.num_steps = 1;
  render::OsMesaRenderer renderer(w, h);
  const render::Image img = renderer.render(render::buildFrameView(fc, *camera, w, h));
  py::gil_scoped_acquire acquire;
  return imageArray(img);
}

py::dict replay(const std::string& scene, const std::string& trajectory,
                const std::filesystem::path& out_dir, const std::string& engine,
                const std::string& method, const std::string& backend, bool dynamics, int every,
                std::pair<int, int> size,
                std::optional<std::filesystem::path> camera, bool render, double rate,
                double waypoint_dt, bool clamp) {
  requireSize(size);
  if (every < 1) fail("every", "must be >= 1");
  sim::RunSettings s;
  s.scene = scene;
  s.trajectory = trajectory;
  s.engine = engine;
  s.method = method;
  s.backend = backend;
  s.dynamics = dynamics;
  s.rate_hz = rate;
  s.waypoint_dt_s = waypoint_dt;
  s.clamp = clamp;
  sim::ReplayReport rep;
  std::string scene_file, traj_file, describe;
  {
    py::gil_scoped_release release;
    std::string warning;
    const std::unique_ptr<sim::PreparedRun> run = sim::prepareRun(s, &warning);
    if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
    sim::ReplayOptions ro;
    ro.out_dir = out_dir;
    ro.render = render;
    ro.every = every;
    ro.width = size.first;
    ro.height = size.second;
    ro.camera_file = camera;
    ro.progress = false;
    ro.scene_label = run->world.scene.source.string();
    ro.trajectory_label = run->trajectory_file;
    ro.rate_hz = rate;
    rep = sim::runReplay(run->world, run->trajectory, *run->engine, ro);
    scene_file = ro.scene_label;
    traj_file = run->trajectory_file;
    describe = run->engine->describe();
  }
  py::dict d;
  d["steps"] = rep.steps;
  d["colliding_steps"] = rep.colliding_steps;
  d["first_contact_step"] = rep.first_contact_step;
  d["deepest_contact_step"] = rep.deepest_contact_step;
  d["deepest_depth"] = rep.deepest_depth;
  d["frames_written"] = rep.frames_written;
  d["complete"] = rep.complete;
  py::array_t<bool> v(static_cast<py::ssize_t>(rep.verdicts.size()));
  for (std::size_t i = 0; i < rep.verdicts.size(); ++i)
    v.mutable_at(static_cast<py::ssize_t>(i)) = rep.verdicts[i];
  d["verdicts"] = v;
  d["render_note"] = rep.render_note;
  d["engine"] = describe;
  d["scene_file"] = scene_file;
  d["trajectory"] = traj_file;
  d["out_dir"] = out_dir;
  return d;
}

}  // namespace

void bindRender(py::module_& m) {
  m.def(
      "rendering_available", [] { return render::offscreenRenderingAvailable(); },
      "True when this build has OSMesa and an off-screen context can be created.");
  m.def(
      "render",
      [](const RobotModel& robot, const Scene& scene, const py::handle& q, const py::handle& camera,
         std::pair<int, int> size,
         const PyResult* result) { return renderFrame(robot, scene, q, camera, size, result); },
      py::arg("robot"), py::arg("scene"), py::arg("q"), py::arg("camera") = py::none(),
      py::arg("size") = std::make_pair(640, 480), py::arg("result") = py::none(),
      "Renders the robot at q in the scene off-screen (OSMesa) as `manipcd run` draws a frame: "
      "an (H, W, 3) uint8 RGB array, top row first. camera: None (the replay's automatic "
      "framing), a camera YAML path, or a dict with its keys (eye, target, up, fov, near, far). "
      "size: (width, height). result: a Result whose pairs and contacts are drawn; None checks q "
      "with manipcd.DEFAULT_METHOD and every contact (as the replay's checker engine does by "
      "default). Raises manipcd.Error when "
      "off-screen rendering is unavailable.");
  m.def("replay", &replay, py::arg("scene") = "", py::kw_only(), py::arg("trajectory") = "",
        py::arg("out_dir") = "out", py::arg("engine") = "bullet",
        py::arg("method") = std::string(methodName(Request{}.method)), py::arg("backend") = "auto",
        py::arg("dynamics") = false, py::arg("every") = 1,
        py::arg("size") = std::make_pair(640, 480), py::arg("camera") = py::none(),
        py::arg("render") = true, py::arg("rate") = 0.0, py::arg("waypoint_dt") = 0.1,
        py::arg("clamp") = false,
        "Replays a trajectory exactly as `manipcd run` does with the same options, writing the "
        "same files under out_dir: contacts.jsonl, summary.json, frames/frame_NNNN.png and "
        "contact_sheet.png. Returns the report as a dict (steps, colliding_steps, "
        "first_contact_step, deepest_contact_step, deepest_depth, frames_written, complete, "
        "verdicts, render_note, engine, scene_file, trajectory, out_dir).");
}

}  // namespace manipcd::python
