// The GPU tests' one skip: reported as SKIPPED (never as passed) with the reason, where no
// usable device exists. scripts/run-gpu-checks.sh fails a device run on any skip.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "manipcd/gpu/gpu_checker.h"

#define SKIP_WITHOUT_GPU()                                                    \
  do {                                                                        \
    std::string why_;                                                         \
    if (!::manipcd::gpu::gpuAvailable(&why_)) GTEST_SKIP() << "no usable GPU: " << why_; \
  } while (0)
