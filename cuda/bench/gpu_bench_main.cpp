// manipcd_gpu_bench: the GPU benchmark of `manipcd bench --gpu`, without the CLI's renderer and
// plotting libraries, so it runs on a machine that has only the CUDA driver (scripts/run-gpu-checks.sh).
#include <string>
#include <vector>

#include "gpu_bench.h"

int main(int argc, char** argv) { return manipcd::gpu::runGpuBench(std::vector<std::string>(argv + 1, argv + argc)); }
