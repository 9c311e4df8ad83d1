// loadMeshFile: any format assimp reads, flattened into one triangle mesh. assimp runs in the
// helper executable (geometry/mesh_reader/), never here; this file checks what it hands back.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "manipcd/core/error.h"
#include "manipcd/geometry/mesh.h"
#include "geometry/mesh_reader/client.h"

namespace manipcd {
namespace {

// Exact-position key: assimp's JoinIdenticalVertices also compares normals etc., and it works per
// sub-mesh, so we join again on position alone across the whole file.
struct PositionKey {
  double x, y, z;
  bool operator==(const PositionKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    auto bits = [](double v) {
      if (v == 0.0) v = 0.0;  // -0 and +0 are the same vertex
      std::uint64_t u;
      std::memcpy(&u, &v, sizeof u);
      return u;
    };
    std::size_t h = bits(k.x);
    h = h * 0x9E3779B97F4A7C15ull ^ bits(k.y);
    h = h * 0x9E3779B97F4A7C15ull ^ bits(k.z);
    return h;
  }
};

/// assimp 5.2's PLY reader never returns on a header without an `end_header` line (found by
/// fuzz/fuzz_mesh), so such a file is rejected before assimp sees it. assimp recognises PLY by
/// its first bytes whatever the extension, and so does this check.
void checkPlyHeader(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) return;
  // A header is a few dozen short lines; bound the scan so a huge file is not read twice.
  constexpr std::size_t kMaxHeaderBytes = 1 << 20;
  std::size_t read = line.size();
  while (read < kMaxHeaderBytes && std::getline(in, line)) {
    read += line.size() + 1;
    // assimp also hangs on "end_headerX": only white space may follow the keyword.
    if (line.rfind("end_header", 0) == 0 &&
        line.find_first_not_of(" \t\r", 10) == std::string::npos)
      return;
  }
  fail(what, "cannot read mesh: PLY header has no end_header line");
}

/// Collada (.dae) stays supported: ROS robot descriptions commonly ship their meshes as .dae, and
/// a URDF that names one must load. But assimp 5.2's Collada reader never returns on an index
/// list (<p>, <h>) holding a character other than a digit, a sign or white space: it parses no
/// number there, does not advance, and appends zeros until memory runs out (found by
/// fuzz/fuzz_mesh). Such a file is rejected before assimp sees it. Entities, comments and CDATA
/// inside an index list are rejected too (they would hide the same characters); no exporter
/// writes them. Zipped Collada (.zae) cannot be checked this way and is refused.
void checkColladaIndexLists(const std::filesystem::path& file, const std::string& what) {
  std::string ext = file.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".zae") {
    fail(what, "unsupported mesh format: zipped Collada (.zae); unzip it and name the .dae file");
  }
  std::ifstream in(file, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // assimp recognises Collada by extension or by a <collada tag near the start, whatever the
  // extension; so does this check.
  std::string head = text.substr(0, 4096);
  for (char& c : head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".dae" && head.find("<collada") == std::string::npos) return;
  const auto isSpace = [](char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f';
  };
  for (std::size_t at = text.find('<'); at != std::string::npos; at = text.find('<', at + 1)) {
    if (at + 2 >= text.size() || (text[at + 1] != 'p' && text[at + 1] != 'h')) continue;
    const char after = text[at + 2];
    if (after != '>' && after != '/' && !isSpace(after)) continue;  // <param>, <polylist>, ...
    const char tag = text[at + 1];
    const std::size_t open_end = text.find('>', at);
    if (open_end == std::string::npos || text[open_end - 1] == '/') continue;  // <p/>
    const std::string close = std::string("</") + tag;
    std::size_t i = open_end + 1;
    for (; i < text.size() && text[i] != '<'; ++i) {
      const char c = text[i];
      if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || isSpace(c))) break;
    }
    if (i < text.size() && text.compare(i, close.size(), close) == 0) {
      at = i;
      continue;
    }
    const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + i, '\n'));
    fail(what, line,
         std::string("cannot read mesh: Collada <") + tag +
             "> index list holds something other than integers");
  }
}

}  // namespace

PolygonMesh loadMeshFile(const std::filesystem::path& file, const Vec3& scale) {
  const std::string what = file.string();
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) fail(what, "mesh file not found");
  if (!std::filesystem::is_regular_file(file, ec)) fail(what, "mesh path is not a regular file");
  if (!scale.allFinite() || (scale.array() == 0.0).any()) {
    fail(what, "mesh scale must be finite and non-zero in every axis");
  }

  checkPlyHeader(file, what);
  checkColladaIndexLists(file, what);

  const mesh_reader::RawMesh raw = mesh_reader::readIsolated(file, what);

  // Joined on position alone across the whole file, after scaling: assimp's JoinIdenticalVertices
  // works per sub-mesh. The reply's indices are in range (mesh_reader::decode checked them).
  PolygonMesh mesh;
  std::unordered_map<PositionKey, int, PositionHash> ids;
  std::vector<int> index(raw.xyz.size() / 3);
  for (std::size_t v = 0; v < index.size(); ++v) {
    const Vec3 p_F = Vec3(raw.xyz[3 * v], raw.xyz[3 * v + 1], raw.xyz[3 * v + 2]).cwiseProduct(scale);
    auto [it, inserted] = ids.try_emplace(PositionKey{p_F.x(), p_F.y(), p_F.z()},
                                          static_cast<int>(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(p_F);
    index[v] = it->second;
  }
  // A mirroring scale (odd number of negative factors) would turn faces inside out.
  const bool flip = scale.prod() < 0.0;
  for (std::size_t t = 0; t + 2 < raw.triangles.size(); t += 3) {
    int a = index[raw.triangles[t]], b = index[raw.triangles[t + 1]], c = index[raw.triangles[t + 2]];
    if (a == b || b == c || a == c) continue;  // collapsed by joining
    if (flip) std::swap(b, c);
    mesh.faces.push_back({a, b, c});
  }
  if (mesh.faces.empty()) fail(what, "mesh has no triangles");
  for (const Vec3& p : mesh.vertices) {
    if (!p.allFinite()) fail(what, "mesh has a non-finite vertex");
  }
  return mesh;
}

}  // namespace manipcd
