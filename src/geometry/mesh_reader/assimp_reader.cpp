#include "geometry/mesh_reader/assimp_reader.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cstdint>
#include <stdexcept>

namespace manipcd::mesh_reader {
namespace {

void addNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, RawMesh& out) {
  const aiMatrix4x4 X = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    if (node.mMeshes[m] >= scene.mNumMeshes) continue;  // ValidateDataStructure rejects these
    const aiMesh& in = *scene.mMeshes[node.mMeshes[m]];
    const auto base = static_cast<std::int64_t>(out.xyz.size() / 3);
    if (base + in.mNumVertices > static_cast<std::int64_t>(kMaxVertices)) {
      throw std::runtime_error("mesh has more than " + std::to_string(kMaxVertices) + " vertices");
    }
    for (unsigned v = 0; v < in.mNumVertices; ++v) {
      const aiVector3D p = X * in.mVertices[v];
      out.xyz.insert(out.xyz.end(), {double{p.x}, double{p.y}, double{p.z}});
    }
    // Polygons are fanned here rather than by aiProcess_Triangulate: assimp 5.2's Triangulate
    // and SortByPType steps abort or crash on some malformed files (found by fuzz/fuzz_mesh).
    for (unsigned f = 0; f < in.mNumFaces; ++f) {
      const aiFace& face = in.mFaces[f];
      if (face.mNumIndices < 3) continue;  // points and lines
      bool in_range = true;
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        in_range &= face.mIndices[k] < in.mNumVertices;
      if (!in_range) continue;  // ValidateDataStructure rejects these; never index past the end
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
        if (out.triangles.size() / 3 >= kMaxTriangles) {
          throw std::runtime_error("mesh has more than " + std::to_string(kMaxTriangles) +
                                   " triangles");
        }
        for (const unsigned corner : {face.mIndices[0], face.mIndices[k], face.mIndices[k + 1]})
          out.triangles.push_back(static_cast<std::int32_t>(base + corner));
      }
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) addNode(scene, *node.mChildren[c], X, out);
}

}  // namespace

RawMesh readWithAssimp(const std::string& file) {
  // ValidateDataStructure runs first and rejects what an importer built wrong (face indices out of
  // range, ...) before the other steps use it: without it, a malformed OFF file made assimp abort
  // inside post-processing (found by fuzz/fuzz_mesh).
  Assimp::Importer importer;
  // Drop normals, colours and texture coordinates first so JoinIdenticalVertices merges on
  // position (STL stores a normal per face corner, which would keep every corner separate).
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS,
                              aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                  aiComponent_COLORS | aiComponent_TEXCOORDS);
  const aiScene* scene =
      importer.ReadFile(file, aiProcess_ValidateDataStructure | aiProcess_RemoveComponent |
                                  aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    const std::string reason = importer.GetErrorString();
    throw std::runtime_error("cannot read mesh" + (reason.empty() ? std::string() : ": " + reason));
  }
  RawMesh out;
  addNode(*scene, *scene->mRootNode, aiMatrix4x4(), out);
  return out;
}

}  // namespace manipcd::mesh_reader
