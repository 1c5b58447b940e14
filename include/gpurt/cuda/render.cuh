#pragma once
/// \file cuda/render.cuh
/// The CUDA renderer: one thread per pixel walks the core's trace_tree (trace.hpp) with its
/// pending-ray stack in registers/local memory, sized depth + 1 by a template parameter; no
/// per-pixel ray-tree storage in global memory (the thesis's §5.5 layout is not used).
/// Rays are counted per thread, summed per warp (__reduce_add_sync) and per block (shared
/// memory), then added to four global counters with one atomic each per block.
/// Header-only and ODR-safe: the kernel is a template, host functions are inline.
/// Needs nvcc (it launches kernels); include from a .cu file.
#include "gpurt/camera.hpp"
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_buffer.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/image.hpp"
#include "gpurt/trace.hpp"

#include <cuda_runtime.h>

#include <cstdint>
#include <cstring>

namespace gpurt::cuda {

/// Threads of a block: 8 × 16 pixels, so a warp covers an 8 × 4 tile (coherent rays).
constexpr int k_block_x = 8;
constexpr int k_block_y = 16;
constexpr int k_block_threads = k_block_x * k_block_y;
static_assert(k_block_threads % 32 == 0, "whole warps");

/// Order of the four device ray counters.
enum CounterIndex : int { k_count_primary = 0, k_count_shadow, k_count_reflection, k_count_refraction, k_counter_count };

/// Which stack capacity a render uses.
enum class StackMode {
    by_depth,  ///< depth + 1 entries (rounded up to an instantiated size): the default
    full,      ///< k_max_depth + 1 entries whatever the depth (to measure what sizing saves)
};

namespace detail {

/// Sum of `v` over the 32 lanes of a warp; every lane must call it (full mask).
__device__ __forceinline__ unsigned warp_sum(unsigned v) { return __reduce_add_sync(0xFFFFFFFFu, v); }

/// One thread per pixel of `cam` (width × height); writes 3 bytes per pixel to `d_rgb`
/// (row-major, row 0 at the top) and adds the block's ray counts to `d_counts[4]`.
/// Launched as 2-D blocks of k_block_x × k_block_y threads. Stack capacity `Capacity`
/// must be ≥ scene.depth + 1 (trace_tree cuts deeper trees, never overflows).
/// `MinBlocks` > 1 asks ptxas for that many resident blocks per SM (fewer registers);
/// the default leaves the register count to the compiler (docs/gpu.md has the measurements).
template <int Capacity, int MinBlocks = 1>
__global__ void __launch_bounds__(k_block_threads, MinBlocks)
    render_kernel(const SceneView scene, const Camera cam, std::uint8_t* __restrict__ d_rgb,
                  unsigned long long* __restrict__ d_counts) {
    const int x = static_cast<int>(blockIdx.x) * k_block_x + static_cast<int>(threadIdx.x);
    const int y = static_cast<int>(blockIdx.y) * k_block_y + static_cast<int>(threadIdx.y);
    RayCounts counts{0, 0, 0, 0};
    if (x < cam.width && y < cam.height) {  // no early return: every lane joins the reductions
        const Vec3 c = trace_tree<Capacity>(scene, camera_ray_pixel(cam, x, y), counts);
        std::uint8_t* p = d_rgb + (static_cast<std::size_t>(y) * cam.width + x) * 3;
        p[0] = to_byte(c.x);
        p[1] = to_byte(c.y);
        p[2] = to_byte(c.z);
    }
    // A pixel's tree has < 2^17 nodes and ≤ 1024 shadow rays each: 32 bits per warp suffice.
    unsigned v[k_counter_count] = {static_cast<unsigned>(counts.primary), static_cast<unsigned>(counts.shadow),
                                   static_cast<unsigned>(counts.reflection),
                                   static_cast<unsigned>(counts.refraction)};
    __shared__ unsigned long long s_counts[k_block_threads / 32][k_counter_count];
    const int tid = static_cast<int>(threadIdx.y) * k_block_x + static_cast<int>(threadIdx.x);
    const int warp = tid / 32, lane = tid % 32;
#pragma unroll
    for (int k = 0; k < k_counter_count; ++k) {
        const unsigned s = warp_sum(v[k]);
        if (lane == 0) s_counts[warp][k] = s;
    }
    __syncthreads();
    if (tid < k_counter_count) {
        unsigned long long sum = 0;
#pragma unroll
        for (int w = 0; w < k_block_threads / 32; ++w) sum += s_counts[w][tid];
        if (sum != 0) atomicAdd(d_counts + tid, sum);
    }
}

template <int Capacity, int MinBlocks = 1>
inline void launch_capacity(const SceneView& scene, const Camera& cam, std::uint8_t* d_rgb,
                            unsigned long long* d_counts, cudaStream_t stream) {
    const dim3 block(k_block_x, k_block_y);
    const dim3 grid((cam.width + k_block_x - 1) / k_block_x, (cam.height + k_block_y - 1) / k_block_y);
    render_kernel<Capacity, MinBlocks><<<grid, block, 0, stream>>>(scene, cam, d_rgb, d_counts);
    GPURT_CUDA_CHECK_LAUNCH("render_kernel<<<...>>>");
}

}  // namespace detail

/// Stack capacity used for `depth` in StackMode::by_depth: depth + 1 for depth ≤ 4 (the
/// thesis's range), then 8 up to depth 7, then k_max_depth + 1. Fewer instantiations keep
/// nvcc's compile time down; the unused entries cost nothing but local-memory footprint.
inline int stack_capacity_for(int depth, StackMode mode = StackMode::by_depth) {
    if (mode == StackMode::full) return k_max_depth + 1;
    if (depth <= 4) return depth + 1;
    if (depth <= 7) return 8;
    return k_max_depth + 1;
}

/// Launches the renderer over all of `cam`'s pixels on `stream` (asynchronous). `d_rgb`
/// holds width·height·3 bytes, `d_counts` 4 counters that the kernel adds to (zero them
/// first). `scene` must be a view of device arrays (DeviceScene::view()) with depth in
/// [0, k_max_depth]. Throws CudaError if the launch is refused.
/// `min_blocks` (measurements only, docs/gpu.md): 6 or 8 selects a depth-4 kernel built
/// with __launch_bounds__(128, min_blocks); 0 is the default kernel.
inline void launch_render(const SceneView& scene, const Camera& cam, std::uint8_t* d_rgb,
                          unsigned long long* d_counts, cudaStream_t stream = nullptr,
                          StackMode mode = StackMode::by_depth, int min_blocks = 0) {
    if (scene.depth < 0 || scene.depth > k_max_depth) GPURT_THROW(UsageError, "depth out of range 0..16");
    if (cam.width <= 0 || cam.height <= 0) GPURT_THROW(UsageError, "image size must be positive");
    if (min_blocks != 0) {
        if (scene.depth != 4 || mode != StackMode::by_depth || (min_blocks != 6 && min_blocks != 8))
            GPURT_THROW(UsageError, "min_blocks 6 or 8 exists for depth 4 only");
        if (min_blocks == 6) detail::launch_capacity<5, 6>(scene, cam, d_rgb, d_counts, stream);
        else detail::launch_capacity<5, 8>(scene, cam, d_rgb, d_counts, stream);
        return;
    }
    switch (stack_capacity_for(scene.depth, mode)) {
        case 1: detail::launch_capacity<1>(scene, cam, d_rgb, d_counts, stream); break;
        case 2: detail::launch_capacity<2>(scene, cam, d_rgb, d_counts, stream); break;
        case 3: detail::launch_capacity<3>(scene, cam, d_rgb, d_counts, stream); break;
        case 4: detail::launch_capacity<4>(scene, cam, d_rgb, d_counts, stream); break;
        case 5: detail::launch_capacity<5>(scene, cam, d_rgb, d_counts, stream); break;
        case 8: detail::launch_capacity<8>(scene, cam, d_rgb, d_counts, stream); break;
        default: detail::launch_capacity<k_max_depth + 1>(scene, cam, d_rgb, d_counts, stream); break;
    }
}

/// Returns cudaSuccess when the render kernel has an image this device can run (false on a
/// card older than the build's architecture); no launch.
inline cudaError_t probe_render_kernel() {
    cudaFuncAttributes attr{};
    return cudaFuncGetAttributes(&attr, detail::render_kernel<1>);
}

/// Resource use of the kernel for a capacity (registers, local bytes) as the driver reports it.
inline cudaFuncAttributes render_kernel_attributes(int depth, StackMode mode = StackMode::by_depth,
                                                   int min_blocks = 0) {
    cudaFuncAttributes attr{};
    if (min_blocks == 6) {
        GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<5, 6>));
        return attr;
    }
    if (min_blocks == 8) {
        GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<5, 8>));
        return attr;
    }
    switch (stack_capacity_for(depth, mode)) {
        case 1: GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<1>)); break;
        case 2: GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<2>)); break;
        case 3: GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<3>)); break;
        case 4: GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<4>)); break;
        case 5: GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<5>)); break;
        case 8: GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<8>)); break;
        default: GPURT_CUDA_CHECK(cudaFuncGetAttributes(&attr, detail::render_kernel<k_max_depth + 1>)); break;
    }
    return attr;
}

/// Times of one frame, from CUDA events.
struct FrameTiming {
    float kernel_ms = 0.0f;  ///< counter reset + render kernel
    float total_ms = 0.0f;   ///< the same + copy of the frame and counters back to the host (thesis §6.2)
};

/// Owns what rendering frames of one size needs on the device (frame buffer, counters,
/// pinned host staging, events, stream), so repeated frames allocate nothing.
class FrameRenderer {
public:
    FrameRenderer() {
        GPURT_CUDA_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));
        GPURT_CUDA_CHECK(cudaEventCreate(&start_));
        GPURT_CUDA_CHECK(cudaEventCreate(&kernel_done_));
        GPURT_CUDA_CHECK(cudaEventCreate(&copied_));
        d_counts_.allocate(k_counter_count);
    }
    FrameRenderer(const FrameRenderer&) = delete;
    FrameRenderer& operator=(const FrameRenderer&) = delete;
    ~FrameRenderer() {
        if (h_rgb_) cudaFreeHost(h_rgb_);
        if (h_counts_) cudaFreeHost(h_counts_);
        cudaEventDestroy(start_);
        cudaEventDestroy(kernel_done_);
        cudaEventDestroy(copied_);
        cudaStreamDestroy(stream_);
    }

    /// Renders one frame of `scene` (device view) seen by `cam` into `out` (resized to
    /// cam.width × cam.height) and adds nothing else; `counts` receives the rays traced.
    /// The timed region starts before the first kernel and ends when the frame is in
    /// (pinned) host memory, as the thesis timed it (§6.2). Throws CudaError on any failure,
    /// a kernel fault included.
    FrameTiming render(const SceneView& scene, const Camera& cam, Image& out, RayCounts& counts,
                       StackMode mode = StackMode::by_depth, int min_blocks = 0) {
        const std::size_t bytes = static_cast<std::size_t>(cam.width) * cam.height * 3;
        reserve(bytes);
        GPURT_CUDA_CHECK(cudaEventRecord(start_, stream_));
        GPURT_CUDA_CHECK(cudaMemsetAsync(d_counts_.data(), 0, d_counts_.bytes(), stream_));
        launch_render(scene, cam, d_rgb_.data(), d_counts_.data(), stream_, mode, min_blocks);
        GPURT_CUDA_CHECK(cudaEventRecord(kernel_done_, stream_));
        GPURT_CUDA_CHECK(cudaMemcpyAsync(h_rgb_, d_rgb_.data(), bytes, cudaMemcpyDeviceToHost, stream_));
        GPURT_CUDA_CHECK(cudaMemcpyAsync(h_counts_, d_counts_.data(), d_counts_.bytes(), cudaMemcpyDeviceToHost,
                                         stream_));
        GPURT_CUDA_CHECK(cudaEventRecord(copied_, stream_));
        GPURT_CUDA_CHECK(cudaEventSynchronize(copied_));  // a kernel fault surfaces here
        GPURT_CUDA_CHECK(cudaGetLastError());
        FrameTiming t;
        GPURT_CUDA_CHECK(cudaEventElapsedTime(&t.kernel_ms, start_, kernel_done_));
        GPURT_CUDA_CHECK(cudaEventElapsedTime(&t.total_ms, start_, copied_));

        out = Image(cam.width, cam.height);
        std::memcpy(out.rgb.data(), h_rgb_, bytes);
        counts.primary = h_counts_[k_count_primary];
        counts.shadow = h_counts_[k_count_shadow];
        counts.reflection = h_counts_[k_count_reflection];
        counts.refraction = h_counts_[k_count_refraction];
        return t;
    }

    /// Device bytes this renderer holds (frame buffer and counters), scene not included.
    std::size_t device_bytes() const { return d_rgb_.bytes() + d_counts_.bytes(); }

private:
    void reserve(std::size_t bytes) {
        if (bytes <= d_rgb_.size()) return;
        d_rgb_.allocate(bytes);
        if (h_rgb_) {
            cudaFreeHost(h_rgb_);
            h_rgb_ = nullptr;
        }
        void* p = nullptr;
        GPURT_CUDA_CHECK(cudaMallocHost(&p, bytes));
        h_rgb_ = static_cast<std::uint8_t*>(p);
        if (!h_counts_) {
            GPURT_CUDA_CHECK(cudaMallocHost(&p, k_counter_count * sizeof(unsigned long long)));
            h_counts_ = static_cast<unsigned long long*>(p);
        }
    }

    cudaStream_t stream_ = nullptr;
    cudaEvent_t start_ = nullptr, kernel_done_ = nullptr, copied_ = nullptr;
    DeviceBuffer<std::uint8_t> d_rgb_;
    DeviceBuffer<unsigned long long> d_counts_;
    std::uint8_t* h_rgb_ = nullptr;
    unsigned long long* h_counts_ = nullptr;
};

/// One-shot convenience: uploads `scene`, renders one frame with `cam` into `out`.
inline FrameTiming render_frame(const Scene& scene, const Camera& cam, Image& out, RayCounts& counts) {
    DeviceScene d_scene(scene);
    FrameRenderer renderer;
    return renderer.render(d_scene.view(), cam, out, counts);
}

}  // namespace gpurt::cuda
