// Mesh files through the mesh reader helper (assimp in its own process, started per load), then
// on through the scene loader as an obstacle (hull, solid check, sampling). A crash or hang of
// assimp ends the helper and must come back as manipcd::Error; anything else is a finding here.
// assimp picks the importer by extension, so the first input byte chooses it:
// 's' STL, 'o' OBJ, 'p' PLY, 'f' OFF, 'd' Collada (others: by value modulo 5); the rest is the
// file. A mesh that loads is then loaded as an obstacle, once convex and once as a general mesh.
#include "fuzz/fuzz_common.h"
#include "manipcd/scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace manipcd;
  if (size < 1) return 0;
  static constexpr const char* kByLetter = "sopfd";
  static constexpr const char* kExt[] = {"stl", "obj", "ply", "off", "dae"};
  int format = data[0] % 5;
  for (int i = 0; i < 5; ++i)
    if (data[0] == kByLetter[i]) format = i;
  const std::string name = std::string("mesh.") + kExt[format];
  const auto mesh = fuzz::writeInput(name, {reinterpret_cast<const char*>(data) + 1, size - 1});
  bool loaded = false;
  fuzz::expectOnlyManipcdErrors([&] {
    (void)loadMeshFile(mesh);
    loaded = true;
  });
  // The scene loader reads the same file the same way; a file refused above would be refused
  // there again, at the cost of two more helper processes.
  if (!loaded) return 0;
  for (const char* convex : {"true", "false"}) {
    const auto yaml = fuzz::writeInput(
        "scene.yaml", "obstacles:\n  - name: m\n    mesh: {file: " + name + ", convex: " + convex +
                          "}\n    sampling: {subdivisions: 2}\n");
    fuzz::expectOnlyManipcdErrors([&] { (void)loadScene(yaml); });
  }
  return 0;
}
