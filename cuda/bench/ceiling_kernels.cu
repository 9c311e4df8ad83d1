#include "ceiling_kernels.h"

#include <cuda_runtime.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "check_launch.h"
#include "cuda_check.h"
#include "device_buffer.h"
#include "event_timer.h"
#include "manipcd/core/statistics.h"
#include "point_test.cuh"

namespace manipcd::gpu::bench {

namespace {

using detail::DeviceBuffer;
using detail::Event;
using detail::Tuning;

constexpr int kChains = 8;

__global__ void ffmaKernel(float* out, int iters, float a, float b) {
  float x[kChains];
#pragma unroll
  for (int k = 0; k < kChains; ++k) x[k] = threadIdx.x * 1e-3f + k;
  for (int i = 0; i < iters; ++i) {
#pragma unroll
    for (int k = 0; k < kChains; ++k) x[k] = fmaf(x[k], a, b);
  }
  float s = 0;
#pragma unroll
  for (int k = 0; k < kChains; ++k) s += x[k];
  out[blockIdx.x * blockDim.x + threadIdx.x] = s;
}

constexpr int kRoofConfigs = 64;

template <int P>
__global__ void __launch_bounds__(Tuning::kThreads)
    rooflineKernel(const float* x, const float* y, const float* z, int n, const float4* boxes,
                   int num_boxes, int reps, float* out) {
  extern __shared__ float4 sb[];
  for (int i = threadIdx.x; i < 3 * num_boxes; i += blockDim.x) sb[i] = boxes[i];
  float px[P], py[P], pz[P];
  const int base = blockIdx.x * Tuning::kTilePoints + (threadIdx.x / 32) * Tuning::kWarpPoints;
#pragma unroll
  for (int k = 0; k < P; ++k) {
    const int i = (base + k * 32 + threadIdx.x % 32) % n;
    px[k] = x[i];
    py[k] = y[i];
    pz[k] = z[i];
  }
  __syncthreads();
  float acc = __int_as_float(0x7f800000);
  for (int r = 0; r < reps; ++r)
    for (int b = 0; b < num_boxes; ++b)
      acc = fminf(acc, detail::minScaledNorm<P>(sb[3 * b], sb[3 * b + 1], sb[3 * b + 2], px, py, pz));
  out[blockIdx.x * blockDim.x + threadIdx.x] = acc;
}

__global__ void emptyKernel(unsigned* flag) {
  if (flag && threadIdx.x == 0) {
    __threadfence_system();
    *reinterpret_cast<volatile unsigned*>(flag) = 1u;
  }
}

struct BigParam {
  float v[384];
};

__global__ void bigParamKernel(const BigParam p, float* out) {
  if (threadIdx.x == 0 && p.v[blockIdx.x % 384] == 12345.0f) out[0] = 1.0f;
}

__global__ void stackKernel(int n, float* out) {
  double a[200];  // 1.6 KB, indexed at run time -> local memory
  for (int i = 0; i < 200; ++i) a[(i * n) % 200] = i * 0.5;
  if (threadIdx.x == 0 && a[(threadIdx.x * 7 + n) % 200] == -1.0) out[0] = 1.0f;
}

__global__ void sharedKernel(float* out) {
  extern __shared__ float sh[];
  sh[threadIdx.x] = threadIdx.x;
  __syncthreads();
  if (sh[(threadIdx.x + 1) % blockDim.x] == -1.0f) out[0] = 1.0f;
}

__global__ void codeKernel(float x, float* out) {
  // ~2000 dependent-free instructions of straight-line code (unrolled): i-cache fetch cost.
#pragma unroll
  for (int i = 0; i < 500; ++i) x = fmaf(x, 1.0001f + i * 1e-7f, 1e-3f * i);
  if (x == -1.0f) out[0] = x;
}

__global__ void fkLatencyKernel(double q, float* out) {
  double x = q, y = 0;
  for (int i = 0; i < 7; ++i) {
    double s, c;
    sincos(x, &s, &c);
    y += s * c;
    x = x * 1.1 + 0.3;
  }
  if (y == -100.0) out[0] = 1.0f;
}

double medianOf(const std::vector<double>& v) { return percentile(v, 0.5); }

/// Median device time (ms) of `reps` launches on the legacy default stream, after a warm-up.
template <typename F>
float timeMs(F&& launch, int reps) {
  return static_cast<float>(medianOf(eventTimesMs(nullptr, 1, reps, launch)));
}

}  // namespace

double measureFfmaRate(int sm_count) {
  const int blocks = sm_count * 8, threads = 256, iters = 1 << 15;
  DeviceBuffer<float> out(static_cast<std::size_t>(blocks) * threads);
  const float ms = timeMs([&] {
    ffmaKernel<<<blocks, threads>>>(out.get(), iters, 0.999f, 1e-3f);
    MANIPCD_CUDA_CHECK(cudaGetLastError());
  }, 5);
  return static_cast<double>(blocks) * threads * iters * kChains / (ms * 1e-3);
}

double measurePointTestRoofline(int sm_count, int boxes_per_config) {
  constexpr int P = Tuning::kPointsPerThread;
  // Points on a sphere of radius 1 m, boxes far from it: free space, as the goal is stated.
  const int n = 18060;
  std::vector<float> hx(n), hy(n), hz(n);
  for (int i = 0; i < n; ++i) {
    const float t = 0.37f * i, u = 0.011f * i;
    hx[i] = std::cos(t) * std::sin(u);
    hy[i] = std::sin(t) * std::sin(u);
    hz[i] = std::cos(u);
  }
  const int nb = kRoofConfigs * boxes_per_config;
  std::vector<float4> hb(3 * nb);
  for (int b = 0; b < nb; ++b) {
    // Axis-aligned 0.1 m boxes centred 5 m away: scaled rows = e_k / h, offset = -c_k / h.
    const float c[3] = {5.0f + 0.01f * b, 0.3f, -0.2f};
    for (int k = 0; k < 3; ++k) {
      float r[4] = {0, 0, 0, -c[k] / 0.1f};
      r[k] = 1.0f / 0.1f;
      hb[3 * b + k] = make_float4(r[0], r[1], r[2], r[3]);
    }
  }
  DeviceBuffer<float> x(n), y(n), z(n);
  DeviceBuffer<float4> boxes(hb.size());
  MANIPCD_CUDA_CHECK(cudaMemcpy(x.get(), hx.data(), n * 4, cudaMemcpyHostToDevice));
  MANIPCD_CUDA_CHECK(cudaMemcpy(y.get(), hy.data(), n * 4, cudaMemcpyHostToDevice));
  MANIPCD_CUDA_CHECK(cudaMemcpy(z.get(), hz.data(), n * 4, cudaMemcpyHostToDevice));
  MANIPCD_CUDA_CHECK(cudaMemcpy(boxes.get(), hb.data(), boxes.bytes(), cudaMemcpyHostToDevice));
  const int blocks = sm_count * 8, reps = 64;
  DeviceBuffer<float> out(static_cast<std::size_t>(blocks) * Tuning::kThreads);
  const std::size_t smem = hb.size() * sizeof(float4);
  const float ms = timeMs([&] {
    rooflineKernel<P><<<blocks, Tuning::kThreads, smem>>>(x.get(), y.get(), z.get(), n, boxes.get(), nb,
                                                          reps, out.get());
    MANIPCD_CUDA_CHECK(cudaGetLastError());
  }, 5);
  const double tests = static_cast<double>(blocks) * Tuning::kThreads * P * nb * reps;
  return tests / (ms * 1e-3);
}

LaunchLatency measureLaunchLatency() {
  using Clock = std::chrono::steady_clock;
  detail::Stream stream;
  detail::PinnedBuffer<unsigned> flag(1);
  unsigned* flag_dev = flag.device();
  auto us = [](Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); };
  LaunchLatency r;
  std::vector<double> a, b, c;
  for (int i = 0; i < 2010; ++i) {
    auto t0 = Clock::now();
    emptyKernel<<<1, 32, 0, stream.get()>>>(nullptr);
    MANIPCD_CUDA_CHECK(cudaGetLastError());
    stream.sync();
    if (i >= 10) a.push_back(us(t0));
    *flag.get() = 0;
    t0 = Clock::now();
    emptyKernel<<<1, 32, 0, stream.get()>>>(flag_dev);
    MANIPCD_CUDA_CHECK(cudaGetLastError());
    while (*reinterpret_cast<volatile unsigned*>(flag.get()) == 0) {
    }
    if (i >= 10) b.push_back(us(t0));
  }
  stream.sync();
  cudaGraph_t g = nullptr;
  MANIPCD_CUDA_CHECK(cudaStreamBeginCapture(stream.get(), cudaStreamCaptureModeThreadLocal));
  emptyKernel<<<1, 32, 0, stream.get()>>>(nullptr);
  MANIPCD_CUDA_CHECK(cudaStreamEndCapture(stream.get(), &g));
  detail::GraphExec exec;
  exec.adopt(g);
  for (int i = 0; i < 2010; ++i) {
    const auto t0 = Clock::now();
    exec.launch(stream.get());
    stream.sync();
    if (i >= 10) c.push_back(us(t0));
  }
  r.sync_us = medianOf(a);
  r.flag_us = medianOf(b);
  r.graph_us = medianOf(c);
  return r;
}

KernelProbes measureKernelProbes() {
  detail::Stream stream;
  DeviceBuffer<float> out(1);
  auto time = [&](auto&& launch) { return 1e3 * medianOf(eventTimesMs(stream.get(), 10, 200, launch)); };
  KernelProbes p;
  cudaStream_t s = stream.get();
  p.empty_us = time([&] { emptyKernel<<<9, 256, 0, s>>>(nullptr); });
  BigParam bp{};
  p.big_param_us = time([&] { bigParamKernel<<<9, 256, 0, s>>>(bp, out.get()); });
  p.stack_us = time([&] { stackKernel<<<9, 256, 0, s>>>(3, out.get()); });
  p.shared_us = time([&] { sharedKernel<<<9, 256, 8192, s>>>(out.get()); });
  p.code_us = time([&] { codeKernel<<<9, 256, 0, s>>>(1.0f, out.get()); });
  p.fk_us = time([&] { fkLatencyKernel<<<9, 256, 0, s>>>(0.7, out.get()); });
  return p;
}

double measureCopyBandwidth(std::size_t bytes) {
  DeviceBuffer<char> a(bytes), b(bytes);
  MANIPCD_CUDA_CHECK(cudaMemset(a.get(), 1, bytes));
  const float ms = timeMs([&] {
    MANIPCD_CUDA_CHECK(cudaMemcpyAsync(b.get(), a.get(), bytes, cudaMemcpyDeviceToDevice));
  }, 10);
  return 2.0 * static_cast<double>(bytes) / (ms * 1e-3);
}

}  // namespace manipcd::gpu::bench
