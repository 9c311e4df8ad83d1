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

namespace {
// lo xyz, hi xyz of the points [b, e) (inverted when empty). The points are finite (the scene's
// checks), so `v < lo ? v : lo` is a minimum, and eight independent lanes let the compiler use
// vector compares instead of one chain of dependent ones.
void pointBounds(const HostPoints& h, std::size_t b, std::size_t e, float* out) {
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<float>* axis[3] = {&h.x, &h.y, &h.z};
  for (int j = 0; j < 3; ++j) {
    const float* v = axis[j]->data();
    float lo[8], hi[8];
    std::fill(lo, lo + 8, inf);
    std::fill(hi, hi + 8, -inf);
    std::size_t k = b;
    for (; k + 8 <= e; k += 8)
      for (int l = 0; l < 8; ++l) {
        lo[l] = v[k + l] < lo[l] ? v[k + l] : lo[l];
        hi[l] = v[k + l] > hi[l] ? v[k + l] : hi[l];
      }
    for (; k < e; ++k) {
      lo[0] = v[k] < lo[0] ? v[k] : lo[0];
      hi[0] = v[k] > hi[0] ? v[k] : hi[0];
    }
    out[j] = *std::min_element(lo, lo + 8);
    out[3 + j] = *std::max_element(hi, hi + 8);
  }
}

void growBounds(float* box, const float* other) {
  for (int j = 0; j < 3; ++j) {
    box[j] = std::min(box[j], other[j]);
    box[3 + j] = std::max(box[3 + j], other[3 + j]);
  }
}
}  // namespace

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
  // One axis at a time (three streams, not six), NaN only in the padding.
  for (int j = 0; j < 3; ++j) {
    std::vector<float>& dst = j == 0 ? h.x : j == 1 ? h.y : h.z;
    dst.resize(padded);
    float* d = dst.data();
    for (const Obstacle& o : scene.obstacles) {
      const std::vector<double>& src = j == 0 ? o.samples.points.x : j == 1 ? o.samples.points.y : o.samples.points.z;
      for (double v : src) *d++ = static_cast<float>(v);
    }
    std::fill(d, dst.data() + padded, nan);
  }
  const std::size_t warps = padded / warp_points;
  const std::size_t wp = static_cast<std::size_t>(warp_points);
  h.warp_bounds.resize(6 * warps);
  for (std::size_t w = 0; w < warps; ++w)
    pointBounds(h, w * wp, std::min(n, (w + 1) * wp), &h.warp_bounds[6 * w]);
  // An obstacle's bounds: its whole warps' bounds, and the points of the warps it shares with a
  // neighbour (a running minimum over 300,000 points took longer than the rest of the flattening).
  for (std::size_t o = 0; o + 1 < h.obstacle_begin.size(); ++o) {
    const std::size_t b = static_cast<std::size_t>(h.obstacle_begin[o]);
    const std::size_t e = static_cast<std::size_t>(h.obstacle_begin[o + 1]);
    const std::size_t wb = (b + wp - 1) / wp, we = e / wp;  // the whole warps [wb, we)
    float box[6];
    if (wb >= we) {
      pointBounds(h, b, e, box);
    } else {
      pointBounds(h, b, wb * wp, box);
      float part[6];
      pointBounds(h, we * wp, e, part);
      growBounds(box, part);
      for (std::size_t w = wb; w < we; ++w) growBounds(box, &h.warp_bounds[6 * w]);
    }
    h.obstacle_bounds.insert(h.obstacle_bounds.end(), box, box + 6);
  }
}

}  // namespace manipcd::gpu::detail
