#pragma once
/// \file cuda/tile_render.cuh
/// One frame on several GPUs (issue 6): render.cuh's persistent kernel launched over a
/// rectangle of the frame, a per-worker tile renderer (stream, counters, pinned staging),
/// and a pool that uploads the scene once to each listed device and renders tiles handed
/// out by render/tile_scheduler.hpp; and the render/tile_workers.hpp workers over it.
/// Every pixel goes through render.cuh's detail::shade_pixel — the very code of the
/// whole-frame kernels (pixel.hpp's render_pixel), stored as linear floats at its place in a
/// frame-sized device buffer — so a frame assembled from tiles on any number of devices
/// equals the single-GPU film exactly.
/// Header-only; include from a .cu file.
#include "gpurt/cuda/bvh_build.cuh"
#include "gpurt/cuda/render.cuh"
#include "gpurt/render/tile_workers.hpp"

#include <cuda_runtime.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace gpurt::cuda {

namespace detail {

struct RectLauncher {
    const SceneView& scene;
    const Camera& cam;
    const RenderSettings& settings;
    TileRect rect;
    const FrameOut& out;
    unsigned long long* d_counts;
    cudaStream_t stream;
    template <int C, int M, bool B, bool S = false>
    void operator()() const {
        launch_persistent<C, M, B, S>(scene, cam, settings, rect.x0, rect.y0, rect.x1, rect.y1, out, d_counts, stream);
    }
};

}  // namespace detail

/// Launches the renderer over pixels `rect` of `cam`'s frame on `stream` (asynchronous).
/// `out` is frame-sized (out.pitch = cam.width); only `rect`'s pixels are written.
/// d_counts[k_tile_counter] must be 0; rays are added to d_counts[0..3]. The kernel chosen
/// by settings and BVH is the same as launch_render's under `opt`. Throws UsageError for
/// bad settings (check_launch) or a rectangle outside the frame, CudaError if refused.
inline void launch_render_rect(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                               const TileRect& rect, const FrameOut& out, unsigned long long* d_counts,
                               cudaStream_t stream = nullptr, const KernelOptions& opt = {}) {
    check_launch(settings, out);
    if (rect.x0 < 0 || rect.y0 < 0 || rect.x1 > cam.width || rect.y1 > cam.height || rect.width() <= 0 ||
        rect.height() <= 0) {
        GPURT_THROW(UsageError, "tile rectangle outside the frame");
    }
    detail::with_kernel(settings.depth, scene.bvh.node_count > 0, bvh_wants_occupancy(bvh_bytes(scene.bvh)), opt,
                        detail::RectLauncher{scene, cam, settings, rect, out, d_counts, stream}, has_shapes(scene));
}

/// One worker of a device: its own stream, counters and pinned staging of one tile, so that
/// several workers (host threads) can keep one device busy at once.
class TileRenderer {
public:
    /// Creates the stream and buffers on `device`, which it makes current.
    TileRenderer(int device, std::size_t max_tile_values) : device_(device) {
        GPURT_CUDA_CHECK(cudaSetDevice(device));
        GPURT_CUDA_CHECK(cudaStreamCreateWithFlags(&stream_, cudaStreamNonBlocking));
        d_counts_.allocate(k_device_counter_count);
        GPURT_CUDA_CHECK(cudaMemsetAsync(d_counts_.data(), 0, d_counts_.bytes(), stream_));
        void* p = nullptr;
        GPURT_CUDA_CHECK(cudaMallocHost(&p, max_tile_values * sizeof(float)));
        h_tile_ = static_cast<float*>(p);
        capacity_ = max_tile_values;
        GPURT_CUDA_CHECK(cudaStreamSynchronize(stream_));
    }
    TileRenderer(const TileRenderer&) = delete;
    TileRenderer& operator=(const TileRenderer&) = delete;
    ~TileRenderer() {
        cudaSetDevice(device_);
        if (h_tile_) cudaFreeHost(h_tile_);
        cudaStreamDestroy(stream_);
    }

    /// Renders pixels `rect` of the frame into `d_frame` (frame-sized linear floats, on this
    /// device) and copies them, compact, to host memory `rgb` (rect.values()); blocks until
    /// they are there. Call from one host thread at a time. Throws CudaError, a kernel fault
    /// included.
    /// Workers of one device share `d_frame`: their rectangles never overlap.
    void render(const SceneView& scene, const Camera& cam, const RenderSettings& settings, const TileRect& rect,
                float* d_frame, float* rgb) {
        if (rect.values() > capacity_) GPURT_THROW(UsageError, "TileRenderer: tile larger than its staging");
        GPURT_CUDA_CHECK(cudaSetDevice(device_));
        GPURT_CUDA_CHECK(cudaMemsetAsync(d_counts_.data() + k_tile_counter, 0, sizeof(unsigned long long), stream_));
        render_samples(settings, cam.width, d_frame, d_counts_.data(), stream_, 0, [&](const FrameOut& out) {
            launch_render_rect(scene, cam, settings, rect, out, d_counts_.data(), stream_);
        });
        const int n = sample_count(settings);
        if (n > 1)  // the mean, in place
            launch_resolve(d_frame, n, cam.width, rect.x0, rect.y0, rect.x1, rect.y1, nullptr, d_frame, {}, stream_);
        const std::size_t pitch = static_cast<std::size_t>(cam.width) * 3 * sizeof(float);
        const std::size_t row = static_cast<std::size_t>(rect.width()) * 3 * sizeof(float);
        const float* src = d_frame + (static_cast<std::size_t>(rect.y0) * cam.width + rect.x0) * 3;
        GPURT_CUDA_CHECK(cudaMemcpy2DAsync(h_tile_, row, src, pitch, row, static_cast<std::size_t>(rect.height()),
                                           cudaMemcpyDeviceToHost, stream_));
        GPURT_CUDA_CHECK(cudaStreamSynchronize(stream_));  // a kernel fault surfaces here
        GPURT_CUDA_CHECK(cudaGetLastError());
        std::memcpy(rgb, h_tile_, rect.values() * sizeof(float));
    }

    /// Rays traced by this worker's tiles so far.
    RayCounts counts() const {
        unsigned long long h[k_device_counter_count] = {};
        GPURT_CUDA_CHECK(cudaSetDevice(device_));
        GPURT_CUDA_CHECK(cudaMemcpy(h, d_counts_.data(), sizeof h, cudaMemcpyDeviceToHost));
        return RayCounts{h[k_count_primary], h[k_count_shadow], h[k_count_reflection], h[k_count_refraction]};
    }
    int device() const { return device_; }

private:
    int device_;
    cudaStream_t stream_ = nullptr;
    DeviceBuffer<unsigned long long> d_counts_;
    float* h_tile_ = nullptr;
    std::size_t capacity_ = 0;  ///< floats
};

/// The scene on every device of a list, and `workers_per_entry` TileRenderers per list entry.
/// A device listed twice gets one scene and one frame buffer but twice the workers (that is
/// how the multi-device path is tested on one GPU).
class DeviceTilePool {
public:
    /// Uploads `scene` (a host view) to each distinct device of `devices` and allocates a
    /// float frame buffer of `cam`'s size there. Throws CudaError (no such device, out of memory).
    /// With `device_bvh`, a scene view without BVH and shapes gets one built on each device.
    DeviceTilePool(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                   const std::vector<int>& devices, std::size_t max_tile_values, int workers_per_entry = 2,
                   bool device_bvh = false)
        : cam_(cam), settings_(settings) {
        if (devices.empty()) GPURT_THROW(UsageError, "DeviceTilePool: no device listed");
        const std::size_t frame_values = static_cast<std::size_t>(cam.width) * cam.height * 3;
        for (int d : devices) {
            std::size_t slot = distinct_.size();
            for (std::size_t i = 0; i < distinct_.size(); ++i)
                if (distinct_[i]->device == d) slot = i;
            if (slot == distinct_.size()) {
                GPURT_CUDA_CHECK(cudaSetDevice(d));
                auto dev = std::make_unique<PerDevice>();
                dev->device = d;
                dev->scene.upload(scene);
                if (device_bvh && scene.bvh.node_count == 0 && !has_shapes(scene)) {
                    GpuBvhBuildTimes bt;
                    dev->scene.adopt_bvh(DeviceBvhBuilder().build(dev->scene.view(), &bt));
                    bvh_build_ms_ = std::max(bvh_build_ms_, static_cast<double>(bt.total_ms));
                }
                dev->frame.allocate(frame_values);
                distinct_.push_back(std::move(dev));
            }
            for (int w = 0; w < workers_per_entry; ++w) {
                workers_.push_back(Worker{slot, std::make_unique<TileRenderer>(d, max_tile_values)});
            }
        }
    }
    DeviceTilePool(const DeviceTilePool&) = delete;
    DeviceTilePool& operator=(const DeviceTilePool&) = delete;
    ~DeviceTilePool() {
        workers_.clear();
        for (auto& dev : distinct_) {  // free each device's arrays with that device current
            cudaSetDevice(dev->device);
            dev.reset();
        }
    }

    int workers() const { return static_cast<int>(workers_.size()); }
    /// The slowest device's BVH build (0 when none was built here).
    double bvh_build_ms() const { return bvh_build_ms_; }
    /// The device worker `w` renders on.
    int device_of(int w) const { return workers_[static_cast<std::size_t>(w)].renderer->device(); }
    /// Renders tile `rect` on worker `w`'s device into `rgb` (compact); thread-safe across
    /// distinct workers.
    void render(int w, const TileRect& rect, float* rgb) {
        Worker& wk = workers_[static_cast<std::size_t>(w)];
        PerDevice& dev = *distinct_[wk.slot];
        wk.renderer->render(dev.scene.view(), cam_, settings_, rect, dev.frame.data(), rgb);
    }
    /// Rays traced by all workers; call after they have finished.
    RayCounts counts() const {
        RayCounts sum{0, 0, 0, 0};
        for (const Worker& wk : workers_) sum += wk.renderer->counts();
        return sum;
    }

private:
    struct PerDevice {
        int device = 0;
        DeviceScene scene;
        DeviceBuffer<float> frame;
    };
    struct Worker {
        std::size_t slot;
        std::unique_ptr<TileRenderer> renderer;
    };
    Camera cam_;
    RenderSettings settings_;
    std::vector<std::unique_ptr<PerDevice>> distinct_;
    std::vector<Worker> workers_;
    double bvh_build_ms_ = 0.0;
};

/// Tiles of a multi-device frame: 512 × 256 pixels (4096 warps, about one wave of an H100
/// at the renderer's occupancy), two workers per listed device so that one tile's tail
/// overlaps the next tile's start.
constexpr int k_device_tile_w = 512;
constexpr int k_device_tile_h = 256;

struct MultiDeviceResult {
    RayCounts counts{};
    std::vector<int> tiles_per_worker;  ///< per worker (workers_per_entry per list entry, in list order)
    bool cancelled = false;
};

/// Renders `scene` (a host view) seen by `cam` with `settings` into `out` on the devices
/// `devices` (a device may repeat), tiles handed out dynamically (render/tile_scheduler.hpp).
/// `progress` as in FrameTiles. Throws CudaError on any device's failure (the other workers
/// stop first).
inline MultiDeviceResult render_frame_devices(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                                              const std::vector<int>& devices, Film& out, int tile_w = k_device_tile_w,
                                              int tile_h = k_device_tile_h,
                                              const std::function<bool(int, int)>& progress = {},
                                              int workers_per_entry = 2) {
    const TileGrid grid(cam.width, cam.height, tile_w, tile_h);
    DeviceTilePool pool(scene, cam, settings, devices, grid.max_tile_values(), workers_per_entry);
    FrameTiles tiles(grid, out, pool.workers());
    tiles.progress = progress;
    run_tile_workers(tiles, grid, pool.workers(),
                     [&pool](int w, int, const TileRect& r, float* rgb) { pool.render(w, r, rgb); });
    MultiDeviceResult result;
    result.counts = pool.counts();
    result.tiles_per_worker = tiles.tiles_per_worker();
    result.cancelled = tiles.cancelled();
    return result;
}

/// render/tile_workers.hpp's workers on the GPUs `devices` (a device may repeat: it then
/// gets more workers), the scene uploaded once per distinct device, tiles of at most
/// `max_tile_values` floats. Throws CudaError.
class GpuTileWorkers final : public TileWorkers {
public:
    GpuTileWorkers(const SceneView& scene, const Camera& camera, const RenderSettings& settings,
                   const std::vector<int>& devices, std::size_t max_tile_values, bool device_bvh = false)
        : pool_(scene, camera, settings, devices, max_tile_values, 2, device_bvh), devices_(devices) {}
    int count() const override { return pool_.workers(); }
    void render(int worker, const TileRect& rect, float* rgb) override { pool_.render(worker, rect, rgb); }
    RayCounts counts() const override { return pool_.counts(); }
    double bvh_build_ms() const override { return pool_.bvh_build_ms(); }
    std::string describe() const override {
        std::string list;
        for (int d : devices_) list += (list.empty() ? "" : ",") + std::to_string(d);
        cudaDeviceProp prop{};
        GPURT_CUDA_CHECK(cudaGetDeviceProperties(&prop, devices_.front()));
        return "gpu, devices " + list + " (" + prop.name + (devices_.size() > 1 ? ", ..." : "") + "), " +
               std::to_string(count()) + " workers";
    }

private:
    DeviceTilePool pool_;
    std::vector<int> devices_;
};

}  // namespace gpurt::cuda
