// Work split over threads: one pool of persistent threads for the whole library, so that a batch
// call pays a wake-up (tens of microseconds) instead of creating and joining threads (about
// 90 us each on a virtual machine).
#pragma once

#include <cstddef>
#include <functional>

namespace manipcd {

/// The number of hardware threads (std::thread::hardware_concurrency(), read once; at least 1).
std::size_t hardwareThreads();

/// Runs fn(lo, hi) over [0, n) in `parts` contiguous chunks, chunk k = [n k / parts,
/// n (k + 1) / parts) (parts <= 0: hardwareThreads(); never more than n), and returns when all
/// have run. The calling thread runs chunks too, and keeps taking its own call's chunks until
/// none is left, so a call always finishes even when every pool thread is busy (nested or
/// concurrent calls included). The first exception a chunk throws is rethrown here, after the
/// other chunks have run. parts == 1 runs fn(0, n) on the calling thread.
void parallelChunks(std::size_t n, int parts,
                    const std::function<void(std::size_t lo, std::size_t hi)>& fn);

}  // namespace manipcd
