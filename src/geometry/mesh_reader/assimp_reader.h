// The only code of manipcd that calls assimp. It runs inside the helper executable
// (manipcd-mesh-reader), never in a process that loads the library: assimp 5.2 crashes, hangs or
// exhausts memory on some malformed files (issue 16).
#pragma once

#include <string>

#include "geometry/mesh_reader/protocol.h"

namespace manipcd::mesh_reader {

/// Reads `file` with assimp and flattens every node's meshes into one list of triangles (polygons
/// fanned, points and lines dropped, faces with an index out of range dropped). Throws
/// std::runtime_error with assimp's reason when it refuses the file.
RawMesh readWithAssimp(const std::string& file);

}  // namespace manipcd::mesh_reader
