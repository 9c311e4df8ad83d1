# GPU backend (issue 4). Kernels live here; public headers stay CUDA-free.
