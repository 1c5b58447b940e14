#pragma once
/// \file cli/tile_workers.hpp
/// The CLI's seam to tile rendering for `--devices` and MPI (issue 6, docs/multi-gpu.md):
/// a set of workers that each render one tile at a time on their own host thread, on a GPU
/// (tile_workers_gpu.cu in a CUDA build, tile_workers_none.cpp otherwise) or on a CPU core.
#include "gpurt/cpu/tile_scheduler.hpp"
#include "gpurt/io/scene.hpp"
#include "gpurt/shading.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gpurt::cli {

/// Tiles of a frame shared by GPUs: 512 × 256 pixels, as cuda::k_device_tile_w/h (about one
/// wave of an H100 per tile; tile_workers_gpu.cu checks they agree).
constexpr int k_gpu_tile_w = 512;
constexpr int k_gpu_tile_h = 256;
/// Tiles of a frame shared by MPI ranks that render on their CPU cores.
constexpr int k_cpu_tile = 32;

class TileWorkers {
public:
    virtual ~TileWorkers() = default;
    /// Number of workers (ids 0..count()-1); each may run on its own thread.
    virtual int count() const = 0;
    /// Renders pixels `rect` of the frame for worker `worker` into `rgb` (compact RGB8).
    virtual void render(int worker, const TileRect& rect, std::uint8_t* rgb) = 0;
    /// Rays traced by all workers; call after they have finished.
    virtual RayCounts counts() const = 0;
    /// e.g. "gpu, devices 0,1 (NVIDIA H100 ...), 4 workers" or "cpu, 16 threads".
    virtual std::string describe() const = 0;
};

/// CUDA devices this process sees (0 with the reason in `why` where none, or in a build
/// without CUDA).
int cuda_device_count(std::string& why);

/// Workers on the GPUs `devices` (a device may repeat: it then gets more workers), scene
/// uploaded once per distinct device; tiles at most `max_tile_bytes`. Throws CudaError.
std::unique_ptr<TileWorkers> make_gpu_tile_workers(const Scene& scene, const Camera& camera,
                                                   const std::vector<int>& devices, std::size_t max_tile_bytes);

/// `threads` workers on CPU cores (0: one per core). `scene` must outlive them.
std::unique_ptr<TileWorkers> make_cpu_tile_workers(const Scene& scene, const Camera& camera, int threads);

/// Parses --devices: "all" (every device of `device_count`) or a comma-separated list of
/// device numbers, e.g. "0,1" ("0,0" lists device 0 twice: two sets of workers on one card).
/// Throws UsageError for bad syntax, CudaError for a device that this machine lacks.
std::vector<int> parse_device_list(const std::string& text, int device_count);

/// Renders a whole frame in this process with `workers`, tiles tile_w × tile_h handed out
/// dynamically; `progress` as FrameTiles takes it. Returns false when cancelled.
bool render_frame_tiles(TileWorkers& workers, const Camera& camera, int tile_w, int tile_h, Image& out,
                        const std::function<bool(int, int)>& progress, std::vector<int>* tiles_per_worker = nullptr);

}  // namespace gpurt::cli
