// The one way CUDA calls are checked: MANIPCD_CUDA_CHECK(call) throws GpuError naming the call,
// file and line, so every failure (no device, old driver, out of memory) reaches the caller as one
// readable message and the public API can fall back to the CPU.
#pragma once

#include <cuda_runtime_api.h>

#include <stdexcept>
#include <string>

namespace manipcd::gpu::detail {

class GpuError : public std::runtime_error {
 public:
  GpuError(cudaError_t code, const std::string& what) : std::runtime_error(what), code_(code) {}
  cudaError_t code() const { return code_; }

 private:
  cudaError_t code_;
};

[[noreturn]] inline void throwCudaError(cudaError_t e, const char* call, const char* file, int line) {
  throw GpuError(e, std::string(file) + ":" + std::to_string(line) + ": " + call + " failed: " +
                        cudaGetErrorName(e) + " (" + cudaGetErrorString(e) + ")");
}

}  // namespace manipcd::gpu::detail

#define MANIPCD_CUDA_CHECK(call)                                                     \
  do {                                                                               \
    const cudaError_t manipcd_cuda_err_ = (call);                                    \
    if (manipcd_cuda_err_ != cudaSuccess)                                            \
      ::manipcd::gpu::detail::throwCudaError(manipcd_cuda_err_, #call, __FILE__, __LINE__); \
  } while (0)
