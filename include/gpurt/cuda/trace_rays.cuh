#pragma once
/// \file cuda/trace_rays.cuh
/// Ray-buffer queries on the GPU: a launch over an array of rays (32 B each) writing one
/// hit record (closest hit) or one byte (occluded) per ray, through the same closest_hit and
/// occluded as the renderer. This is the "mesh-rays" workload of shared/bench/PEERS.md and
/// the API for programs that make their own rays. Needs nvcc; include from a .cu file.
#include "gpurt/cuda/check.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/load.hpp"

#include <cuda_runtime.h>

namespace gpurt::cuda {

constexpr int k_trace_block = 128;

namespace detail {

template <int Unused = 0>
__global__ void __launch_bounds__(k_trace_block)
    closest_hit_kernel(const SceneView scene, const Ray* __restrict__ d_rays, Hit* __restrict__ d_hits,
                       std::uint32_t count) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    d_hits[i] = closest_hit(scene, load_readonly(d_rays + i));
}

template <int Unused = 0>
__global__ void __launch_bounds__(k_trace_block)
    occluded_kernel(const SceneView scene, const Ray* __restrict__ d_rays, std::uint8_t* __restrict__ d_occluded,
                    std::uint32_t count) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    d_occluded[i] = occluded(scene, load_readonly(d_rays + i)) ? 1 : 0;
}

}  // namespace detail

/// Nearest hit of each of `count` device rays into `d_hits` (asynchronous on `stream`).
inline void launch_closest_hit(const SceneView& scene, const Ray* d_rays, Hit* d_hits, std::uint32_t count,
                               cudaStream_t stream = nullptr) {
    if (count == 0) return;
    detail::closest_hit_kernel<<<(count + k_trace_block - 1) / k_trace_block, k_trace_block, 0, stream>>>(
        scene, d_rays, d_hits, count);
    GPURT_CUDA_CHECK_LAUNCH("closest_hit_kernel<<<...>>>");
}

/// 1 for each of `count` device rays that meets any primitive in (t_min, t_max), else 0.
inline void launch_occluded(const SceneView& scene, const Ray* d_rays, std::uint8_t* d_occluded, std::uint32_t count,
                            cudaStream_t stream = nullptr) {
    if (count == 0) return;
    detail::occluded_kernel<<<(count + k_trace_block - 1) / k_trace_block, k_trace_block, 0, stream>>>(
        scene, d_rays, d_occluded, count);
    GPURT_CUDA_CHECK_LAUNCH("occluded_kernel<<<...>>>");
}

}  // namespace gpurt::cuda
