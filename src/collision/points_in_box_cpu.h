// The CPU inner loop of Algorithm 1: many points (structure of arrays) against one box.
#pragma once

#include <cstddef>

#include "collision/point_box_kernel.h"

namespace manipcd::raw {

/// Index of the first of n points inside the box, or n.
std::size_t firstPointInBox(const BoxW<double>& b, const double* x, const double* y,
                            const double* z, std::size_t n);

}  // namespace manipcd::raw
