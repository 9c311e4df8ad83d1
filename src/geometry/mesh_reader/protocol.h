// The reply of the mesh reader helper (manipcd-mesh-reader) on its standard output, and the one
// decoder the library trusts it through. Both ends are built from this header by the same build,
// so the layout is native (byte order, double, int32); the magic carries a version so that a stale
// helper from another build is refused instead of misread.
//
//   "MCDMESH2"  8 bytes
//   'M'  u64 vertex count V, u64 triangle count T, V*3 doubles (x y z), T*3 int32 (vertex indices)
//   'P'  u64 point count N, N*3 doubles (x y z): a point cloud (helper started with "points")
//   'E'  u32 length L, L bytes: why the file cannot be read (one line)
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace manipcd::mesh_reader {

/// What the helper hands back: the file's triangles with every node transform applied, vertex
/// coordinates in the file's own units, not joined across sub-meshes.
struct RawMesh {
  std::vector<double> xyz;              ///< 3 per vertex
  std::vector<std::int32_t> triangles;  ///< 3 per triangle, indices into the vertices
};

/// A point cloud as the helper hands it back: coordinates in the file's own units and frame.
struct RawPoints {
  std::vector<double> xyz;  ///< 3 per point
};

// Version 2 added the point-cloud reply; a version-1 helper would not understand "points".
inline constexpr char kMagic[8] = {'M', 'C', 'D', 'M', 'E', 'S', 'H', '2'};
// The decoder refuses larger replies before the parent allocates for them: 2^23 vertices and
// triangles (~300 MB of reply) is far beyond any mesh worth sampling for collision checks.
inline constexpr std::uint64_t kMaxVertices = std::uint64_t{1} << 23;
inline constexpr std::uint64_t kMaxTriangles = std::uint64_t{1} << 23;
/// The most points a cloud file may hold (manipcd::kMaxScenePoints; scene_loader.cpp asserts
/// they agree). The helper refuses larger files from their header or as soon as it counts past
/// it, so a file of millions of points more costs no more than the limit.
inline constexpr std::uint64_t kMaxPoints = 5'000'000;
inline constexpr std::size_t kMaxMessageBytes = 1024;
inline constexpr std::size_t kHeaderBytes = sizeof kMagic + 1 + 2 * sizeof(std::uint64_t);

/// The length a reply starting with `head` can have at most: its exact length once the header is
/// complete, the largest acceptable reply before; 0 when `head` already cannot be a reply (wrong
/// magic or kind, counts over the caps). The parent stops reading past it, so that no helper
/// makes it buffer more than the largest mesh it would accept; decode() then says what is wrong.
inline std::size_t replyLengthBound(std::string_view head) {
  constexpr std::size_t kMaxReplyBytes =
      kHeaderBytes + kMaxVertices * 3 * sizeof(double) + kMaxTriangles * 3 * sizeof(std::int32_t);
  constexpr std::size_t kPointsHeaderBytes = sizeof kMagic + 1 + sizeof(std::uint64_t);
  const std::size_t magic = std::min(head.size(), sizeof kMagic);
  if (std::memcmp(head.data(), kMagic, magic) != 0) return 0;
  if (head.size() <= sizeof kMagic) return kMaxReplyBytes;
  const char kind = head[sizeof kMagic];
  if (kind == 'E') {
    std::uint32_t length = 0;
    if (head.size() < sizeof kMagic + 1 + sizeof length) return kMaxReplyBytes;
    std::memcpy(&length, head.data() + sizeof kMagic + 1, sizeof length);
    return length > kMaxMessageBytes ? 0 : sizeof kMagic + 1 + sizeof length + length;
  }
  if (kind == 'P') {
    if (head.size() < kPointsHeaderBytes) return kMaxReplyBytes;
    std::uint64_t count = 0;
    std::memcpy(&count, head.data() + sizeof kMagic + 1, sizeof count);
    return count > kMaxPoints ? 0 : kPointsHeaderBytes + count * 3 * sizeof(double);
  }
  if (kind != 'M') return 0;
  if (head.size() < kHeaderBytes) return kMaxReplyBytes;
  std::uint64_t counts[2];
  std::memcpy(counts, head.data() + sizeof kMagic + 1, sizeof counts);
  if (counts[0] > kMaxVertices || counts[1] > kMaxTriangles) return 0;
  return kHeaderBytes + counts[0] * 3 * sizeof(double) + counts[1] * 3 * sizeof(std::int32_t);
}

inline std::string encodeMesh(const RawMesh& mesh) {
  const std::uint64_t counts[2] = {mesh.xyz.size() / 3, mesh.triangles.size() / 3};
  std::string out(kMagic, sizeof kMagic);
  out += 'M';
  out.append(reinterpret_cast<const char*>(counts), sizeof counts);
  if (counts[0] > 0)
    out.append(reinterpret_cast<const char*>(mesh.xyz.data()), counts[0] * 3 * sizeof(double));
  if (counts[1] > 0) {
    out.append(reinterpret_cast<const char*>(mesh.triangles.data()),
               counts[1] * 3 * sizeof(std::int32_t));
  }
  return out;
}

inline std::string encodePoints(const RawPoints& points) {
  const std::uint64_t count = points.xyz.size() / 3;
  std::string out(kMagic, sizeof kMagic);
  out += 'P';
  out.append(reinterpret_cast<const char*>(&count), sizeof count);
  if (count > 0)
    out.append(reinterpret_cast<const char*>(points.xyz.data()), count * 3 * sizeof(double));
  return out;
}

inline std::string encodeError(std::string_view message) {
  message = message.substr(0, kMaxMessageBytes);
  const auto length = static_cast<std::uint32_t>(message.size());
  std::string out(kMagic, sizeof kMagic);
  out += 'E';
  out.append(reinterpret_cast<const char*>(&length), sizeof length);
  out.append(message);
  return out;
}

/// A decoded reply: a mesh or a point cloud (`is_points`), or the helper's reason for refusing
/// the file.
struct Reply {
  RawMesh mesh;
  RawPoints points;
  bool is_points = false;
  std::optional<std::string> error;
};

// The decoder's stages, one per reply kind: each gets the bytes after the kind and returns the
// reply, or nullopt with `why` set.
inline std::optional<Reply> refuse(std::string& why, std::string reason) {
  why = std::move(reason);
  return std::nullopt;
}

inline std::optional<Reply> decodeErrorReply(std::string_view bytes, std::string& why) {
  std::uint32_t length = 0;
  if (bytes.size() < sizeof length) return refuse(why, "truncated error reply");
  std::memcpy(&length, bytes.data(), sizeof length);
  bytes.remove_prefix(sizeof length);
  if (length > kMaxMessageBytes || bytes.size() != length)
    return refuse(why, "error reply of the wrong length");
  std::string message(bytes);
  for (char& c : message) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = ' ';
  }
  Reply reply;
  reply.error = message.empty() ? std::string("unknown error") : message;
  return reply;
}

inline std::optional<Reply> decodePointsReply(std::string_view bytes, std::string& why) {
  std::uint64_t count = 0;
  if (bytes.size() < sizeof count) return refuse(why, "truncated reply");
  std::memcpy(&count, bytes.data(), sizeof count);
  bytes.remove_prefix(sizeof count);
  if (count > kMaxPoints)
    return refuse(why, "point cloud has more than " + std::to_string(kMaxPoints) + " points");
  if (bytes.size() != count * 3 * sizeof(double))
    return refuse(why, "reply size does not match its point count");
  Reply reply;
  reply.is_points = true;
  reply.points.xyz.resize(count * 3);
  if (count > 0) std::memcpy(reply.points.xyz.data(), bytes.data(), bytes.size());
  for (std::size_t i = 0; i < reply.points.xyz.size(); ++i) {
    if (!std::isfinite(reply.points.xyz[i]))
      return refuse(why, "point " + std::to_string(i / 3) + " is not finite");
  }
  return reply;
}

inline std::optional<Reply> decodeMeshReply(std::string_view bytes, std::string& why) {
  std::uint64_t counts[2];
  if (bytes.size() < sizeof counts) return refuse(why, "truncated reply");
  std::memcpy(counts, bytes.data(), sizeof counts);
  bytes.remove_prefix(sizeof counts);
  if (counts[0] > kMaxVertices || counts[1] > kMaxTriangles) {
    return refuse(why, "mesh has more than " + std::to_string(kMaxVertices) + " vertices or " +
                           std::to_string(kMaxTriangles) + " triangles");
  }
  const std::size_t xyz_bytes = counts[0] * 3 * sizeof(double);
  const std::size_t index_bytes = counts[1] * 3 * sizeof(std::int32_t);
  if (bytes.size() != xyz_bytes + index_bytes)
    return refuse(why, "reply size does not match its vertex and triangle counts");
  Reply reply;
  reply.mesh.xyz.resize(counts[0] * 3);
  reply.mesh.triangles.resize(counts[1] * 3);
  // An empty vector's data() may be null, which memcpy must not get even for 0 bytes (found by
  // fuzz/fuzz_mesh: a PLY that assimp reads as no vertices at all).
  if (xyz_bytes > 0) std::memcpy(reply.mesh.xyz.data(), bytes.data(), xyz_bytes);
  if (index_bytes > 0)
    std::memcpy(reply.mesh.triangles.data(), bytes.data() + xyz_bytes, index_bytes);
  for (const double v : reply.mesh.xyz) {
    if (!std::isfinite(v)) return refuse(why, "mesh has a non-finite vertex");
  }
  for (const std::int32_t i : reply.mesh.triangles) {
    if (i < 0 || static_cast<std::uint64_t>(i) >= counts[0])
      return refuse(why, "mesh reader returned a vertex index out of range");
  }
  return reply;
}

/// Decodes `bytes` completely or returns nullopt with `why` set: wrong magic or kind, counts over
/// the caps, a size that does not match the counts exactly, a non-finite coordinate, an index out
/// of range. A helper's message is made one printable line.
inline std::optional<Reply> decode(std::string_view bytes, std::string& why) {
  if (bytes.size() < sizeof kMagic + 1 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    return refuse(
        why, "reply does not start with the protocol header (a mesh reader of another build?)");
  const char kind = bytes[sizeof kMagic];
  bytes.remove_prefix(sizeof kMagic + 1);
  if (kind == 'E') return decodeErrorReply(bytes, why);
  if (kind == 'P') return decodePointsReply(bytes, why);
  if (kind == 'M') return decodeMeshReply(bytes, why);
  return refuse(why, "unknown reply kind");
}

}  // namespace manipcd::mesh_reader
