// The library's side of the mesh reader helper: find it, start it with posix_spawn under limits,
// and decode what it hands back. Mesh files are never parsed in the caller's process (issue 16).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "geometry/mesh_reader/protocol.h"

namespace manipcd::mesh_reader {

/// How long and how much the helper may take for one file.
struct Limits {
  double wall_seconds;                ///< the parent kills the helper after this
  std::uint64_t cpu_seconds;          ///< RLIMIT_CPU in the helper
  std::uint64_t address_space_bytes;  ///< RLIMIT_AS in the helper (not in sanitizer builds)
};

/// The limits for a file of `file_bytes`: 10 s plus 1 s per MiB, 2 GiB plus 32 bytes per byte.
/// assimp reads an STL at well over 20 MiB/s, so only a hang reaches them.
Limits limitsFor(std::uintmax_t file_bytes);

/// The helper executable: $MANIPCD_MESH_READER when set, else manipcd-mesh-reader beside the
/// library or the program, or in ../libexec/manipcd/ from there, else the installed package's
/// (for programs built with find_package(manipcd), wherever the prefix has moved), else where
/// this build put it or installs it. Throws Error naming `what` when there is none.
std::filesystem::path findHelper(const std::string& what);

/// Reads `file` in the helper and returns its validated reply (see protocol.h). Throws Error
/// "<what>: <problem>" when the helper refuses the file, crashes, runs out of time or memory,
/// or replies with anything that does not decode.
RawMesh readIsolated(const std::filesystem::path& file, const std::string& what);
RawMesh readIsolated(const std::filesystem::path& file, const std::string& what,
                     const std::filesystem::path& helper, const Limits& limits);

/// The same for a point cloud (.ply, .pcd or .xyz, which the helper parses: see cloud_reader.h):
/// the helper's validated 'P' reply, errors "<what>: cannot read point cloud: <problem>".
RawPoints readPointsIsolated(const std::filesystem::path& file, const std::string& what);
RawPoints readPointsIsolated(const std::filesystem::path& file, const std::string& what,
                             const std::filesystem::path& helper, const Limits& limits);

}  // namespace manipcd::mesh_reader
