#pragma once
/// \file render/renderer.hpp
/// The library's one entry point for a whole frame: render(scene, camera, settings, request)
/// on a backend chosen by name — "cpu" (threads of this process), "gpu" (device 0, the whole
/// frame in one launch), "gpu" with a device list (tiles handed out over the listed
/// devices), or "mpi" (the ranks of an MPI job share the frame in tiles, each on its CPU
/// cores or its GPU) — with progress and cancel callbacks. A program that links gpurt's CUDA
/// code (includes gpurt/cuda/backend.cuh in one .cu file) has the "gpu" backend; without it,
/// asking for the GPU is a CudaError that says so. The "mpi" backend runs over any Ranks
/// (render/ranks.hpp): gpurt::mpi's (gpurt/mpi/ranks.hpp) in a program that links it.
#include "gpurt/camera.hpp"
#include "gpurt/color.hpp"
#include "gpurt/cpu/render.hpp"
#include "gpurt/error.hpp"
#include "gpurt/film.hpp"
#include "gpurt/image.hpp"
#include "gpurt/render/ranks.hpp"
#include "gpurt/render/tile_workers.hpp"
#include "gpurt/render_settings.hpp"
#include "gpurt/scene.hpp"

#include <algorithm>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace gpurt {

/// Where and how to render one frame.
struct RenderRequest {
    std::string backend = "cpu";  ///< "cpu", "gpu" or "mpi"
    std::vector<int> devices;     ///< gpu: empty = device 0 alone, whole frame; else tiles over these
    int threads = 0;              ///< cpu: 0 = one per core
    /// mpi: the job's ranks (every rank calls render() with its own request); required.
    Ranks* ranks = nullptr;
    /// mpi: what this rank renders its tiles on, "cpu" or "gpu" (`devices`, or when empty the
    /// GPU of its local rank modulo the host's GPUs). Rank 0's choice sets the tile size.
    std::string rank_backend = "cpu";
    /// 8-bit output wanted: on the single-GPU path the conversion is fused on the device and
    /// RenderOutput::image is filled instead of the film (a quarter of the copy back).
    /// Everywhere else the film is filled and the writer converts, with the same function.
    bool bytes = false;
    OutputTransform transform{};  ///< the conversion of `bytes`
    /// Called now and then with (units done, units in all): tiles, or 0/1 for a single
    /// launch. Returning false cancels the render.
    std::function<bool(int, int)> progress;
    /// mpi: polled by every rank between tiles; returning true cancels the frame on all ranks.
    std::function<bool()> cancel;
    /// gpu: where the scene view has no BVH and no format 1.3 shapes, build one on each device
    /// after the upload (cuda/bvh_build.cuh, PLOC) instead of tracing brute force.
    bool device_bvh = false;
};

/// What a render delivers.
struct RenderOutput {
    Film film;    ///< linear RGB, unless `has_image`
    Image image;  ///< bytes through request.transform, when has_image
    bool has_image = false;
    RayCounts counts{};
    bool cancelled = false;
    double kernel_ms = 0.0;             ///< GPU: CUDA-event time of the kernels (0 on the CPU)
    double device_bvh_ms = 0.0;         ///< GPU with RenderRequest::device_bvh: the device build (slowest device)
    std::uint32_t device_bvh_nodes = 0; ///< its nodes (single-GPU path; 0 on the tiled path)
    std::string description;            ///< e.g. "cpu, 16 threads", "gpu NVIDIA H100 ...", "mpi, 2 ranks, ..."
    std::vector<int> tiles_per_worker;  ///< tiled renders (mpi: tiles per rank, on rank 0)
};

/// Tiles of a frame shared by GPUs: 512 × 256 pixels (about one wave of an H100 per tile).
constexpr int k_gpu_tile_w = 512;
constexpr int k_gpu_tile_h = 256;

/// The GPU half, filled in by gpurt/cuda/backend.cuh where a program links it.
struct GpuBackend {
    /// True when a CUDA device can be used; otherwise false with the reason in `why`.
    bool (*available)(std::string& why) = nullptr;
    /// CUDA devices this process sees (0 with the reason in `why`).
    int (*device_count)(std::string& why) = nullptr;
    /// Uploads `scene` to device 0 and renders one frame (whole-frame kernel).
    RenderOutput (*render_frame)(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                                 const RenderRequest& request) = nullptr;
    /// Workers on `devices`, tiles of at most `max_tile_values` floats; `device_bvh` as
    /// RenderRequest::device_bvh.
    std::unique_ptr<TileWorkers> (*tile_workers)(const SceneView& scene, const Camera& cam,
                                                 const RenderSettings& settings, const std::vector<int>& devices,
                                                 std::size_t max_tile_values, bool device_bvh) = nullptr;
};

/// The registered GPU backend, or null in a program without gpurt's CUDA code.
inline const GpuBackend*& gpu_backend() {
    static const GpuBackend* backend = nullptr;
    return backend;
}

/// True when this program can render on a GPU now; else false with the reason in `why`.
inline bool gpu_usable(std::string& why) {
    if (!gpu_backend()) {
        why = "this build has no CUDA renderer";
        return false;
    }
    return gpu_backend()->available(why);
}

/// Workers for a tiled frame: on the GPUs `devices`, or on `threads` CPU cores when
/// `devices` is empty and `backend` is "cpu". Throws CudaError where the GPU is asked for
/// and cannot be had.
inline std::unique_ptr<TileWorkers> make_tile_workers(const std::string& backend, const SceneView& scene,
                                                      const Camera& cam, const RenderSettings& settings,
                                                      const std::vector<int>& devices, int threads,
                                                      std::size_t max_tile_values, bool device_bvh = false) {
    if (backend == "cpu") return std::make_unique<CpuTileWorkers>(scene, cam, settings, threads);
    if (backend != "gpu") GPURT_THROW(UsageError, "unknown backend '" + backend + "' (expected cpu or gpu)");
    std::string why;
    if (!gpu_usable(why)) GPURT_THROW(CudaError, "no usable GPU: " + why);
    return gpu_backend()->tile_workers(scene, cam, settings, devices.empty() ? std::vector<int>{0} : devices,
                                       max_tile_values, device_bvh);
}

/// Throws UsageError for settings or a camera no backend can render.
inline void check_frame(const Camera& cam, const RenderSettings& settings) {
    if (settings.depth < 0 || settings.depth > k_max_depth) GPURT_THROW(UsageError, "depth out of range 0..16");
    if (sample_grid_side(settings.samples) == 0)
        GPURT_THROW(UsageError, "samples per pixel must be a square in 1..1024");
    if (cam.width <= 0 || cam.height <= 0) GPURT_THROW(UsageError, "image size must be positive");
}

/// What every rank must agree on before an "mpi" render: rank 0's copy is broadcast.
struct RanksFrame {
    int tile_w = 0, tile_h = 0;
    Camera camera{};
    RenderSettings settings{};
};
static_assert(std::is_trivially_copyable<RanksFrame>::value, "broadcast as bytes");

/// The "mpi" backend of render(): collective over request.ranks. Rank 0's camera, settings
/// and tile size (k_gpu_tile_w × k_gpu_tile_h where it renders on a GPU, else k_cpu_tile)
/// are the frame's; a rank whose frame differs in size or depth fails. An error on any rank
/// is thrown on every rank (Ranks::agree). Rank 0 returns the film; the others an empty one.
inline RenderOutput render_on_ranks(const SceneView& view, const Camera& cam, const RenderSettings& settings,
                                    const RenderRequest& request) {
    if (!request.ranks)
        GPURT_THROW(UsageError, "the mpi backend needs the ranks of the job (RenderRequest::ranks)");
    Ranks& ranks = *request.ranks;
    const bool gpu = request.rank_backend == "gpu";
    RanksFrame shared{gpu ? k_gpu_tile_w : k_cpu_tile, gpu ? k_gpu_tile_h : k_cpu_tile, cam, settings};
    ranks.broadcast(&shared, sizeof shared);
    std::unique_ptr<TileWorkers> workers;
    std::exception_ptr error;
    try {
        check_frame(cam, settings);
        if (shared.camera.width != cam.width || shared.camera.height != cam.height ||
            shared.settings.depth != settings.depth) {
            GPURT_THROW(UsageError, "this rank renders a different frame (size or depth) than rank 0");
        }
        if (!gpu && request.rank_backend != "cpu")
            GPURT_THROW(UsageError, "unknown rank backend '" + request.rank_backend + "' (expected cpu or gpu)");
        const TileGrid grid(shared.camera.width, shared.camera.height, shared.tile_w, shared.tile_h);
        std::vector<int> devices = request.devices;
        if (gpu && devices.empty()) {
            std::string why;
            if (!gpu_usable(why)) GPURT_THROW(CudaError, "no usable GPU: " + why);
            // Ranks sharing a host share its GPUs out by their local rank.
            devices.push_back(ranks.local_rank() % std::max(gpu_backend()->device_count(why), 1));
        }
        workers = make_tile_workers(request.rank_backend, view, shared.camera, shared.settings, devices,
                                    request.threads, grid.max_tile_values());
    } catch (...) { error = std::current_exception(); }
    ranks.agree(error);

    const TileGrid grid(shared.camera.width, shared.camera.height, shared.tile_w, shared.tile_h);
    RenderOutput out;
    RanksRender r = ranks.render_tiles(*workers, grid, out.film, request.progress, request.cancel);
    out.cancelled = ranks.agree(r.error, r.cancelled ? 1 : 0) != 0;
    out.counts = r.counts;
    out.tiles_per_worker = r.tiles_per_rank;
    std::string per;
    for (int t : r.tiles_per_rank) per += (per.empty() ? "" : " ") + std::to_string(t);
    out.description = "mpi, " + std::to_string(ranks.size()) + (ranks.size() == 1 ? " rank" : " ranks") +
                      ", tiles " + std::to_string(grid.tile_w) + "x" + std::to_string(grid.tile_h) + " per rank " +
                      per + "; rank " + std::to_string(ranks.rank()) + ": " + workers->describe();
    return out;
}

/// Renders `scene` (its arrays, and its BVH if built) seen by `cam` with `settings` as
/// `request` asks. Throws UsageError for bad settings or an unknown backend, CudaError for
/// a GPU that cannot be had or fails. A cancelled render returns with `cancelled` set and
/// an incomplete film.
inline RenderOutput render(const Scene& scene, const Camera& cam, const RenderSettings& settings,
                           const RenderRequest& request) {
    const SceneView view = make_view(scene);
    // Collective: its own checks end in an agreement, so that no rank is left waiting.
    if (request.backend == "mpi") return render_on_ranks(view, cam, settings, request);
    check_frame(cam, settings);
    RenderOutput out;
    if (request.backend == "cpu") {
        CpuRenderOptions ro;
        ro.threads = request.threads;
        ro.progress = request.progress;
        const CpuRenderResult r = render_cpu(view, cam, settings, out.film, ro);
        out.counts = r.counts;
        out.cancelled = r.cancelled;
        const int tiles = ((cam.width + ro.tile - 1) / ro.tile) * ((cam.height + ro.tile - 1) / ro.tile);
        const int threads = std::max(1, std::min(cpu_thread_count(request.threads), tiles));
        out.description = "cpu, " + std::to_string(threads) + (threads == 1 ? " thread" : " threads");
        return out;
    }
    if (request.backend != "gpu")
        GPURT_THROW(UsageError, "unknown backend '" + request.backend + "' (expected cpu, gpu or mpi)");
    std::string why;
    if (!gpu_usable(why)) GPURT_THROW(CudaError, "no usable GPU: " + why);
    if (request.devices.empty()) return gpu_backend()->render_frame(view, cam, settings, request);
    std::unique_ptr<TileWorkers> workers =
        make_tile_workers("gpu", view, cam, settings, request.devices, 0,
                          TileGrid(cam.width, cam.height, k_gpu_tile_w, k_gpu_tile_h).max_tile_values(),
                          request.device_bvh);
    out.cancelled = !render_frame_tiles(*workers, cam, k_gpu_tile_w, k_gpu_tile_h, out.film, request.progress,
                                        &out.tiles_per_worker);
    out.counts = workers->counts();
    out.device_bvh_ms = workers->bvh_build_ms();
    std::string per;
    for (int t : out.tiles_per_worker) per += (per.empty() ? "" : " ") + std::to_string(t);
    out.description = workers->describe() + ", tiles " + std::to_string(k_gpu_tile_w) + "x" +
                      std::to_string(k_gpu_tile_h) + " per worker " + per;
    return out;
}

}  // namespace gpurt
