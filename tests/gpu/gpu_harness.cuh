#pragma once
/// \file gpu_harness.cuh
/// Test-only helpers of the GPU tests: skip without a device, run a functor over an array
/// on the device and bring the results back (the kernel computes, the host asserts).
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_buffer.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

namespace gpurt::gputest {

/// True when a CUDA device can be used (checked once).
inline bool gpu_present() {
    static const bool present = [] {
        int n = 0;
        const bool ok = cudaGetDeviceCount(&n) == cudaSuccess && n > 0;
        cudaGetLastError();
        return ok;
    }();
    return present;
}

/// Where scenes/ and tests/golden/ref/ are: $GPURT_SOURCE_DIR (the device machine runs
/// the binary in another checkout), else the source folder it was built from.
inline std::string source_dir() {
    const char* env = std::getenv("GPURT_SOURCE_DIR");
    return env && *env ? std::string(env) : std::string(GPURT_SOURCE_DIR);
}

template <class Fn, class In, class Out>
__global__ void map_kernel(Fn fn, const In* in, Out* out, int n) {
    const int i = static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
    if (i < n) out[i] = fn(in[i]);
}

/// out[i] = fn(in[i]) computed on the device. Throws CudaError on any failure.
template <class Out, class Fn, class In>
std::vector<Out> map_on_device(const Fn& fn, const std::vector<In>& in) {
    const int n = static_cast<int>(in.size());
    std::vector<Out> out(in.size());
    if (n == 0) return out;
    cuda::DeviceBuffer<In> d_in;
    d_in.upload(in.data(), in.size());
    cuda::DeviceBuffer<Out> d_out(in.size());
    map_kernel<<<(n + 127) / 128, 128>>>(fn, d_in.data(), d_out.data(), n);
    GPURT_CUDA_CHECK_LAUNCH("map_kernel<<<...>>>");
    GPURT_CUDA_CHECK(cudaDeviceSynchronize());
    d_out.download(out.data(), out.size());
    return out;
}

}  // namespace gpurt::gputest

/// Skips the current test where no CUDA device is present (CI).
#define GPURT_REQUIRE_GPU()                                                             \
    do {                                                                                \
        if (!::gpurt::gputest::gpu_present()) GTEST_SKIP() << "no CUDA device present"; \
    } while (0)
