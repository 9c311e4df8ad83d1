#include "sim/camera_file.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "manipcd/core/error.h"

namespace manipcd::sim {

using render::Camera;

namespace {

Vec3 vec3Key(const YAML::Node& node, const std::string& key, const std::string& src) {
  const int line = node.Mark().line + 1;
  if (!node.IsSequence() || node.size() != 3) fail(src, line, "'" + key + "' must be [x, y, z]");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    try {
      v[i] = node[i].as<double>();
    } catch (const YAML::Exception&) {
      fail(src, line, "'" + key + "' must hold three numbers");
    }
    if (!std::isfinite(v[i])) fail(src, line, "'" + key + "' must be finite");
  }
  return v;
}

double numberKey(const YAML::Node& node, const std::string& key, const std::string& src) {
  const int line = node.Mark().line + 1;
  double v = 0.0;
  try {
    v = node.as<double>();
  } catch (const YAML::Exception&) {
    fail(src, line, "'" + key + "' must be a number");
  }
  if (!std::isfinite(v) || v <= 0.0) fail(src, line, "'" + key + "' must be positive");
  return v;
}

}  // namespace

Camera loadCameraYaml(const std::filesystem::path& yaml) {
  const std::string src = yaml.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(src);
  } catch (const YAML::BadFile&) {
    fail(src, "cannot open camera file");
  } catch (const YAML::Exception& e) {
    fail(src, e.mark.line + 1, e.msg);
  }
  if (!root.IsMap()) fail(src, "camera file must be a map with eye, target and fov");
  Camera c;
  bool have_eye = false, have_target = false;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (key == "eye") {
      c.eye_W = vec3Key(v, key, src);
      have_eye = true;
    } else if (key == "target") {
      c.target_W = vec3Key(v, key, src);
      have_target = true;
    } else if (key == "up") {
      c.up_W = vec3Key(v, key, src);
    } else if (key == "fov") {
      c.fov_y_deg = numberKey(v, key, src);
      if (c.fov_y_deg >= 170.0) fail(src, v.Mark().line + 1, "'fov' must be below 170 degrees");
    } else if (key == "near") {
      c.near_m = numberKey(v, key, src);
    } else if (key == "far") {
      c.far_m = numberKey(v, key, src);
    } else {
      fail(src, kv.first.Mark().line + 1,
           "unknown key '" + key + "' (expected eye, target, fov, up, near, far)");
    }
  }
  if (!have_eye || !have_target) fail(src, "camera file needs both 'eye' and 'target'");
  if ((c.eye_W - c.target_W).norm() < 1e-9) fail(src, "'eye' and 'target' coincide");
  if (c.up_W.cross(c.eye_W - c.target_W).norm() < 1e-9 * c.up_W.norm())
    fail(src, "'up' is parallel to the view direction");
  if (!(c.far_m > c.near_m)) fail(src, "'far' must exceed 'near'");
  return c;
}

}  // namespace manipcd::sim
