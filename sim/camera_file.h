// Camera files (`manipcd run --camera cam.yaml`): parsed here, in the tool's stage, so that
// render/ only draws the plain render::Camera it is handed.
#pragma once

#include <filesystem>

#include "render/scene_view.h"

namespace manipcd::sim {

/// Reads a camera YAML: `eye: [x, y, z]`, `target: [x, y, z]`, optional `fov` (degrees,
/// vertical), `up`, `near`, `far`. Throws Error naming the file (and line) on unknown keys or
/// bad values.
render::Camera loadCameraYaml(const std::filesystem::path& yaml);

}  // namespace manipcd::sim
