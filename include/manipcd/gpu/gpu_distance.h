// Batched signed distances on the GPU: for B configurations, the least signed distance from each
// link box to all obstacle samples (the quantity of DistanceQuery's per_link, see
// collision/distance.h for what it bounds). CUDA-free header; builds without CUDA answer with the
// CPU DistanceQuery.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "manipcd/collision/distance.h"
#include "manipcd/robot/robot_model.h"
#include "manipcd/scene/scene.h"

namespace manipcd::gpu {

/// One (configuration, link box) entry.
struct LinkSampleDistance {
  /// Signed distance in metres to the nearest sample (DistanceQuery's closed form), +inf when
  /// the scene has no samples.
  float distance = 0.0f;
  int obstacle = -1;        ///< obstacle of the nearest sample; -1 when there is none
  std::int32_t point = -1;  ///< sample index within that obstacle
};

/// Computes per_link distances for many configurations at once.
///
/// Device path: forward kinematics in double on the device (the check kernels' chain math), link
/// boxes and samples in float, every sample against every box (no pruning: the cost is B x boxes x
/// samples point-box distances). Precision: samples are rounded to float and the box test runs in
/// float, so a distance differs from the CPU's double value by about 1e-6 m at robot scale; when
/// two samples are that close in distance the argmin may pick either. tests/gpu/
/// test_gpu_distance.cpp states and checks the band.
///
/// Fallback: without a usable device, or after a CUDA call fails, one line goes to stderr and the
/// CPU DistanceQuery answers (double, pruned); usesGpu() then says false. Calls are serialised
/// internally; use one object per thread for concurrent queries.
class GpuDistance {
 public:
  /// Throws Error for problems of the robot or scene (e.g. more links than the device chain holds).
  GpuDistance(const RobotModel& robot, const Scene& scene);
  ~GpuDistance();
  GpuDistance(GpuDistance&&) noexcept;
  GpuDistance& operator=(GpuDistance&&) noexcept;

  bool usesGpu() const;
  /// The device description, or the reason for the CPU fallback.
  const std::string& status() const;
  /// Number of link boxes per configuration (RobotModel::collisionLinks().size()).
  int numBoxes() const;

  /// q_rowmajor: B configurations of numDof() values (validated by the caller). out: B x
  /// numBoxes() entries, configuration-major, boxes in collisionLinks() order. Link boxes grow
  /// by `margin` (metres, finite, >= 0). B = 0 does nothing. Throws Error on mismatched sizes or
  /// a bad margin.
  void computeBatch(std::span<const double> q_rowmajor, std::span<LinkSampleDistance> out,
                    double margin = 0.0) const;

  /// The CPU query used for fallbacks (and for references in tests).
  const DistanceQuery& cpu() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace manipcd::gpu
