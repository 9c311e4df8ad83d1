// The GPU benchmark as a function, so that the standalone manipcd_gpu_bench (carried to the
// device machine with few libraries) and `manipcd bench --gpu` run the same code.
#pragma once

#include <string>
#include <vector>

namespace manipcd::gpu {

/// Arguments as manipcd_gpu_bench takes them (--help lists them): [--synthetic] [--scene
/// NAME]... [--quick] [--exact-only] [--out FILE.md]. Prints the table; returns the process exit
/// status (2 for bad arguments).
int runGpuBench(const std::vector<std::string>& args);

}  // namespace manipcd::gpu
