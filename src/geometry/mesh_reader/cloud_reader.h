// Point-cloud files (issue 15): PLY (ascii, binary either endian), PCD (ascii, binary) and XYZ
// text. Like assimp_reader, this runs inside the helper executable only: the bytes of a scan are
// untrusted, and a parser bug must end the helper, not the caller.
#pragma once

#include <string>

#include "geometry/mesh_reader/protocol.h"

namespace manipcd::mesh_reader {

/// Reads the points of `file`, chosen by its extension (.ply, .pcd, .xyz; any case). Throws
/// std::runtime_error with a one-line reason starting "cannot read point cloud: " for an unknown
/// extension, a malformed or truncated file, more than kMaxPoints points (decided from the header
/// where there is one, before any data is read) or a coordinate that is not finite.
RawPoints readPointCloud(const std::string& file);

}  // namespace manipcd::mesh_reader
