// What both builds of GpuChecker (CUDA and the stub) do alike around a batch: check its
// arguments, widen float rows, answer it on the CPU. Host code only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "manipcd/collision/checker.h"
#include "manipcd/gpu/gpu_checker.h"

namespace manipcd::gpu::detail {

/// A batch's joint values as the caller holds them: row-major, double or float.
struct QRows {
  const void* data = nullptr;
  bool f32 = false;
  std::size_t rowBytes(std::size_t dof) const { return dof * (f32 ? sizeof(float) : sizeof(double)); }
  const void* bytes(std::size_t row, std::size_t row_bytes) const {
    return static_cast<const std::uint8_t*>(data) + row * row_bytes;
  }
};

/// Throws Error naming GpuChecker::checkBatch when `values` joint values are not n rows of dof,
/// first_hits is neither empty nor of size n, or the margin is negative or not finite.
void checkBatchArgs(std::size_t values, std::size_t n, std::size_t dof, std::size_t hits, const Request& r);

/// Float rows as doubles (exact widening).
std::vector<double> widenRows(std::span<const float> q);

/// The batch on the CPU Checker (its SIMD lanes, all host threads): verdicts, and first pairs as
/// BatchHit (point -1) when first_hits is not empty. Contacts are not computed.
void cpuBatch(const Checker& cpu, std::span<const double> q, std::span<std::uint8_t> verdicts,
              const Request& request, std::span<BatchHit> first_hits);

}  // namespace manipcd::gpu::detail
