#pragma once
/// \file cuda/render.cuh
/// The CUDA renderer: one thread per pixel runs the core's render_pixel (pixel.hpp) with its
/// pending-ray stack in registers/local memory, sized depth + 1 by a template parameter; no
/// per-pixel ray-tree storage in global memory (the thesis's §5.5 layout is not used).
/// Rays are counted per thread, summed per warp (shuffles, 64-bit) and per block (shared
/// memory), then added to four global counters with one atomic each per block.
/// Header-only and ODR-safe: the kernels are templates, host functions are inline.
/// Needs nvcc (it launches kernels); include from a .cu file.
#include "gpurt/camera.hpp"
#include "gpurt/cuda/check.hpp"
#include "gpurt/cuda/device_buffer.hpp"
#include "gpurt/cuda/device_scene.hpp"
#include "gpurt/color.hpp"
#include "gpurt/film.hpp"
#include "gpurt/image.hpp"
#include "gpurt/pixel.hpp"

#include <cuda_runtime.h>

#include <cstdint>
#include <cstring>

namespace gpurt::cuda {

/// Threads of a block: 8 × 16 pixels, so a warp covers an 8 × 4 tile (coherent rays).
constexpr int k_block_x = 8;
constexpr int k_block_y = 16;
constexpr int k_block_threads = k_block_x * k_block_y;
static_assert(k_block_threads % 32 == 0, "whole warps");
/// The 8 × 4 pixel tile of one warp.
constexpr int k_tile_x = 8;
constexpr int k_tile_y = 4;

/// Order of the device counters: four ray counts, then the persistent kernel's tile counter.
enum CounterIndex : int {
    k_count_primary = 0,
    k_count_shadow,
    k_count_reflection,
    k_count_refraction,
    k_counter_count,  ///< ray counters
    k_tile_counter = k_counter_count,
    k_device_counter_count  ///< entries of the d_counts buffer
};

/// Which stack capacity a render uses.
enum class StackMode {
    by_depth,  ///< depth + 1 entries (rounded up to an instantiated size): the default
    full,      ///< k_max_depth + 1 entries whatever the depth (to measure what sizing saves)
};

/// How the render kernel is built and launched. The defaults are the measured best on the
/// H100 (docs/gpu.md); the others exist to measure against.
struct KernelOptions {
    StackMode stack = StackMode::by_depth;
    /// Persistent warps: a grid that just fills the GPU, each warp taking 8 × 4 tiles from
    /// a global counter until none is left, so long-running tiles (glass, deep trees) do not
    /// leave SMs idle at the end. false: one thread per pixel, one block per 8 × 16 pixels.
    bool persistent = true;
    /// Resident blocks per SM asked of ptxas (__launch_bounds__(128, n)), which caps the
    /// registers. 0: the measured default (see bvh_wants_occupancy): 6 blocks (80 registers)
    /// for a BVH larger than the device's L2, else none (the compiler's count). 1 (none), 6
    /// or 8: that, for depth 4 only.
    int min_blocks = 0;
    /// Take the BVH kernel built for BVHs larger than the L2 (6 blocks an SM) whatever the
    /// BVH's size: for tests and measurements (min_blocks 0 only).
    bool large_bvh_kernel = false;
    /// Samples a launch traces: 0 (the default) all of a frame's in one launch, each thread
    /// its pixel's in order; k > 0 at most k a launch, the launches in sample order (the
    /// image is the same bit for bit: for tests and measurements).
    int samples_per_launch = 0;
};

/// Where a render launch puts its pixels: the linear color of each pixel, as floats, in a
/// frame-sized buffer. POD: passed by value.
///
/// A launch traces samples [sample, sample + samples) of every pixel, each thread its own
/// pixel's in that order: sample 0 is stored, every later one added to what the buffer holds
/// (pixel.hpp's render_pixel: `sum = sum + sample`). Several launches of consecutive ranges
/// thus make the same sum as one; the division by the count and the output conversion to
/// bytes are resolve_kernel's. So the render kernels keep the one-sample renderer's registers
/// (the running sum lives in the frame, not in a register), and a warp traces all the samples
/// of its 8 × 4 tile one after the other, the nodes they share still in its SM's cache.
struct FrameOut {
    float* rgbf = nullptr;  ///< width·height·3 linear floats (row pitch `pitch` pixels)
    int pitch = 0;          ///< pixels per row (the frame's width)
    int sample = 0;         ///< the first sample this launch traces, 0 .. sample_count(settings) − 1
    int samples = 1;        ///< how many it traces, ≥ 1, sample + samples ≤ sample_count(settings)
};

namespace detail {

/// Sum of `v` over the 32 lanes of a warp, in 64 bits (a persistent warp's counts over all its
/// tiles and samples can pass 2^32); every lane must call it (full mask).
__device__ __forceinline__ unsigned long long warp_sum(unsigned long long v) {
#pragma unroll
    for (int d = 16; d > 0; d /= 2) v += __shfl_xor_sync(0xFFFFFFFFu, v, d);
    return v;
}

/// The view a kernel traces: for UseBvh == false a copy whose bvh.node_count is the constant
/// 0, so that (everything being inlined) the compiler drops the BVH traversal from the
/// brute-force kernel: fewer registers and no 256-byte traversal stack. Same core code.
template <bool UseBvh, bool Shapes>
__device__ __forceinline__ SceneView kernel_view(const SceneView& scene) {
    SceneView v = Shapes ? scene : without_shapes(scene);
    if (!UseBvh) v.bvh.node_count = 0;
    return v;
}

/// Renders samples [out.sample, out.sample + out.samples) of pixel (x, y) if it lies in the
/// image (pixel.hpp's render_sample), in order: sample 0 stored in `out`, each later one
/// added to it (render_pixel's sum). `SampleLoop` false compiles sample 0 alone, stored (out
/// must be sample 0 of 1): the loop and the addition cost the one-sample kernel 3 % of its
/// speed (the dragon at 80 registers, docs/performance.md), so a frame of one sample a pixel
/// takes a kernel without them.
template <int Capacity, bool UseBvh, bool Shapes, bool SampleLoop>
__device__ __forceinline__ void shade_pixel(const SceneView& scene_in, const Camera& cam,
                                            const RenderSettings& settings, const FrameOut& out, int x, int y,
                                            RayCounts& counts) {
    if (x >= cam.width || y >= cam.height) return;
    const SceneView scene = kernel_view<UseBvh, Shapes>(scene_in);
    if (!SampleLoop) {
        const Vec3 c = render_sample<Capacity>(scene, cam, settings, x, y, 0, counts);
        float* p = out.rgbf + (static_cast<std::size_t>(y) * out.pitch + x) * 3;
        p[0] = c.x;
        p[1] = c.y;
        p[2] = c.z;
        return;
    }
    const int end = out.sample + out.samples;
    for (int s = out.sample; s < end; ++s) {
        const Vec3 c = render_sample<Capacity>(scene, cam, settings, x, y, s, counts);
        float* p = out.rgbf + (static_cast<std::size_t>(y) * out.pitch + x) * 3;
        if (s == 0) {
            p[0] = c.x;
            p[1] = c.y;
            p[2] = c.z;
        } else {
            p[0] = p[0] + c.x;
            p[1] = p[1] + c.y;
            p[2] = p[2] + c.z;
        }
    }
}

/// Pixels [x0, x1) × [y0, y1): the mean of `samples` (sum / samples, or the sum itself for
/// one: render_pixel's last step), stored as bytes through encode_byte (rgb8) or as floats
/// (rgbf, which may be `sum` itself). Frame-pitched buffers. A template for the same reason.
template <int Unused = 0>
__global__ void resolve_kernel(const float* sum, int samples, int pitch, int x0, int y0, int x1, int y1,
                               std::uint8_t* rgb8, float* rgbf, OutputTransform transform) {
    const int x = x0 + static_cast<int>(blockIdx.x * blockDim.x + threadIdx.x);
    const int y = y0 + static_cast<int>(blockIdx.y);
    if (x >= x1 || y >= y1) return;
    const std::size_t at = (static_cast<std::size_t>(y) * pitch + x) * 3;
    Vec3 c(sum[at], sum[at + 1], sum[at + 2]);
    if (samples > 1) c = c / static_cast<float>(samples);
    if (rgb8) {
        rgb8[at] = encode_byte(c.x, transform);
        rgb8[at + 1] = encode_byte(c.y, transform);
        rgb8[at + 2] = encode_byte(c.z, transform);
    } else {
        rgbf[at] = c.x;
        rgbf[at + 1] = c.y;
        rgbf[at + 2] = c.z;
    }
}

/// Adds the block's ray counts to d_counts[0..3]: warp sums (warp_sum), then the
/// block's warps through shared memory, then one atomic per counter. `tid` is the thread's
/// index in the block; every thread of the block must call it.
__device__ __forceinline__ void add_block_counts(const RayCounts& counts, int tid, unsigned long long* d_counts) {
    const unsigned long long v[k_counter_count] = {counts.primary, counts.shadow, counts.reflection, counts.refraction};
    __shared__ unsigned long long s_counts[k_block_threads / 32][k_counter_count];
    const int warp = tid / 32, lane = tid % 32;
#pragma unroll
    for (int k = 0; k < k_counter_count; ++k) {
        const unsigned long long s = warp_sum(v[k]);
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

/// One thread per pixel of `cam` (width × height); stores each pixel in `out` (row-major,
/// row 0 at the top) and adds the block's ray counts to `d_counts[0..3]`.
/// Launched as 2-D blocks of k_block_x × k_block_y threads over the whole image. Stack
/// capacity `Capacity` must be ≥ settings.depth + 1 (trace_tree cuts deeper trees, never
/// overflows). `MinBlocks` > 1 asks ptxas for that many resident blocks per SM. `UseBvh`:
/// the scene has a BVH (scene.bvh.node_count > 0); false compiles brute force only. `Shapes`:
/// the scene has format 1.3 shapes (scene.shape_count > 0); false compiles them out.
/// This kernel (a measurement and test variant) always has the sample loop.
template <int Capacity, int MinBlocks = 1, bool UseBvh = false, bool Shapes = false>
__global__ void __launch_bounds__(k_block_threads, MinBlocks)
    render_kernel(const SceneView scene, const Camera cam, const RenderSettings settings, const FrameOut out,
                  unsigned long long* __restrict__ d_counts) {
    const int x = static_cast<int>(blockIdx.x) * k_block_x + static_cast<int>(threadIdx.x);
    const int y = static_cast<int>(blockIdx.y) * k_block_y + static_cast<int>(threadIdx.y);
    RayCounts counts{0, 0, 0, 0};
    shade_pixel<Capacity, UseBvh, Shapes, true>(scene, cam, settings, out, x, y,
                                                counts);  // no early return: all join the sums
    add_block_counts(counts, static_cast<int>(threadIdx.y) * k_block_x + static_cast<int>(threadIdx.x), d_counts);
}

/// The same per pixel, with persistent warps, over the rectangle [x0, x1) × [y0, y1) of the
/// frame (the whole frame, or one tile of it for cuda/tile_render.cuh): 1-D blocks of
/// k_block_threads; each warp takes the next 8 × 4 sub-tile (row-major) from
/// d_counts[k_tile_counter] (0 at launch) until all are taken, lane i shading pixel
/// (i % 8, i / 8) of it, stored at its own place in the frame-sized `out`. Load balance
/// at warp granularity. `SampleLoop`: any range of samples, each warp tracing all of its
/// tile's one after the other; false: a launch of sample 0 alone (shade_pixel), as a frame of
/// one sample a pixel has.
template <int Capacity, int MinBlocks, bool UseBvh, bool Shapes, bool SampleLoop>
__global__ void __launch_bounds__(k_block_threads, MinBlocks)
    render_kernel_persistent(const SceneView scene, const Camera cam, const RenderSettings settings, const int x0,
                             const int y0, const int x1, const int y1, const FrameOut out,
                             unsigned long long* __restrict__ d_counts) {
    const int tid = static_cast<int>(threadIdx.x);
    const int lane = tid % 32;
    const unsigned tiles_x = static_cast<unsigned>((x1 - x0 + k_tile_x - 1) / k_tile_x);
    const unsigned long long tiles = static_cast<unsigned long long>(tiles_x) * ((y1 - y0 + k_tile_y - 1) / k_tile_y);
    RayCounts counts{0, 0, 0, 0};
    for (;;) {
        unsigned long long tile = 0;
        if (lane == 0) tile = atomicAdd(d_counts + k_tile_counter, 1ull);
        tile = __shfl_sync(0xFFFFFFFFu, tile, 0);
        if (tile >= tiles) break;  // the whole warp leaves together
        const int x = x0 + static_cast<int>(tile % tiles_x) * k_tile_x + lane % k_tile_x;
        const int y = y0 + static_cast<int>(tile / tiles_x) * k_tile_y + lane / k_tile_x;
        if (x < x1 && y < y1)
            shade_pixel<Capacity, UseBvh, Shapes, SampleLoop>(scene, cam, settings, out, x, y, counts);
        __syncwarp();
    }
    add_block_counts(counts, tid, d_counts);
}

/// Launches render_kernel_persistent over [x0, x1) × [y0, y1): as many blocks as fit on the
/// device at once (occupancy query), never more than the rectangle has sub-tiles for; the
/// one-sample kernel for sample 0 alone, else the kernel with the sample loop.
template <int Capacity, int MinBlocks, bool UseBvh, bool Shapes = false>
inline void launch_persistent(const SceneView& scene, const Camera& cam, const RenderSettings& settings, int x0, int y0,
                              int x1, int y1, const FrameOut& out, unsigned long long* d_counts, cudaStream_t stream) {
    const auto kernel = out.sample == 0 && out.samples == 1
                            ? render_kernel_persistent<Capacity, MinBlocks, UseBvh, Shapes, false>
                            : render_kernel_persistent<Capacity, MinBlocks, UseBvh, Shapes, true>;
    int device = 0, sms = 0, per_sm = 0;
    GPURT_CUDA_CHECK(cudaGetDevice(&device));
    GPURT_CUDA_CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, device));
    GPURT_CUDA_CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&per_sm, kernel, k_block_threads, 0));
    const long long tiles =
        static_cast<long long>((x1 - x0 + k_tile_x - 1) / k_tile_x) * ((y1 - y0 + k_tile_y - 1) / k_tile_y);
    const long long needed = (tiles + k_block_threads / 32 - 1) / (k_block_threads / 32);
    const long long full = static_cast<long long>(sms) * (per_sm > 0 ? per_sm : 1);
    const int grid = static_cast<int>(full < needed ? full : needed);
    kernel<<<grid, k_block_threads, 0, stream>>>(scene, cam, settings, x0, y0, x1, y1, out, d_counts);
    GPURT_CUDA_CHECK_LAUNCH("render_kernel_persistent<<<...>>>");
}

template <int Capacity, int MinBlocks, bool UseBvh, bool Shapes = false>
inline void launch_capacity(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                            const FrameOut& out, unsigned long long* d_counts, cudaStream_t stream, bool persistent) {
    if (persistent) {
        launch_persistent<Capacity, MinBlocks, UseBvh, Shapes>(scene, cam, settings, 0, 0, cam.width, cam.height, out,
                                                               d_counts, stream);
        return;
    }
    const dim3 block(k_block_x, k_block_y);
    const dim3 grid((cam.width + k_block_x - 1) / k_block_x, (cam.height + k_block_y - 1) / k_block_y);
    render_kernel<Capacity, MinBlocks, UseBvh, Shapes><<<grid, block, 0, stream>>>(scene, cam, settings, out, d_counts);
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

/// Bytes the BVH traversal reads from: nodes and leaf primitives.
inline std::size_t bvh_bytes(const BvhView& bvh) {
    return static_cast<std::size_t>(bvh.node_count) * sizeof(BvhNode) +
           static_cast<std::size_t>(bvh.prim_count) * sizeof(LeafPrim);
}

/// Whether the BVH kernel should trade registers for warps on the current device: true when
/// the BVH (`bytes`, see bvh_bytes) is larger than the device's L2. Then rays wait on DRAM and
/// more warps in flight hide it: the 72 MB dragon BVH on the H100 (50 MB L2), with the walk of
/// postponed leaves, renders in 2.21 ms capped at 64 registers (8 blocks of 128 threads an SM,
/// 50 % occupancy), 2.47 ms at 80 (6 blocks) and 3.13 ms uncapped (153 registers; 2026-12-25,
/// docs/performance.md). A BVH that stays in L2 needs the registers more: the small generated
/// scenes lost 3–13 % under the cap, the 5.7 MB bunny 1 % (docs/gpu.md). The brute-force kernel
/// never takes the cap: its long dependent chains need their registers (4–7 % slower capped).
inline bool bvh_wants_occupancy(std::size_t bytes) {
    if (bytes == 0) return false;
    int device = 0, l2 = 0;
    GPURT_CUDA_CHECK(cudaGetDevice(&device));
    GPURT_CUDA_CHECK(cudaDeviceGetAttribute(&l2, cudaDevAttrL2CacheSize, device));
    return bytes > static_cast<std::size_t>(l2);
}

namespace detail {

/// Resident blocks per SM of the BVH kernel for a BVH larger than the L2 (the default when
/// bvh_wants_occupancy says so). 6 until 2026-12-25, when 8 gained 4 % more on the dragon and
/// spilled more; with the walk of postponed leaves 8 is 11 % faster than 6 there (H100). No
/// scene whose BVH only just exceeds the L2 has been measured, where the spills weigh most.
constexpr int k_large_bvh_min_blocks = 8;

/// `Default` is the MinBlocks used when opt.min_blocks is 0.
template <bool UseBvh, int Default, class F>
inline void with_capacity(int depth, const KernelOptions& opt, F&& f) {
    constexpr int M = Default;
    if (opt.min_blocks != 0) {
        if (depth != 4 || opt.stack != StackMode::by_depth ||
            (opt.min_blocks != 1 && opt.min_blocks != 6 && opt.min_blocks != 8))
            GPURT_THROW(UsageError, "min_blocks 1, 6 or 8 exists for depth 4 only");
        if (opt.min_blocks == 1) f.template operator()<5, 1, UseBvh>();
        else if (opt.min_blocks == 6) f.template operator()<5, 6, UseBvh>();
        else f.template operator()<5, 8, UseBvh>();
        return;
    }
    switch (stack_capacity_for(depth, opt.stack)) {
        case 1: f.template operator()<1, M, UseBvh>(); break;
        case 2: f.template operator()<2, M, UseBvh>(); break;
        case 3: f.template operator()<3, M, UseBvh>(); break;
        case 4: f.template operator()<4, M, UseBvh>(); break;
        case 5: f.template operator()<5, M, UseBvh>(); break;
        case 8: f.template operator()<8, M, UseBvh>(); break;
        default: f.template operator()<k_max_depth + 1, M, UseBvh>(); break;
    }
}

/// Calls f.template operator()<Capacity, MinBlocks, UseBvh, Shapes>() for the kernel that
/// `depth`, `bvh` (the scene has one), `large_bvh` (bvh_wants_occupancy), `shapes` (the scene
/// has format 1.3 shapes) and `opt` select; the one switch over the instantiated kernels. A
/// scene with shapes takes one of two kernels of the full stack capacity (with or without
/// its BVH, MinBlocks 1, opt's kernel choices aside): the shape calls need their registers
/// anyway, and every other kernel is instantiated once, without them.
template <class F>
inline void with_kernel(int depth, bool bvh, bool large_bvh, const KernelOptions& opt, F&& f, bool shapes = false) {
    if (shapes) {
        if (bvh) f.template operator()<k_max_depth + 1, 1, true, true>();
        else f.template operator()<k_max_depth + 1, 1, false, true>();
        return;
    }
    if (bvh && (large_bvh || opt.large_bvh_kernel)) with_capacity<true, k_large_bvh_min_blocks>(depth, opt, f);
    else if (bvh) with_capacity<true, 1>(depth, opt, f);
    else with_capacity<false, 1>(depth, opt, f);
}

struct Launcher {
    const SceneView& scene;
    const Camera& cam;
    const RenderSettings& settings;
    const FrameOut& out;
    unsigned long long* d_counts;
    cudaStream_t stream;
    bool persistent;
    template <int C, int M, bool B, bool S = false>
    void operator()() const {
        launch_capacity<C, M, B, S>(scene, cam, settings, out, d_counts, stream, persistent);
    }
};

struct AttributeReader {
    cudaFuncAttributes* attr;
    bool persistent;
    template <int C, int M, bool B, bool S = false>
    void operator()() const {
        // The one-sample kernel's: a frame of several samples takes the loop's (SampleLoop).
        if (persistent) GPURT_CUDA_CHECK(cudaFuncGetAttributes(attr, render_kernel_persistent<C, M, B, S, false>));
        else GPURT_CUDA_CHECK(cudaFuncGetAttributes(attr, render_kernel<C, M, B, S>));
    }
};

}  // namespace detail

/// Throws UsageError for settings a kernel cannot take (depth outside [0, k_max_depth],
/// samples not a square in 1 .. k_max_samples) or a frame buffer that is not exactly one of
/// bytes or floats.
inline void check_launch(const RenderSettings& settings, const FrameOut& out) {
    if (settings.depth < 0 || settings.depth > k_max_depth) GPURT_THROW(UsageError, "depth out of range 0..16");
    if (sample_grid_side(settings.samples) == 0)
        GPURT_THROW(UsageError, "samples per pixel must be a square in 1..1024");
    if (out.rgbf == nullptr) GPURT_THROW(UsageError, "FrameOut: no buffer");
    if (out.sample < 0 || out.samples < 1 || out.samples > sample_count(settings) - out.sample)
        GPURT_THROW(UsageError, "FrameOut: samples out of range for the settings");
}

/// Launches resolve_kernel over [x0, x1) × [y0, y1) on `stream` (exactly one of rgb8, rgbf).
inline void launch_resolve(const float* sum, int samples, int pitch, int x0, int y0, int x1, int y1, std::uint8_t* rgb8,
                           float* rgbf, const OutputTransform& transform, cudaStream_t stream) {
    const dim3 block(128), grid(static_cast<unsigned>((x1 - x0 + 127) / 128), static_cast<unsigned>(y1 - y0));
    detail::resolve_kernel<0><<<grid, block, 0, stream>>>(sum, samples, pitch, x0, y0, x1, y1, rgb8, rgbf, transform);
    GPURT_CUDA_CHECK_LAUNCH("resolve_kernel<<<...>>>");
}

/// Launches the renderer for samples [out.sample, out.sample + out.samples) over all of
/// `cam`'s pixels on `stream` (asynchronous) into `out` (frame-sized, out.pitch = cam.width):
/// sample 0 stored, later ones added, so for out.sample > 0 the buffer must hold the sum of
/// the samples before it (FrameOut). opt.samples_per_launch is render_samples's (FrameRenderer),
/// not this function's. `d_counts` holds k_device_counter_count
/// counters: the kernel adds the rays of each kind to [0..3] and uses [4], which must be 0,
/// to hand out tiles. `scene` must be a view of device arrays (DeviceScene::view()). Throws
/// CudaError if the launch is refused, UsageError for bad settings (check_launch), size or
/// option.
inline void launch_render(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                          const FrameOut& out, unsigned long long* d_counts, cudaStream_t stream = nullptr,
                          const KernelOptions& opt = {}) {
    check_launch(settings, out);
    if (cam.width <= 0 || cam.height <= 0) GPURT_THROW(UsageError, "image size must be positive");
    detail::with_kernel(settings.depth, scene.bvh.node_count > 0, bvh_wants_occupancy(bvh_bytes(scene.bvh)), opt,
                        detail::Launcher{scene, cam, settings, out, d_counts, stream, opt.persistent},
                        has_shapes(scene));
}

/// Returns cudaSuccess when the render kernel has an image this device can run (false on a
/// card older than the build's architecture); no launch.
inline cudaError_t probe_render_kernel() {
    cudaFuncAttributes attr{};
    return cudaFuncGetAttributes(&attr, detail::render_kernel_persistent<1, 1, false, false, false>);
}

/// Resource use (registers, local bytes per thread) of the kernel that `depth`, the scene's
/// BVH (only its counts are read: a host view will do; node_count 0: none), `opt` and
/// `shapes` (the scene has format 1.3 shapes) select, as the driver reports it.
inline cudaFuncAttributes render_kernel_attributes(int depth, const BvhView& bvh = BvhView{},
                                                   const KernelOptions& opt = {}, bool shapes = false) {
    cudaFuncAttributes attr{};
    detail::with_kernel(depth, bvh.node_count > 0, bvh_wants_occupancy(bvh_bytes(bvh)), opt,
                        detail::AttributeReader{&attr, opt.persistent}, shapes);
    return attr;
}

/// Times of one frame, from CUDA events.
struct FrameTiming {
    float kernel_ms = 0.0f;  ///< counter reset, the render kernel(s) and resolve
    float total_ms = 0.0f;   ///< the same + copy of the frame and counters back to the host (thesis §6.2)
};

/// Renders every sample of `settings` over pixels [x0, x1) × [y0, y1) of `cam`'s frame into
/// the frame-sized float buffer `d_sum` (their sum, in sample order; the mean is
/// resolve_kernel's): one launch for all of them, or launches of at most `per_launch` (> 0)
/// samples each. d_counts[0..3] gain the rays; [k_tile_counter] must be 0 and is reset before
/// every further launch.
template <class LaunchOne>
inline void render_samples(const RenderSettings& settings, int pitch, float* d_sum, unsigned long long* d_counts,
                           cudaStream_t stream, int per_launch, LaunchOne&& launch_one) {
    const int n = sample_count(settings);
    const int step = per_launch > 0 && per_launch < n ? per_launch : n;
    for (int s = 0; s < n; s += step) {
        if (s > 0) GPURT_CUDA_CHECK(cudaMemsetAsync(d_counts + k_tile_counter, 0, sizeof(unsigned long long), stream));
        FrameOut out;
        out.rgbf = d_sum;
        out.pitch = pitch;
        out.sample = s;
        out.samples = n - s < step ? n - s : step;
        launch_one(out);
    }
}

/// Owns what rendering frames of one size needs on the device (frame buffers, counters,
/// pinned host staging, events, stream), so repeated frames allocate nothing.
class FrameRenderer {
public:
    FrameRenderer() {
        GPURT_CUDA_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));
        GPURT_CUDA_CHECK(cudaEventCreate(&start_));
        GPURT_CUDA_CHECK(cudaEventCreate(&kernel_done_));
        GPURT_CUDA_CHECK(cudaEventCreate(&copied_));
        d_counts_.allocate(k_device_counter_count);
    }
    FrameRenderer(const FrameRenderer&) = delete;
    FrameRenderer& operator=(const FrameRenderer&) = delete;
    ~FrameRenderer() {
        if (h_frame_) cudaFreeHost(h_frame_);
        if (h_counts_) cudaFreeHost(h_counts_);
        cudaEventDestroy(start_);
        cudaEventDestroy(kernel_done_);
        cudaEventDestroy(copied_);
        cudaStreamDestroy(stream_);
    }

    /// Renders one frame of `scene` (device view) seen by `cam` with `settings` into `out`
    /// (resized to cam.width × cam.height) as bytes, the output conversion `transform`
    /// (color.hpp) made on the device; `counts` receives the rays traced. The timed region
    /// starts before the first kernel and ends when the frame is in (pinned) host memory,
    /// as the thesis timed it (§6.2). Throws CudaError on any failure, a kernel fault included.
    FrameTiming render(const SceneView& scene, const Camera& cam, const RenderSettings& settings, Image& out,
                       RayCounts& counts, const OutputTransform& transform = {}, const KernelOptions& opt = {}) {
        const std::size_t values = static_cast<std::size_t>(cam.width) * cam.height * 3;
        reserve(values, values, true);
        const FrameTiming t = run(scene, cam, settings, counts, opt, transform, true, values);
        out = Image(cam.width, cam.height);
        std::memcpy(out.rgb.data(), h_frame_, values);
        return t;
    }

    /// The same into a linear float film (4 × the bytes to copy back).
    FrameTiming render(const SceneView& scene, const Camera& cam, const RenderSettings& settings, Film& out,
                       RayCounts& counts, const KernelOptions& opt = {}) {
        const std::size_t values = static_cast<std::size_t>(cam.width) * cam.height * 3;
        reserve(values, values * sizeof(float), false);
        const FrameTiming t = run(scene, cam, settings, counts, opt, {}, false, values * sizeof(float));
        out = Film(cam.width, cam.height);
        std::memcpy(out.rgb.data(), h_frame_, values * sizeof(float));
        return t;
    }

    /// Device bytes this renderer holds (frame buffers and counters), scene not included.
    std::size_t device_bytes() const { return d_sum_.bytes() + d_bytes_.bytes() + d_counts_.bytes(); }

private:
    FrameTiming run(const SceneView& scene, const Camera& cam, const RenderSettings& settings, RayCounts& counts,
                    const KernelOptions& opt, const OutputTransform& transform, bool bytes, std::size_t copy_bytes) {
        check_launch(settings, FrameOut{d_sum_.data(), cam.width, 0});
        const int n = sample_count(settings);
        GPURT_CUDA_CHECK(cudaEventRecord(start_, stream_));
        GPURT_CUDA_CHECK(cudaMemsetAsync(d_counts_.data(), 0, d_counts_.bytes(), stream_));
        render_samples(
            settings, cam.width, d_sum_.data(), d_counts_.data(), stream_, opt.samples_per_launch,
            [&](const FrameOut& out) { launch_render(scene, cam, settings, out, d_counts_.data(), stream_, opt); });
        // Bytes, or the mean of several samples: one pass over the frame. One sample into a
        // float film needs none: the render kernel wrote the film itself.
        if (bytes || n > 1)
            launch_resolve(d_sum_.data(), n, cam.width, 0, 0, cam.width, cam.height, bytes ? d_bytes_.data() : nullptr,
                           bytes ? nullptr : d_sum_.data(), transform, stream_);
        GPURT_CUDA_CHECK(cudaEventRecord(kernel_done_, stream_));
        const void* src = bytes ? static_cast<const void*>(d_bytes_.data()) : static_cast<const void*>(d_sum_.data());
        GPURT_CUDA_CHECK(cudaMemcpyAsync(h_frame_, src, copy_bytes, cudaMemcpyDeviceToHost, stream_));
        GPURT_CUDA_CHECK(
            cudaMemcpyAsync(h_counts_, d_counts_.data(), d_counts_.bytes(), cudaMemcpyDeviceToHost, stream_));
        GPURT_CUDA_CHECK(cudaEventRecord(copied_, stream_));
        GPURT_CUDA_CHECK(cudaEventSynchronize(copied_));  // a kernel fault surfaces here
        GPURT_CUDA_CHECK(cudaGetLastError());
        FrameTiming t;
        GPURT_CUDA_CHECK(cudaEventElapsedTime(&t.kernel_ms, start_, kernel_done_));
        GPURT_CUDA_CHECK(cudaEventElapsedTime(&t.total_ms, start_, copied_));
        counts.primary = h_counts_[k_count_primary];
        counts.shadow = h_counts_[k_count_shadow];
        counts.reflection = h_counts_[k_count_reflection];
        counts.refraction = h_counts_[k_count_refraction];
        return t;
    }

    /// Device buffers for `values` floats (and bytes), pinned staging of `staging` bytes.
    void reserve(std::size_t values, std::size_t staging, bool bytes) {
        if (d_sum_.size() < values) d_sum_.allocate(values);
        if (bytes && d_bytes_.size() < values) d_bytes_.allocate(values);
        if (!h_counts_) {
            void* p = nullptr;
            GPURT_CUDA_CHECK(cudaMallocHost(&p, k_device_counter_count * sizeof(unsigned long long)));
            h_counts_ = static_cast<unsigned long long*>(p);
        }
        if (staging <= h_frame_bytes_) return;
        if (h_frame_) {
            cudaFreeHost(h_frame_);
            h_frame_ = nullptr;
            h_frame_bytes_ = 0;
        }
        void* p = nullptr;
        GPURT_CUDA_CHECK(cudaMallocHost(&p, staging));
        h_frame_ = static_cast<std::uint8_t*>(p);
        h_frame_bytes_ = staging;
    }

    cudaStream_t stream_ = nullptr;
    cudaEvent_t start_ = nullptr, kernel_done_ = nullptr, copied_ = nullptr;
    DeviceBuffer<float> d_sum_;           ///< the sum of the samples; the film itself for one sample
    DeviceBuffer<std::uint8_t> d_bytes_;  ///< the resolved 8-bit frame
    DeviceBuffer<unsigned long long> d_counts_;
    std::uint8_t* h_frame_ = nullptr;
    std::size_t h_frame_bytes_ = 0;
    unsigned long long* h_counts_ = nullptr;
};

}  // namespace gpurt::cuda
