// Raw layer (MuJoCo's pipeline -> adapter -> raw kernel): points against one box, on plain arrays,
// no Eigen, so the same code compiles for the GPU.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#if defined(__CUDACC__)
#define MANIPCD_HD __host__ __device__
#else
#define MANIPCD_HD
#endif

namespace manipcd::raw {

/// A box in the world frame: centre, its three unit axes (world), half extents along them.
template <typename T>
struct BoxW {
  T c[3];
  T axis[3][3];  ///< axis[k] is the box's k-th axis in world coordinates
  T h[3];
};

/// Coordinates of p in the box frame (p - c projected on the axes).
template <typename T>
MANIPCD_HD inline void toBoxFrame(const BoxW<T>& b, T px, T py, T pz, T out[3]) {
  const T dx = px - b.c[0], dy = py - b.c[1], dz = pz - b.c[2];
  for (int k = 0; k < 3; ++k) out[k] = b.axis[k][0] * dx + b.axis[k][1] * dy + b.axis[k][2] * dz;
}

/// Algorithm 1's ALL(A x <= b) for a box, written as |u_k| <= h_k (the 6-row loop folded in 3).
template <typename T>
MANIPCD_HD inline bool pointInBox(const BoxW<T>& b, T px, T py, T pz) {
  T u[3];
  toBoxFrame(b, px, py, pz, u);
  return (std::fabs(u[0]) <= b.h[0]) & (std::fabs(u[1]) <= b.h[1]) & (std::fabs(u[2]) <= b.h[2]);
}

/// Smallest slack of p to the box faces (>= 0 inside) and which face: 2k for +axis k, 2k+1 for
/// -axis k.
template <typename T>
MANIPCD_HD inline T smallestSlack(const BoxW<T>& b, T px, T py, T pz, int* face) {
  T u[3];
  toBoxFrame(b, px, py, pz, u);
  T best = b.h[0] - std::fabs(u[0]);
  int f = u[0] >= 0 ? 0 : 1;
  for (int k = 1; k < 3; ++k) {
    const T s = b.h[k] - std::fabs(u[k]);
    if (s < best) {
      best = s;
      f = 2 * k + (u[k] >= 0 ? 0 : 1);
    }
  }
  *face = f;
  return best;
}

}  // namespace manipcd::raw
