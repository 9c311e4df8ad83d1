// FCL 0.7 as a baseline: primitives or triangle meshes in a dynamic AABB tree.
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>

#include "sim/bench_baselines.h"

namespace manipcd::sim {

namespace {

fcl::Transform3d toFcl(const Iso3& X) {
  fcl::Transform3d T = fcl::Transform3d::Identity();
  T.linear() = X.linear();
  T.translation() = X.translation();
  return T;
}

// The surface's triangles (polygons fanned) in an OBBRSS BVH, the frame of the surface.
std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> bvhOf(const PolygonMesh& s) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> v(s.vertices.begin(), s.vertices.end());
  std::vector<fcl::Triangle> tris;
  for (const std::vector<int>& f : s.faces)
    for (std::size_t k = 2; k < f.size(); ++k)
      tris.emplace_back(static_cast<std::size_t>(f[0]), static_cast<std::size_t>(f[k - 1]),
                        static_cast<std::size_t>(f[k]));
  model->beginModel();
  model->addSubModel(v, tris);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

class FclSurfaceCollider final : public SurfaceCollider {
 public:
  explicit FclSurfaceCollider(const PolygonMesh& surface_W) : surface_(bvhOf(surface_W)) {}
  bool collides(const Obb& box_W) const override {
    const Vec3 size = 2.0 * box_W.half_extents;
    auto shape = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
    const fcl::CollisionObjectd a(shape, toFcl(box_W.X_FB));
    const fcl::CollisionObjectd b(surface_, fcl::Transform3d::Identity());
    fcl::CollisionRequestd request;
    fcl::CollisionResultd result;
    fcl::collide(&a, &b, request, result);
    return result.isCollision();
  }

 private:
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> surface_;
};

struct QueryData {
  fcl::CollisionRequestd request;
  bool hit = false;
};

bool stopAtFirst(fcl::CollisionObjectd* a, fcl::CollisionObjectd* b, void* cdata) {
  auto* d = static_cast<QueryData*>(cdata);
  fcl::CollisionResultd result;
  fcl::collide(a, b, d->request, result);
  d->hit = result.isCollision();
  return d->hit;
}

class FclBaseline final : public Baseline {
 public:
  FclBaseline(const Scene& scene, std::span<const Obb> link_boxes_L, bool meshes) {
    for (const Obstacle& o : scene.obstacles) {
      std::shared_ptr<fcl::CollisionGeometryd> geometry;
      Iso3 X_WO = Iso3::Identity();
      Obb box;
      const PolygonMesh& s = o.surface_W;
      if (meshes || !o.convex) {
        geometry = bvhOf(s);
      } else if (obstacleAsBox(o, &box)) {
        const Vec3 size = 2.0 * box.half_extents;
        geometry = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
        X_WO = box.X_FB;
      } else {
        // A convex obstacle's surface is its solid's boundary (non-convex ones take the mesh
        // branch above).
        auto verts =
            std::make_shared<std::vector<fcl::Vector3d>>(s.vertices.begin(), s.vertices.end());
        auto faces = std::make_shared<std::vector<int>>();
        for (const std::vector<int>& f : s.faces) {
          faces->push_back(static_cast<int>(f.size()));
          faces->insert(faces->end(), f.begin(), f.end());
        }
        geometry = std::make_shared<fcl::Convexd>(verts, static_cast<int>(s.faces.size()), faces);
      }
      geometry->computeLocalAABB();
      auto obj = std::make_unique<fcl::CollisionObjectd>(geometry, toFcl(X_WO));
      obj->computeAABB();
      obstacles_.push_back(std::move(obj));
    }
    std::vector<fcl::CollisionObjectd*> raw;
    for (auto& o : obstacles_) raw.push_back(o.get());
    manager_.registerObjects(raw);
    manager_.setup();
    for (const Obb& b : link_boxes_L) {
      const Vec3 size = 2.0 * b.half_extents;
      auto shape = std::make_shared<fcl::Boxd>(size.x(), size.y(), size.z());
      links_.push_back(std::make_unique<fcl::CollisionObjectd>(shape));
    }
  }

  bool collides(std::span<const Obb> link_boxes_W) override {
    QueryData data;
    for (std::size_t i = 0; i < links_.size(); ++i) {
      fcl::CollisionObjectd& link = *links_[i];
      link.setTransform(toFcl(link_boxes_W[i].X_FB));
      link.computeAABB();
      manager_.collide(&link, &data, stopAtFirst);
      if (data.hit) return true;
    }
    return false;
  }

 private:
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> obstacles_;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> links_;
  fcl::DynamicAABBTreeCollisionManagerd manager_;
};

}  // namespace

bool fclBuilt() { return true; }

std::unique_ptr<SurfaceCollider> makeFclSurfaceCollider(const PolygonMesh& surface_W) {
  return std::make_unique<FclSurfaceCollider>(surface_W);
}

std::unique_ptr<Baseline> makeFclBaseline(const Scene& scene, std::span<const Obb> link_boxes_L,
                                          bool meshes) {
  return std::make_unique<FclBaseline>(scene, link_boxes_L, meshes);
}

}  // namespace manipcd::sim
