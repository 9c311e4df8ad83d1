// The two ceilings of METHOD.md, measured on the card the benchmark runs on: the FP32 issue rate
// (FFMA chains) and the copy bandwidth; plus the point-test roofline, the check kernel's inner
// loop alone (points in registers, boxes from shared memory, no FK, no verdict traffic).
#pragma once

#include <cstddef>

namespace manipcd::gpu::bench {

/// FFMA lane operations per second (each FFMA is one instruction issue per lane).
double measureFfmaRate(int sm_count);
/// Point-in-box tests per second of the check kernel's inner loop.
double measurePointTestRoofline(int sm_count, int boxes_per_config);
/// The floor under any round trip: an empty kernel, waited for three ways (microseconds).
struct LaunchLatency {
  double sync_us = 0, flag_us = 0, graph_us = 0;
};
LaunchLatency measureLaunchLatency();

/// Device time (events, microseconds) of tiny kernels that isolate fixed costs a launch can
/// carry: nothing; a 1.5 KB argument; a 1.7 KB stack frame; dynamic shared memory; 8 KB of
/// straight-line code; a double sincos chain (forward kinematics' kind of latency).
struct KernelProbes {
  double empty_us = 0, big_param_us = 0, stack_us = 0, shared_us = 0, code_us = 0, fk_us = 0;
};
KernelProbes measureKernelProbes();
/// Device-to-device copy, bytes read plus bytes written per second.
double measureCopyBandwidth(std::size_t bytes);

}  // namespace manipcd::gpu::bench
