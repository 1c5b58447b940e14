#pragma once
/// \file gpu_timing.cuh
/// The benchmarks' GPU clock: the median time of `runs` launches of some work on the default
/// stream, each between two CUDA events, after three warm-up launches.
#include "gpurt/cuda/check.hpp"

#include "bench_util.hpp"

#include <cuda_runtime.h>

#include <functional>
#include <vector>

namespace gpurt::bench {

inline double gpu_median_ms(int runs, const std::function<void()>& launch) {
    for (int i = 0; i < 3; ++i) launch();  // warm-up
    GPURT_CUDA_CHECK(cudaDeviceSynchronize());
    cudaEvent_t a, b;
    GPURT_CUDA_CHECK(cudaEventCreate(&a));
    GPURT_CUDA_CHECK(cudaEventCreate(&b));
    std::vector<double> times;
    for (int i = 0; i < runs; ++i) {
        GPURT_CUDA_CHECK(cudaEventRecord(a));
        launch();
        GPURT_CUDA_CHECK(cudaEventRecord(b));
        GPURT_CUDA_CHECK(cudaEventSynchronize(b));
        float ms = 0.0f;
        GPURT_CUDA_CHECK(cudaEventElapsedTime(&ms, a, b));
        times.push_back(ms);
    }
    GPURT_CUDA_CHECK(cudaEventDestroy(a));
    GPURT_CUDA_CHECK(cudaEventDestroy(b));
    return median(times);
}

}  // namespace gpurt::bench
