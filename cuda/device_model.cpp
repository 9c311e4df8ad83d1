#include "device_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "manipcd/core/error.h"

namespace manipcd::gpu::detail {

namespace {

Pose toPose(const Iso3& X) {
  Pose p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.R[3 * i + j] = X.linear()(i, j);
    p.t[i] = X.translation()[i];
  }
  return p;
}

}  // namespace

ChainModel flattenRobot(const RobotModel& robot) {
  const std::string what = "GPU backend (" + robot.name() + ")";
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  if (links.size() > static_cast<std::size_t>(kMaxLinks))
    fail(what, std::to_string(links.size()) + " links, the GPU chain holds " + std::to_string(kMaxLinks));
  if (robot.numDof() > kMaxDof)
    fail(what, std::to_string(robot.numDof()) + " joints, the GPU chain holds " + std::to_string(kMaxDof));
  const auto& boxes = robot.collisionLinks();
  if (boxes.empty() || boxes.size() > static_cast<std::size_t>(kMaxBoxes))
    fail(what, std::to_string(boxes.size()) + " collision links, the GPU holds 1.." + std::to_string(kMaxBoxes));
  const auto& pairs = robot.selfCollisionPairs();
  if (pairs.size() > static_cast<std::size_t>(kMaxPairs))
    fail(what, std::to_string(pairs.size()) + " self-collision pairs, the GPU holds " + std::to_string(kMaxPairs));

  ChainModel m{};
  m.num_steps = static_cast<int>(links.size());
  m.num_dof = robot.numDof();
  m.X_WB = identityPose();
  for (std::size_t i = 0; i < links.size(); ++i) {
    ChainStep& s = m.steps[i];
    s.X_PJ = identityPose();
    s.axis_J[0] = s.axis_J[1] = 0.0;
    s.axis_J[2] = 1.0;
    const int j = links[i].parent_joint;
    if (j < 0) continue;  // a root sits at X_WB
    const Joint& J = joints[static_cast<std::size_t>(j)];
    if (J.parent_link < 0 || J.parent_link >= static_cast<int>(i))
      fail(what, "link '" + links[i].name + "' comes before its parent");
    s.parent = J.parent_link;
    s.type = J.type == JointType::kRevolute    ? kChainRevolute
             : J.type == JointType::kPrismatic ? kChainPrismatic
                                               : kChainFixed;
    s.dof = s.type == kChainFixed ? -1 : J.dof;
    s.X_PJ = toPose(J.X_PJ);
    const Vec3 a = J.axis_J.normalized();
    for (int k = 0; k < 3; ++k) s.axis_J[k] = a[k];
  }
  m.num_boxes = static_cast<int>(boxes.size());
  for (std::size_t b = 0; b < boxes.size(); ++b) {
    const Obb& obb = *links[static_cast<std::size_t>(boxes[b])].obb_L;
    m.box_link[b] = boxes[b];
    m.X_LB[b] = toPose(obb.X_FB);
    for (int k = 0; k < 3; ++k) m.half[b][k] = obb.half_extents[k];
  }
  auto slot = [&](int link) {
    const auto it = std::find(boxes.begin(), boxes.end(), link);
    if (it == boxes.end()) fail(what, "self-collision pair names a link without a box");
    return static_cast<int>(it - boxes.begin());
  };
  m.num_pairs = static_cast<int>(pairs.size());
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    m.pair_a[p] = slot(pairs[p].first);
    m.pair_b[p] = slot(pairs[p].second);
  }
  return m;
}

HostPoints flattenScene(const Scene& scene, int tile_points, int warp_points) {
  HostPoints h;
  flattenScene(scene, tile_points, warp_points, h);
  return h;
}

void flattenScene(const Scene& scene, int tile_points, int warp_points, HostPoints& h) {
  h.obstacle_begin.clear();
  h.obstacle_bounds.clear();
  std::size_t n = 0;
  for (const Obstacle& o : scene.obstacles) {
    h.obstacle_begin.push_back(static_cast<int>(n));
    n += o.samples.points.size();
  }
  h.obstacle_begin.push_back(static_cast<int>(n));
  if (n >= static_cast<std::size_t>(std::numeric_limits<int>::max() / 2))
    fail("GPU backend (" + scene.name + ")", "too many sample points");
  h.num_points = static_cast<int>(n);
  h.num_tiles = std::max<int>(1, static_cast<int>((n + tile_points - 1) / tile_points));
  const std::size_t padded = static_cast<std::size_t>(h.num_tiles) * tile_points;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  h.x.assign(padded, nan);
  h.y.assign(padded, nan);
  h.z.assign(padded, nan);
  std::size_t i = 0;
  for (const Obstacle& o : scene.obstacles) {
    const PointsSoA& p = o.samples.points;
    for (std::size_t k = 0; k < p.size(); ++k, ++i) {
      h.x[i] = static_cast<float>(p.x[k]);
      h.y[i] = static_cast<float>(p.y[k]);
      h.z[i] = static_cast<float>(p.z[k]);
    }
  }
  const std::size_t warps = padded / warp_points;
  const float inf = std::numeric_limits<float>::infinity();
  h.warp_bounds.resize(6 * warps);
  for (std::size_t w = 0; w < warps; ++w) {
    float lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
    for (std::size_t k = w * warp_points; k < (w + 1) * warp_points && k < n; ++k) {
      const float v[3] = {h.x[k], h.y[k], h.z[k]};
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], v[j]);
        hi[j] = std::max(hi[j], v[j]);
      }
    }
    for (int j = 0; j < 3; ++j) {
      h.warp_bounds[6 * w + j] = lo[j];
      h.warp_bounds[6 * w + 3 + j] = hi[j];
    }
  }
  for (std::size_t o = 0; o + 1 < h.obstacle_begin.size(); ++o) {
    float lo[3] = {inf, inf, inf}, hi[3] = {-inf, -inf, -inf};
    for (int k = h.obstacle_begin[o]; k < h.obstacle_begin[o + 1]; ++k) {
      const float v[3] = {h.x[k], h.y[k], h.z[k]};
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], v[j]);
        hi[j] = std::max(hi[j], v[j]);
      }
    }
    h.obstacle_bounds.insert(h.obstacle_bounds.end(), {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]});
  }
}

}  // namespace manipcd::gpu::detail
