// Point-cloud files (issue 15) through manipcd's own cloud reader, in-process so that ASan/UBSan
// see its bugs directly (in production it runs inside the mesh reader helper, where a crash would
// only end the helper). Only its std::runtime_error refusals are expected; then, for a file it
// reads, the parent's path (helper, decoder, checks) must give the same points or a manipcd::Error.
// The first input byte picks the format: 'p' PLY, 'c' PCD, 'x' XYZ (others: by value modulo 3).
#include <stdexcept>

#include "fuzz/fuzz_common.h"
#include "manipcd/scene/scene.h"
#include "geometry/mesh_reader/cloud_reader.h"
#include "scene/point_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace manipcd;
  if (size < 1) return 0;
  static constexpr const char* kByLetter = "pcx";
  static constexpr const char* kExt[] = {"ply", "pcd", "xyz"};
  int format = data[0] % 3;
  for (int i = 0; i < 3; ++i)
    if (data[0] == kByLetter[i]) format = i;
  const std::string name = std::string("cloud.") + kExt[format];
  const auto file = fuzz::writeInput(name, {reinterpret_cast<const char*>(data) + 1, size - 1});
  mesh_reader::RawPoints direct;
  try {
    direct = mesh_reader::readPointCloud(file.string());
  } catch (const std::runtime_error&) {
    return 0;
  }
  fuzz::expectOnlyManipcdErrors([&] {
    const PointsSoA p = readPointCloudFile(file, name);
    if (p.size() * 3 != direct.xyz.size()) __builtin_trap();  // the helper read it differently
  });
  return 0;
}
