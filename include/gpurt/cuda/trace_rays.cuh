#pragma once
/// \file cuda/trace_rays.cuh
/// Ray-buffer queries on the GPU: a launch over an array of rays (32 B each) writing one
/// hit record (closest hit) or one byte (occluded) per ray, through the same closest_hit and
/// occluded as the renderer. This is the "mesh-rays" workload of shared/bench/PEERS.md and
/// the API for programs that make their own rays. Needs nvcc; include from a .cu file.
#include "gpurt/cuda/check.hpp"
#include "gpurt/cwbvh.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/load.hpp"

#include <cuda_runtime.h>

namespace gpurt::cuda {

constexpr int k_trace_block = 128;

namespace detail {

/// Resident blocks per SM asked of ptxas for the closest-hit kernel of scenes with shapes
/// (__launch_bounds__(128, 6): at most 80 registers). Left free, ptxas gives it 120 for the
/// torus's quartic and the walk's state around its calls, 4 blocks an SM; at 6 the spills
/// (about 0.5 KB, around the deferred shapes' calls) cost less than the occupancy gains:
/// issue 15's mix of 10⁵ primitives 3.21 against 3.85 ns/ray on the H100
/// (docs/performance.md, "Primitives, round four"). The shape-free kernel is left free.
constexpr int k_shape_trace_min_blocks = 6;

/// `Shapes`: the scene has format 1.3 shapes; false traces without_shapes(scene), which
/// compiles the shape calls (and their registers) out.
template <bool Shapes>
__global__ void __launch_bounds__(k_trace_block, Shapes ? k_shape_trace_min_blocks : 1)
    closest_hit_kernel(const SceneView scene_in, const Ray* __restrict__ d_rays, Hit* __restrict__ d_hits,
                       std::uint32_t count) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    const SceneView scene = Shapes ? scene_in : without_shapes(scene_in);
    d_hits[i] = closest_hit(scene, load_readonly(d_rays + i));
}

template <bool Shapes>
__global__ void __launch_bounds__(k_trace_block)
    occluded_kernel(const SceneView scene_in, const Ray* __restrict__ d_rays, std::uint8_t* __restrict__ d_occluded,
                    std::uint32_t count) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    const SceneView scene = Shapes ? scene_in : without_shapes(scene_in);
    d_occluded[i] = occluded(scene, load_readonly(d_rays + i)) ? 1 : 0;
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_trace_block)
    closest_hit_cwbvh_kernel(const CwbvhView bvh, const Ray* __restrict__ d_rays, Hit* __restrict__ d_hits,
                             std::uint32_t count) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    d_hits[i] = closest_hit_cwbvh(bvh, load_readonly(d_rays + i));
}

template <int = 0>  // a template, so that every .cu file may include this header
__global__ void __launch_bounds__(k_trace_block)
    occluded_cwbvh_kernel(const CwbvhView bvh, const Ray* __restrict__ d_rays, std::uint8_t* __restrict__ d_occluded,
                          std::uint32_t count) {
    const std::uint32_t i = blockIdx.x * blockDim.x + threadIdx.x;
    if (i >= count) return;
    d_occluded[i] = occluded_cwbvh(bvh, load_readonly(d_rays + i)) ? 1 : 0;
}

}  // namespace detail

/// Nearest hit of each of `count` device rays into `d_hits` (asynchronous on `stream`).
inline void launch_closest_hit(const SceneView& scene, const Ray* d_rays, Hit* d_hits, std::uint32_t count,
                               cudaStream_t stream = nullptr) {
    if (count == 0) return;
    const unsigned grid = (count + k_trace_block - 1) / k_trace_block;
    if (has_shapes(scene))
        detail::closest_hit_kernel<true><<<grid, k_trace_block, 0, stream>>>(scene, d_rays, d_hits, count);
    else detail::closest_hit_kernel<false><<<grid, k_trace_block, 0, stream>>>(scene, d_rays, d_hits, count);
    GPURT_CUDA_CHECK_LAUNCH("closest_hit_kernel<<<...>>>");
}

/// 1 for each of `count` device rays that meets any primitive in (t_min, t_max), else 0.
inline void launch_occluded(const SceneView& scene, const Ray* d_rays, std::uint8_t* d_occluded, std::uint32_t count,
                            cudaStream_t stream = nullptr) {
    if (count == 0) return;
    const unsigned grid = (count + k_trace_block - 1) / k_trace_block;
    if (has_shapes(scene))
        detail::occluded_kernel<true><<<grid, k_trace_block, 0, stream>>>(scene, d_rays, d_occluded, count);
    else detail::occluded_kernel<false><<<grid, k_trace_block, 0, stream>>>(scene, d_rays, d_occluded, count);
    GPURT_CUDA_CHECK_LAUNCH("occluded_kernel<<<...>>>");
}

/// launch_closest_hit through a compressed wide BVH (cwbvh.hpp; spheres and triangles only),
/// `bvh` a view of device arrays (DeviceCwbvh::view()).
inline void launch_closest_hit_cwbvh(const CwbvhView& bvh, const Ray* d_rays, Hit* d_hits, std::uint32_t count,
                                     cudaStream_t stream = nullptr) {
    if (count == 0 || bvh.node_count == 0) return;
    const unsigned grid = (count + k_trace_block - 1) / k_trace_block;
    detail::closest_hit_cwbvh_kernel<><<<grid, k_trace_block, 0, stream>>>(bvh, d_rays, d_hits, count);
    GPURT_CUDA_CHECK_LAUNCH("closest_hit_cwbvh_kernel<><<<...>>>");
}

/// launch_occluded through a compressed wide BVH.
inline void launch_occluded_cwbvh(const CwbvhView& bvh, const Ray* d_rays, std::uint8_t* d_occluded,
                                  std::uint32_t count, cudaStream_t stream = nullptr) {
    if (count == 0 || bvh.node_count == 0) return;
    const unsigned grid = (count + k_trace_block - 1) / k_trace_block;
    detail::occluded_cwbvh_kernel<><<<grid, k_trace_block, 0, stream>>>(bvh, d_rays, d_occluded, count);
    GPURT_CUDA_CHECK_LAUNCH("occluded_cwbvh_kernel<><<<...>>>");
}

}  // namespace gpurt::cuda
