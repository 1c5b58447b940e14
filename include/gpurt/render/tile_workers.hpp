#pragma once
/// \file render/tile_workers.hpp
/// Renderers that share one frame out in tiles (several GPUs, MPI ranks, CPU cores): a set
/// of workers that each render one tile at a time on their own host thread, and the CPU's
/// own workers. The GPU's are cuda/tile_render.cuh's GpuTileWorkers. Every worker
/// runs the one pixel path (pixel.hpp), so a frame assembled from tiles equals the frame
/// rendered whole, on any backend.
#include "gpurt/cpu/render.hpp"
#include "gpurt/render/tile_scheduler.hpp"
#include "gpurt/render_settings.hpp"
#include "gpurt/scene_view.hpp"

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace gpurt {

class TileWorkers {
public:
    virtual ~TileWorkers() = default;
    /// Number of workers (ids 0..count()-1); each may run on its own thread.
    virtual int count() const = 0;
    /// Renders pixels `rect` of the frame for worker `worker` into `rgb` (compact linear RGB,
    /// rect.values() floats).
    virtual void render(int worker, const TileRect& rect, float* rgb) = 0;
    /// Rays traced by all workers; call after they have finished.
    virtual RayCounts counts() const = 0;
    /// e.g. "gpu, devices 0,1 (NVIDIA H100 ...), 4 workers" or "cpu, 16 threads".
    virtual std::string describe() const = 0;
    /// Milliseconds the workers spent building a BVH of their own (the GPU builder, the
    /// slowest device), 0 where they trace the scene's.
    virtual double bvh_build_ms() const { return 0.0; }
};

/// Tiles of a frame shared by MPI ranks that render on their CPU cores.
constexpr int k_cpu_tile = 32;

/// Workers on the CPU cores of this process, over a host scene view.
class CpuTileWorkers final : public TileWorkers {
public:
    /// `threads` workers (0: one per core); `scene`'s arrays must outlive the workers.
    CpuTileWorkers(const SceneView& scene, const Camera& camera, const RenderSettings& settings, int threads)
        : view_(scene),
          camera_(camera),
          settings_(settings),
          per_worker_(static_cast<std::size_t>(
                          std::max(threads > 0 ? threads : static_cast<int>(std::thread::hardware_concurrency()), 1)),
                      RayCounts{0, 0, 0, 0}) {}
    int count() const override { return static_cast<int>(per_worker_.size()); }
    void render(int worker, const TileRect& rect, float* rgb) override {
        render_tile_cpu(view_, camera_, settings_, rect, rgb, per_worker_[static_cast<std::size_t>(worker)]);
    }
    RayCounts counts() const override {
        RayCounts sum{0, 0, 0, 0};
        for (const RayCounts& c : per_worker_) sum += c;
        return sum;
    }
    std::string describe() const override {
        return "cpu, " + std::to_string(count()) + (count() == 1 ? " thread" : " threads");
    }

private:
    SceneView view_;
    Camera camera_;
    RenderSettings settings_;
    std::vector<RayCounts> per_worker_;
};

/// Renders a whole frame in this process with `workers`, tiles tile_w × tile_h handed out
/// dynamically; `progress` as FrameTiles takes it. Returns false when cancelled.
inline bool render_frame_tiles(TileWorkers& workers, const Camera& camera, int tile_w, int tile_h, Film& out,
                               const std::function<bool(int, int)>& progress,
                               std::vector<int>* tiles_per_worker = nullptr) {
    const TileGrid grid(camera.width, camera.height, tile_w, tile_h);
    FrameTiles tiles(grid, out, workers.count());
    tiles.progress = progress;
    run_tile_workers(tiles, grid, workers.count(),
                     [&workers](int w, int, const TileRect& r, float* rgb) { workers.render(w, r, rgb); });
    if (tiles_per_worker) *tiles_per_worker = tiles.tiles_per_worker();
    return !tiles.cancelled();
}

}  // namespace gpurt
