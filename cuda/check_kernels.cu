// The configuration-check kernels and their launcher (math lives in chain_math.h and
// point_test.cuh).
//
// Fused brute-force kernel: one block = one tile of points (in registers) x one chunk of
// configurations (poses and boxes in shared memory). Phases:
//   A  one thread per configuration: forward kinematics (double), link boxes -> shared memory
//      (one-configuration launches get the boxes from the host in the arguments instead)
//   B  self-collision pairs of I, spread over the tiles' blocks and their threads (SAT, float)
//   C  every thread tests its points against every box of every configuration of the chunk
// Obstacle-culled kernel: one warp per configuration, only obstacles whose bounds reach a box.
// Verdicts are 64-bit keys (chain_math.h), merged with atomicMin in the fused kernel, so the
// smallest key per configuration is the CPU checker's first colliding pair.
#include <cuda_runtime.h>

#include <algorithm>
#include <string>

#include "check_launch.h"
#include "cuda_check.h"
#include "point_test.cuh"

namespace manipcd::gpu::detail {

namespace {

constexpr int kScaledFloats = 12;  // three float4 rows
constexpr int kSatFloats = 15;     // raw::BoxW<float>
constexpr int kBoundsFloats = 6;
// Bounds used for culling are grown by this much (metres) beyond the float rounding of points
// and boxes (~1e-7 m at robot scale), so culling never drops a hit the full test would find.
constexpr double kCullPad = 1e-5;
// Added to |R_ij| in the float SAT against near-parallel edges.
constexpr float kSatEps = 1e-6f;

// Scaled units (multiples of a half extent) by which a warp's bounds must clear a box face before
// the warp is skipped: covers float rounding of the bounds test itself.
constexpr float kCullSlackScaled = 1e-4f;


// Shared memory per configuration of the fused kernel: the link poses of forward kinematics
// (double; in shared memory rather than a per-thread array, because a kernel with a stack frame
// pays ~6 us per launch on these machines: v3 in gpu-notes.md) and the boxes in their three forms.
// Each configuration's poses take steps * 12 doubles plus one of padding: with an odd stride in
// doubles the FK threads of a warp hit different banks.
__host__ __device__ constexpr int poseStride(int num_steps) { return num_steps * 12 + 1; }
__host__ __device__ constexpr int poseRegionBytes(int configs, int num_steps) {
  return (configs * poseStride(num_steps) * 8 + 15) / 16 * 16;
}
int sharedBytesPerConfig(int num_boxes, int num_steps, bool cull) {
  return poseStride(num_steps) * 8 +
         num_boxes * (kScaledFloats + kSatFloats + (cull ? kBoundsFloats : 0)) * static_cast<int>(sizeof(float));
}

}  // namespace

/// One box in the three shared-memory forms: scaled rows for the point test (float reciprocal of
/// the half extents: no double division on the critical path), raw::BoxW<float> for the SAT and
/// world bounds for culling (when `bounds` is not null).
MANIPCD_HD inline void packBox(const raw::BoxW<double>& box, float* scaled, float* sat, float* bounds) {
  for (int k = 0; k < 3; ++k) {
    const float inv_h = 1.0f / static_cast<float>(box.h[k]);
    double w = 0.0;
    for (int j = 0; j < 3; ++j) {
      scaled[4 * k + j] = static_cast<float>(box.axis[k][j]) * inv_h;
      w -= box.axis[k][j] * box.c[j];
    }
    scaled[4 * k + 3] = static_cast<float>(w) * inv_h;
  }
  const raw::BoxW<float> f = castBox<float>(box);
  for (int k = 0; k < 3; ++k) {
    sat[k] = f.c[k];
    sat[12 + k] = f.h[k];
    for (int j = 0; j < 3; ++j) sat[3 + 3 * k + j] = f.axis[k][j];
  }
  if (bounds) boxBounds(box, kCullPad, bounds, bounds + 3);
}

void hostBoxes(const ChainModel& model, const double* q, double margin, InlineBoxes& out) {
  Pose X_WL[kMaxLinks];
  forwardChain(model, q, X_WL);
  for (int b = 0; b < model.num_boxes && b < kMaxInlineBoxes; ++b)
    packBox(worldBox(model, b, X_WL[model.box_link[b]], margin), out.scaled[b], out.sat[b], out.bounds[b]);
}

namespace {

__device__ __forceinline__ int obstacleOf(const int* begin, int num_obstacles, int point) {
  int lo = 0, hi = num_obstacles - 1;  // largest o with begin[o] <= point
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (__ldg(begin + mid) <= point) lo = mid;
    else hi = mid - 1;
  }
  return lo;
}

/// Whether a warp's bounds (centre wc, half extent we) reach the slab |row . (p, 1)| <= 1.
__device__ __forceinline__ bool axisOverlap(const float4& r, const float (&wc)[3], const float (&we)[3]) {
  const float d = fabsf(fmaf(r.x, wc[0], fmaf(r.y, wc[1], fmaf(r.z, wc[2], r.w))));
  const float rad = fmaf(fabsf(r.x), we[0], fmaf(fabsf(r.y), we[1], fabsf(r.z) * we[2]));
  return d <= 1.0f + rad + kCullSlackScaled * (1.0f + rad);
}

__device__ __forceinline__ void packInline(const InlineBoxes& in, int b, float* scaled, float* sat, float* bounds) {
  for (int j = 0; j < 12; ++j) scaled[j] = in.scaled[b][j];
  for (int j = 0; j < 15; ++j) sat[j] = in.sat[b][j];
  if (bounds)
    for (int j = 0; j < 6; ++j) bounds[j] = in.bounds[b][j];
}

__device__ void finalize(const BatchLaunch& a);

/// The warp's kPointsPerThread points per lane in registers (index: tile, warp, then k*32 +
/// lane: coalesced); NaN, which no box contains, for a block that tests no points.
template <int P>
__device__ __forceinline__ void loadWarpPoints(const DeviceScene& s, int warp_base, int lane, bool none, float (&px)[P],
                                               float (&py)[P], float (&pz)[P]) {
#pragma unroll
  for (int k = 0; k < P; ++k) {
    const float nan = __int_as_float(0x7fc00000);
    px[k] = none ? nan : __ldg(s.x + warp_base + k * 32 + lane);
    py[k] = none ? nan : __ldg(s.y + warp_base + k * 32 + lane);
    pz[k] = none ? nan : __ldg(s.z + warp_base + k * 32 + lane);
  }
}

/// Box b (scaled rows r0..r2) against the warp's points in registers. Warp-uniform result: true
/// when some lane holds a point inside; then *key is this lane's smallest key (its smallest k is
/// its smallest point index), kNoHit for a lane with none, and the caller's atomicMin over the
/// lanes gives the warp's first sample.
template <int P>
__device__ __forceinline__ bool warpFirstHit(const float4& r0, const float4& r1, const float4& r2, const float (&px)[P],
                                             const float (&py)[P], const float (&pz)[P], int b, int warp_base, int lane,
                                             const DeviceScene& s, std::uint64_t* key) {
  const float mn = minScaledNorm<P>(r0, r1, r2, px, py, pz);
  if (!__any_sync(0xffffffffu, mn <= 1.0f)) return false;
  *key = kNoHit;
  if (mn <= 1.0f) {
#pragma unroll
    for (int k = 0; k < P; ++k) {
      if (scaledNorm(r0, r1, r2, px[k], py[k], pz[k]) <= 1.0f) {
        const int point = warp_base + k * 32 + lane;
        const int o = obstacleOf(s.obstacle_begin, s.num_obstacles, point);
        *key = envKey(b, o, s.num_obstacles, static_cast<std::uint32_t>(point - __ldg(s.obstacle_begin + o)));
        break;
      }
    }
  }
  return true;
}

/// The fused kernel's view of one block: its configurations and its shared memory.
struct FusedBlock {
  int tile, cfg0, C;          ///< point tile (blockIdx.y); first configuration; how many
  bool pair_block;            ///< the one-configuration launch's extra block: self pairs only
  std::uint64_t* keys;        ///< keys[cfg] (one-configuration launches: the block's own slot)
  double* poses;              ///< [C][poseStride]
  float *scaled, *sat, *bounds;  ///< [C][S][12], [C][S][15], [C][S][6] (culling only)
};

/// Phase A: the block's link boxes into shared memory, from the host's inline boxes or by FK
/// (one thread per configuration).
template <bool kCull>
__device__ __forceinline__ void fusedBoxes(const BatchLaunch& a, const FusedBlock& k, double* q_one) {
  const ChainModel& m = *a.model;
  const int S = a.num_boxes;
  if (a.use_inline_boxes) {
    const InlineBoxes& in = a.boxes_dev ? *a.boxes_dev : a.boxes;
    for (int i = threadIdx.x; i < S; i += blockDim.x)
      packInline(in, i, k.scaled + i * kScaledFloats, k.sat + i * kSatFloats,
                 kCull ? k.bounds + i * kBoundsFloats : nullptr);
  } else {
    if (!a.q && threadIdx.x < a.num_dof) q_one[threadIdx.x] = a.q_inline.v[threadIdx.x];
    __syncthreads();
  }
  if (!a.use_inline_boxes && threadIdx.x < k.C) {
    const int cfg = k.cfg0 + threadIdx.x;
    const double* q = a.q ? a.q + static_cast<long long>(cfg) * a.num_dof : q_one;
    Pose* X_WL = reinterpret_cast<Pose*>(k.poses + threadIdx.x * poseStride(a.num_steps));
    forwardChain(m, q, X_WL);
    for (int b = 0; b < S; ++b) {
      const int i = threadIdx.x * S + b;
      packBox(worldBox(m, b, X_WL[m.box_link[b]], a.margin), k.scaled + i * kScaledFloats, k.sat + i * kSatFloats,
              kCull ? k.bounds + i * kBoundsFloats : nullptr);
    }
  }
  __syncthreads();
}

/// Phase B: pair p of I belongs to tile p % tiles, so each pair is tested once per configuration
/// (one-configuration launches: all pairs in the extra block).
__device__ __forceinline__ void fusedSelfPairs(const BatchLaunch& a, const DeviceScene& s, const FusedBlock& k) {
  if (!a.self_collision || (a.use_inline_boxes && !k.pair_block)) return;
  const ChainModel& m = *a.model;
  const int S = a.num_boxes, np = m.num_pairs;
  for (int it = threadIdx.x; it < k.C * np; it += blockDim.x) {
    const int c = it / np, p = it % np;
    if (!k.pair_block && p % gridDim.y != k.tile) continue;
    const auto* boxes = reinterpret_cast<const raw::BoxW<float>*>(k.sat) + c * S;
    if (boxesOverlap(boxes[m.pair_a[p]], boxes[m.pair_b[p]], kSatEps))
      atomicMin(reinterpret_cast<unsigned long long*>(k.keys + k.cfg0 + c),
                static_cast<unsigned long long>(selfKey(p, S, s.num_obstacles)));
  }
}

/// Phase C: the warp's points in registers against every configuration's boxes, link order.
template <bool kCull, int P>
__device__ __forceinline__ void fusedPoints(const BatchLaunch& a, const DeviceScene& s, const FusedBlock& k,
                                            const float (&px)[P], const float (&py)[P], const float (&pz)[P],
                                            int warp_base, int lane, const float (&wlo)[3], const float (&whi)[3]) {
  const int S = a.num_boxes;
  for (int c = 0; c < k.C; ++c) {
    const int cfg = k.cfg0 + c;
    // Early exit: a configuration another block already decided is skipped (verdict only) or
    // scanned only up to the box of the best key so far (exact first hit).
    const unsigned long long known = __ldcg(reinterpret_cast<const unsigned long long*>(k.keys + cfg));
    int slot_end = S;
    if (known != kNoHit) {
      if (!a.exact_first_hit) continue;
      slot_end = min(S, static_cast<int>((known >> 32) / max(1, s.num_obstacles)) + 1);
    }
    const float4* box4 = reinterpret_cast<const float4*>(k.scaled + c * S * kScaledFloats);
    for (int b = 0; b < slot_end; ++b) {
      const float4 r0 = box4[3 * b], r1 = box4[3 * b + 1], r2 = box4[3 * b + 2];
      if constexpr (kCull) {
        // Warp-uniform: the warp's point bounds against the box's world bounds. (A further test
        // on the box's own axes culled too little here to pay for itself: v2 in gpu-notes.md.)
        const float* bd = k.bounds + (c * S + b) * kBoundsFloats;
        const bool touches = bd[0] <= whi[0] && bd[1] <= whi[1] && bd[2] <= whi[2] && bd[3] >= wlo[0] &&
                             bd[4] >= wlo[1] && bd[5] >= wlo[2];
        if (!touches) continue;
      }
      std::uint64_t key;
      if (warpFirstHit<P>(r0, r1, r2, px, py, pz, b, warp_base, lane, s, &key)) {
        if (key != kNoHit)
          atomicMin(reinterpret_cast<unsigned long long*>(k.keys + cfg), static_cast<unsigned long long>(key));
        break;  // later boxes only give larger keys
      }
    }
  }
}

template <bool kCull>
__global__ void __launch_bounds__(Tuning::kThreads, 2)
    checkBatchKernel(const __grid_constant__ BatchLaunch a, const __grid_constant__ DeviceScene s,
                     const int configs_per_block) {
  constexpr int P = Tuning::kPointsPerThread;
  extern __shared__ float4 smem4[];
  __shared__ double q_one[kMaxDof];  // the inline configuration, so FK can index it
  const int S = a.num_boxes;
  FusedBlock k;
  k.tile = blockIdx.y;
  // One-configuration launches with host slots: each block merges into its own key.
  k.keys = a.keys + (a.host_slots ? k.tile : 0);
  k.cfg0 = blockIdx.x * configs_per_block;
  k.C = min(configs_per_block, a.num_configs - k.cfg0);
  k.poses = reinterpret_cast<double*>(smem4);
  k.scaled = reinterpret_cast<float*>(reinterpret_cast<char*>(smem4) + poseRegionBytes(configs_per_block, a.num_steps));
  k.sat = k.scaled + configs_per_block * S * kScaledFloats;
  k.bounds = k.sat + configs_per_block * S * kSatFloats;
  // A one-configuration launch (inline boxes) gets one extra block row that tests the self pairs
  // alone, so no point block waits on a SAT before its point tests.
  k.pair_block = a.use_inline_boxes && k.tile == s.num_tiles;
  const int warp = threadIdx.x / 32, lane = threadIdx.x % 32;

  // Points first: their loads overlap phase A.
  const int warp_base = k.tile * Tuning::kTilePoints + warp * Tuning::kWarpPoints;
  float px[P], py[P], pz[P];
  loadWarpPoints<P>(s, warp_base, lane, k.pair_block, px, py, pz);
  float wlo[3] = {0, 0, 0}, whi[3] = {0, 0, 0};
  if constexpr (kCull) {
    const float* wb = s.warp_bounds + 6 * ((k.pair_block ? 0 : k.tile) * (Tuning::kThreads / 32) + warp);
    for (int j = 0; j < 3; ++j) {
      wlo[j] = __ldg(wb + j);
      whi[j] = __ldg(wb + 3 + j);
    }
  }
  fusedBoxes<kCull>(a, k, q_one);
  fusedSelfPairs(a, s, k);
  if (s.num_points > 0 && !k.pair_block) fusedPoints<kCull, P>(a, s, k, px, py, pz, warp_base, lane, wlo, whi);

  if (a.host_slots) {
    // No ticket and no system fence: the block's own key goes straight to its host slot (one
    // aligned 8-byte store, which the host reads whole), and the host takes the minimum.
    __syncthreads();
    if (threadIdx.x == 0) {
      unsigned long long* key = reinterpret_cast<unsigned long long*>(k.keys);
      const unsigned long long v = __ldcg(key);
      *key = kNoHit;
      *reinterpret_cast<volatile unsigned long long*>(a.host_slots + k.tile) = v;
    }
    return;
  }
  finalize(a);
}

/// The last block to finish publishes the keys (and the done flag) and leaves keys and ticket
/// ready for the next launch. Every thread of every block must call it.
__device__ void finalize(const BatchLaunch& a) {
  __shared__ int last_block;
  if (a.ticket) {
    __threadfence();  // this thread's key writes (plain stores in the culled kernel) before the ticket
    __syncthreads();
    if (threadIdx.x == 0) {
      __threadfence();
      const unsigned int done = atomicAdd(a.ticket, 1u);
      last_block = (done == gridDim.x * gridDim.y - 1) ? 1 : 0;
    }
    __syncthreads();
    if (last_block) {
      __threadfence();
      for (int i = threadIdx.x; i < a.num_configs; i += blockDim.x) {
        unsigned long long* k = reinterpret_cast<unsigned long long*>(a.keys + i);
        a.host_keys[i] = __ldcg(k);
        *k = kNoHit;
      }
      if (threadIdx.x == 0) *a.ticket = 0u;
      if (a.host_done) {
        __syncthreads();
        if (threadIdx.x == 0) {
          __threadfence_system();  // the keys reach the host before the flag does
          *reinterpret_cast<volatile unsigned int*>(a.host_done) = 1u;
        }
      }
    }
  }
}


constexpr int kCulledWarps = Tuning::kThreads / 32;

/// Floats of shared memory per warp in the culled kernel: one configuration's boxes in the three
/// forms, padded so that every warp's scaled rows start 16-byte aligned.
__host__ __device__ constexpr int culledFloatsPerWarp(int num_boxes) {
  return (num_boxes * (kScaledFloats + kSatFloats + kBoundsFloats) + 3) / 4 * 4;
}
/// Bytes of shared memory per warp of the culled kernel: link poses, then the boxes.
__host__ __device__ constexpr int culledBytesPerWarp(int num_boxes, int num_steps) {
  return num_steps * static_cast<int>(sizeof(Pose)) + culledFloatsPerWarp(num_boxes) * 4;
}

/// Obstacle o's point bounds against box b (world bounds bd, then the box's own three axes).
__device__ __forceinline__ bool obstacleMayMeetBox(const DeviceScene& s, int o, const float* bd, const float4& r0,
                                                   const float4& r1, const float4& r2) {
  const float* ob = s.obstacle_bounds + 6 * o;
  float lo[3], hi[3], c[3], e[3];
  for (int j = 0; j < 3; ++j) {
    lo[j] = __ldg(ob + j);
    hi[j] = __ldg(ob + 3 + j);
    c[j] = 0.5f * (lo[j] + hi[j]);
    e[j] = 0.5f * (hi[j] - lo[j]) * (1.0f + 1e-6f) + 1e-6f;
  }
  const bool bounds_meet = bd[0] <= hi[0] && bd[1] <= hi[1] && bd[2] <= hi[2] && bd[3] >= lo[0] && bd[4] >= lo[1] &&
                           bd[5] >= lo[2];
  return bounds_meet && axisOverlap(r0, c, e) && axisOverlap(r1, c, e) && axisOverlap(r2, c, e);
}

/// The warp's scan of obstacle ob's samples against box b: the key of its first sample inside
/// (warp-uniform), kNoHit when none is.
__device__ __forceinline__ std::uint64_t warpFirstSample(const DeviceScene& s, int ob, int b, const float4& r0,
                                                         const float4& r1, const float4& r2, int lane) {
  const int begin = __ldg(s.obstacle_begin + ob), end = __ldg(s.obstacle_begin + ob + 1);
  // kUnroll rows of 32 samples are loaded before any is tested, so their load latencies
  // overlap (one row at a time left each warp waiting on L1/L2 for every 32 samples).
  constexpr int kUnroll = 4;
  for (int i0 = begin; i0 < end; i0 += 32 * kUnroll) {
    float qx[kUnroll], qy[kUnroll], qz[kUnroll];
#pragma unroll
    for (int u = 0; u < kUnroll; ++u) {
      const int i = i0 + 32 * u + lane;
      const bool in = i < end;
      qx[u] = in ? __ldg(s.x + i) : __int_as_float(0x7fc00000);
      qy[u] = in ? __ldg(s.y + i) : __int_as_float(0x7fc00000);
      qz[u] = in ? __ldg(s.z + i) : __int_as_float(0x7fc00000);
    }
#pragma unroll
    for (int u = 0; u < kUnroll; ++u) {
      const unsigned h = __ballot_sync(0xffffffffu, scaledNorm(r0, r1, r2, qx[u], qy[u], qz[u]) <= 1.0f);
      if (h != 0u) return envKey(b, ob, s.num_obstacles, static_cast<std::uint32_t>(i0 + 32 * u + __ffs(h) - 1 - begin));
    }
  }
  return kNoHit;
}

/// Obstacle-culled kernel: one warp per configuration. For each link box in order, the lanes
/// test the obstacles' point bounds against the box (world bounds, then the box's own three axes);
/// only the points of the obstacles that pass are tested, 32 at a time. The first ballot with a
/// hit gives the smallest sample index of the first colliding (box, obstacle) pair, so the key is
/// the CPU's first pair exactly and the configuration ends there.
__global__ void __launch_bounds__(Tuning::kThreads, 2)
    checkCulledKernel(const __grid_constant__ BatchLaunch a, const __grid_constant__ DeviceScene s) {
  extern __shared__ float4 smem4[];
  __shared__ double q_one[kMaxDof];
  const int S = a.num_boxes;
  const int warp = threadIdx.x / 32, lane = threadIdx.x % 32;
  const int cfg = blockIdx.x * kCulledWarps + warp;
  const ChainModel& m = *a.model;
  if (!a.q && threadIdx.x < a.num_dof) q_one[threadIdx.x] = a.q_inline.v[threadIdx.x];
  __syncthreads();
  if (cfg < a.num_configs) {  // warp-uniform
    char* mine = reinterpret_cast<char*>(smem4) + warp * culledBytesPerWarp(S, a.num_steps);
    Pose* X_WL = reinterpret_cast<Pose*>(mine);
    float* scaled = reinterpret_cast<float*>(X_WL + a.num_steps);
    float* sat = scaled + S * kScaledFloats;
    float* bounds = sat + S * kSatFloats;
    if (a.use_inline_boxes) {
      const InlineBoxes& in = a.boxes_dev ? *a.boxes_dev : a.boxes;
      for (int b = lane; b < S; b += 32)
        packInline(in, b, scaled + b * kScaledFloats, sat + b * kSatFloats, bounds + b * kBoundsFloats);
    } else {
      // Lane i computes step i's own transform (the sincos in parallel), lane 0 chains them in
      // shared memory, then each of the first S lanes packs one box.
      const double* q = a.q ? a.q + static_cast<long long>(cfg) * a.num_dof : q_one;
      for (int i = lane; i < a.num_steps; i += 32) X_WL[i] = localStepPose(m, i, q);
      __syncwarp();
      if (lane == 0) chainLocalPoses(m, X_WL);
      __syncwarp();
      if (lane < S)
        packBox(worldBox(m, lane, X_WL[m.box_link[lane]], a.margin), scaled + lane * kScaledFloats,
                sat + lane * kSatFloats, bounds + lane * kBoundsFloats);
    }
    __syncwarp();

    const int nobs = s.num_obstacles;
    std::uint64_t key = kNoHit;  // warp-uniform: only ever set from ballots
    const float4* box4 = reinterpret_cast<const float4*>(scaled);
    for (int b = 0; b < S && key == kNoHit; ++b) {
      const float4 r0 = box4[3 * b], r1 = box4[3 * b + 1], r2 = box4[3 * b + 2];
      for (int o0 = 0; o0 < nobs && key == kNoHit; o0 += 32) {
        const int o = o0 + lane;
        unsigned mask = __ballot_sync(0xffffffffu, o < nobs && obstacleMayMeetBox(s, o, bounds + b * kBoundsFloats, r0, r1, r2));
        while (mask != 0u && key == kNoHit) {
          const int ob = o0 + __ffs(mask) - 1;
          mask &= mask - 1u;
          key = warpFirstSample(s, ob, b, r0, r1, r2, lane);
        }
      }
    }
    if (key == kNoHit && a.self_collision) {
      const auto* boxes = reinterpret_cast<const raw::BoxW<float>*>(sat);
      for (int p0 = 0; p0 < m.num_pairs && key == kNoHit; p0 += 32) {
        const int p = p0 + lane;
        const bool hit = p < m.num_pairs && boxesOverlap(boxes[m.pair_a[p]], boxes[m.pair_b[p]], kSatEps);
        const unsigned h = __ballot_sync(0xffffffffu, hit);
        if (h != 0u) key = selfKey(p0 + __ffs(h) - 1, S, nobs);
      }
    }
    if (lane == 0) a.keys[cfg] = key;
  }
  finalize(a);
}

/// The resident kernel: the fused kernel's one-configuration path (inline boxes, points in
/// registers, self pairs in the last block) in a loop that waits for the host's next query.
/// Thread 0 of each block polls the device mailbox's seq with volatile loads (served by L2, which
/// the host's copies write through), the block follows through shared memory.
__global__ void __launch_bounds__(Tuning::kThreads, 1)
    residentKernel(const __grid_constant__ ResidentLaunch a, const __grid_constant__ DeviceScene s) {
  constexpr int P = Tuning::kPointsPerThread;
  __shared__ float4 box4[kMaxInlineBoxes * 3];
  __shared__ raw::BoxW<float> sat[kMaxInlineBoxes];
  __shared__ unsigned long long best;
  __shared__ unsigned int s_seq;
  __shared__ int s_stop, s_self;
  const int S = a.num_boxes;
  const int tile = blockIdx.x;
  const bool pair_block = tile == s.num_tiles;
  const int warp = threadIdx.x / 32, lane = threadIdx.x % 32;
  const int warp_base = (pair_block ? 0 : tile) * Tuning::kTilePoints + warp * Tuning::kWarpPoints;
  float px[P], py[P], pz[P];
  loadWarpPoints<P>(s, warp_base, lane, pair_block, px, py, pz);
  const volatile ResidentMailbox* mb = a.mailbox;
  unsigned int last = 0;
  for (;;) {
    if (threadIdx.x == 0) {
      unsigned int seq = last;
      int stop = 0;
      do {
        seq = mb->seq;
        stop = static_cast<int>(mb->stop);
      } while (seq == last && !stop);
      __threadfence();  // the body is read after the seq that published it
      s_self = mb->self_collision;
      s_seq = seq;
      s_stop = stop;
      best = kNoHit;
    }
    __syncthreads();
    if (s_stop) return;
    last = s_seq;
    if (pair_block) {
      const volatile float* sat_src = &mb->sat[0][0];
      for (int i = threadIdx.x; i < S * 15; i += blockDim.x) {
        const int b = i / 15, j = i % 15;
        const float v = sat_src[b * 15 + j];
        if (j < 3) sat[b].c[j] = v;
        else if (j < 12) sat[b].axis[(j - 3) / 3][(j - 3) % 3] = v;
        else sat[b].h[j - 12] = v;
      }
    } else {
      const volatile float* scaled_src = &mb->scaled[0][0];
      for (int i = threadIdx.x; i < S * 12; i += blockDim.x) reinterpret_cast<float*>(box4)[i] = scaled_src[i];
    }
    __syncthreads();
    if (pair_block) {
      if (s_self) {
        const ChainModel& m = *a.model;
        for (int p = threadIdx.x; p < m.num_pairs; p += blockDim.x)
          if (boxesOverlap(sat[m.pair_a[p]], sat[m.pair_b[p]], kSatEps))
            atomicMin(&best, static_cast<unsigned long long>(selfKey(p, S, s.num_obstacles)));
      }
    } else if (s.num_points > 0) {
      for (int b = 0; b < S; ++b) {
        const float4 r0 = box4[3 * b], r1 = box4[3 * b + 1], r2 = box4[3 * b + 2];
        std::uint64_t key;
        if (warpFirstHit<P>(r0, r1, r2, px, py, pz, b, warp_base, lane, s, &key)) {
          if (key != kNoHit) atomicMin(&best, static_cast<unsigned long long>(key));
          break;  // later boxes only give larger keys
        }
      }
    }
    __syncthreads();
    if (threadIdx.x == 0) {
      volatile ResidentSlot* slot = a.slots + tile;
      slot->key = best;
      __threadfence_system();  // the key reaches the host before the seq that vouches for it
      slot->seq = last;
    }
  }
}

}  // namespace

void launchResident(const ResidentLaunch& a, const DeviceScene& s, const Tuning& t, int sm_count,
                    cudaStream_t stream) {
  if (!a.model || !a.mailbox || !a.slots)
    throw GpuError(cudaErrorInvalidValue, "launchResident: null pointer");
  if (a.num_boxes <= 0 || a.num_boxes > kMaxInlineBoxes)
    throw GpuError(cudaErrorInvalidValue, "launchResident: the resident kernel carries at most " +
                                              std::to_string(kMaxInlineBoxes) + " boxes");
  int per_sm = 0;
  MANIPCD_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, residentKernel, Tuning::kThreads, 0));
  const int blocks = residentBlocks(s);
  // Every block spins until the host stops it: a block that could not be scheduled beside the
  // others would never run, and its slot would never answer.
  if (blocks > per_sm * sm_count / 2)
    throw GpuError(cudaErrorInvalidConfiguration, "launchResident: " + std::to_string(blocks) +
                                                      " blocks would take more than half the GPU");
  (void)t;
  residentKernel<<<static_cast<unsigned>(blocks), Tuning::kThreads, 0, stream>>>(a, s);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

Tuning tuningFor(const cudaDeviceProp& prop) {
  Tuning t;
  t.shared_bytes_limit = static_cast<int>(std::min<std::size_t>(prop.sharedMemPerBlock, 48 * 1024));
  // The fused kernel keeps up to 64 configurations' poses and boxes in shared memory: opt in to
  // more than the default 48 KB per block (2 blocks of ~100 KB still fit an SM's 228 KB).
  t.shared_bytes_limit = static_cast<int>(std::min<std::size_t>(prop.sharedMemPerBlockOptin, 100 * 1024));
  for (const void* f : {reinterpret_cast<const void*>(checkBatchKernel<false>),
                        reinterpret_cast<const void*>(checkBatchKernel<true>)})
    MANIPCD_CUDA_CHECK(cudaFuncSetAttribute(f, cudaFuncAttributeMaxDynamicSharedMemorySize, t.shared_bytes_limit));
  int a = 0, b = 0;
  MANIPCD_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&a, checkBatchKernel<false>, Tuning::kThreads,
                                                                   t.shared_bytes_limit));
  MANIPCD_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&b, checkBatchKernel<true>, Tuning::kThreads,
                                                                   t.shared_bytes_limit));
  t.blocks_per_sm = std::max(1, std::min(a, b));
  return t;
}

void reserveKernelStack() {
  std::size_t need = 0;
  for (const void* f : {reinterpret_cast<const void*>(checkBatchKernel<false>),
                        reinterpret_cast<const void*>(checkBatchKernel<true>),
                        reinterpret_cast<const void*>(checkCulledKernel)}) {
    cudaFuncAttributes attr{};
    MANIPCD_CUDA_CHECK(cudaFuncGetAttributes(&attr, f));
    need = std::max(need, attr.localSizeBytes);
  }
  std::size_t current = 0;
  MANIPCD_CUDA_CHECK(cudaDeviceGetLimit(&current, cudaLimitStackSize));
  if (need > current) MANIPCD_CUDA_CHECK(cudaDeviceSetLimit(cudaLimitStackSize, need));
}

LaunchShape launchShape(const BatchLaunch& a, const DeviceScene& s, const Tuning& t, int sm_count) {
  LaunchShape sh;
  if (a.obstacle_cull) {
    sh.tiles = 1;
    sh.configs_per_block = kCulledWarps;
    sh.chunks = (a.num_configs + kCulledWarps - 1) / kCulledWarps;
    sh.shared_bytes = kCulledWarps * culledBytesPerWarp(a.num_boxes, a.num_steps);
    return sh;
  }
  sh.tiles = std::max(1, s.num_tiles) + (a.use_inline_boxes && a.self_collision ? 1 : 0);
  // One full wave: as many chunks as leave every tile's block resident at once.
  const long long slots = static_cast<long long>(sm_count) * t.blocks_per_sm;
  const long long chunks_per_wave = std::max<long long>(1, slots / sh.tiles);
  long long cpb = (a.num_configs + chunks_per_wave - 1) / chunks_per_wave;
  cpb = std::clamp<long long>(cpb, 1, t.max_configs_per_block);
  const int per_config = sharedBytesPerConfig(a.num_boxes, a.num_steps, a.cull);
  if (per_config > 0) cpb = std::min<long long>(cpb, (t.shared_bytes_limit - 16) / per_config);
  sh.configs_per_block = static_cast<int>(cpb);
  sh.chunks = sh.configs_per_block > 0
                  ? static_cast<int>((a.num_configs + sh.configs_per_block - 1) / sh.configs_per_block)
                  : 0;
  sh.shared_bytes = poseRegionBytes(sh.configs_per_block, a.num_steps) +
                    sh.configs_per_block * (per_config - poseStride(a.num_steps) * 8);
  return sh;
}

void launchCheckBatch(const BatchLaunch& a, const DeviceScene& s, const Tuning& t, int sm_count,
                      cudaStream_t stream) {
  auto bad = [](const std::string& why) {
    throw GpuError(cudaErrorInvalidValue, "launchCheckBatch: " + why);
  };
  if (!a.model || !a.keys) bad("model and keys must be device pointers");
  if (a.num_configs <= 0) bad("num_configs must be > 0");
  if (a.num_dof < 0 || a.num_dof > kMaxDof) bad("num_dof out of range");
  if (a.num_boxes <= 0 || a.num_boxes > kMaxBoxes) bad("num_boxes out of range");
  if (a.num_steps <= 0 || a.num_steps > kMaxLinks) bad("num_steps out of range");
  if (!a.q && a.num_configs != 1) bad("inline q carries one configuration");
  if (a.ticket && !a.host_keys) bad("a ticket needs host_keys");
  if (a.host_done && !a.ticket) bad("host_done needs a ticket");
  if (a.host_slots && (a.num_configs != 1 || a.ticket || a.obstacle_cull))
    bad("host slots are for one configuration on the fused kernel, without a ticket");
  if (a.boxes_dev && !a.use_inline_boxes) bad("boxes_dev needs use_inline_boxes");
  if (a.use_inline_boxes && (a.num_configs != 1 || a.num_boxes > kMaxInlineBoxes))
    bad("inline boxes carry one configuration of at most " + std::to_string(kMaxInlineBoxes) + " boxes");
  if (!s.x || !s.y || !s.z || !s.obstacle_begin || (a.cull && !s.warp_bounds))
    bad("scene arrays missing");
  const LaunchShape sh = launchShape(a, s, t, sm_count);
  if (sh.configs_per_block < 1)
    bad("one configuration's boxes need " +
        std::to_string(sharedBytesPerConfig(a.num_boxes, a.num_steps, a.cull)) +
        " bytes of shared memory, over the limit of " + std::to_string(t.shared_bytes_limit) +
        "; lower kMaxBoxes or split the robot");
  if (sh.tiles > 65535) bad("too many point tiles for gridDim.y (65535)");
  if (a.obstacle_cull) {
    if (!s.obstacle_bounds) bad("obstacle bounds missing");
    checkCulledKernel<<<static_cast<unsigned>(sh.chunks), Tuning::kThreads, sh.shared_bytes, stream>>>(a, s);
    MANIPCD_CUDA_CHECK(cudaGetLastError());
    return;
  }
  const dim3 grid(static_cast<unsigned>(sh.chunks), static_cast<unsigned>(sh.tiles));
  if (a.cull)
    checkBatchKernel<true><<<grid, Tuning::kThreads, sh.shared_bytes, stream>>>(a, s, sh.configs_per_block);
  else
    checkBatchKernel<false><<<grid, Tuning::kThreads, sh.shared_bytes, stream>>>(a, s, sh.configs_per_block);
  MANIPCD_CUDA_CHECK(cudaGetLastError());
}

}  // namespace manipcd::gpu::detail
