#pragma once
/// \file cpu/render.hpp
/// The CPU renderer: the core's trace_tree over all pixels, on a pool of threads that take
/// 16×16 tiles from a shared counter. Each pixel is computed by the same code whatever the
/// thread count, so the image does not depend on it.
#include "gpurt/image.hpp"
#include "gpurt/trace.hpp"

#include <algorithm>
#include <atomic>
#include <functional>
#include <thread>
#include <system_error>
#include <vector>

namespace gpurt {

struct CpuRenderOptions {
    int threads = 0;  ///< 0: std::thread::hardware_concurrency()
    int tile = 16;    ///< tile side in pixels
    /// Called now and then from the rendering threads with (tiles done, tiles in all);
    /// returning false cancels the render (the image is then incomplete).
    std::function<bool(int, int)> progress;
};

struct CpuRenderResult {
    RayCounts counts{};
    bool cancelled = false;
};

/// Renders `scene` seen by `camera` (image size camera.width × camera.height) into `out`.
inline CpuRenderResult render_cpu(const SceneView& scene, const Camera& camera, Image& out,
                                  const CpuRenderOptions& opt = {}) {
    out = Image(camera.width, camera.height);
    const int tile = std::max(1, opt.tile);
    const int tiles_x = (camera.width + tile - 1) / tile;
    const int tiles_y = (camera.height + tile - 1) / tile;
    const int tile_count = tiles_x * tiles_y;
    int threads = opt.threads > 0 ? opt.threads : static_cast<int>(std::thread::hardware_concurrency());
    threads = std::max(1, std::min(threads, tile_count));

    std::atomic<int> next{0};
    std::atomic<int> done{0};
    std::atomic<bool> cancel{false};
    std::vector<RayCounts> per_thread(threads, RayCounts{});
    auto worker = [&](int id) {
        RayCounts& counts = per_thread[id];
        for (;;) {
            if (cancel.load(std::memory_order_relaxed)) return;
            const int t = next.fetch_add(1, std::memory_order_relaxed);
            if (t >= tile_count) return;
            const int x0 = (t % tiles_x) * tile, y0 = (t / tiles_x) * tile;
            const int x1 = std::min(x0 + tile, camera.width), y1 = std::min(y0 + tile, camera.height);
            for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < x1; ++x) {
                    const Vec3 c = trace_tree(scene, camera_ray_pixel(camera, x, y), counts);
                    std::uint8_t* p = out.pixel(x, y);
                    p[0] = to_byte(c.x);
                    p[1] = to_byte(c.y);
                    p[2] = to_byte(c.z);
                }
            }
            const int d = done.fetch_add(1, std::memory_order_relaxed) + 1;
            if (opt.progress && !opt.progress(d, tile_count)) cancel.store(true);
        }
    };
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(threads - 1));  // so that only the thread start can throw below
    for (int i = 1; i < threads; ++i) {
        // A thread the system cannot start (its stack cannot be mapped, a process limit)
        // means fewer threads, not a crash: tiles are claimed dynamically, the image is the same.
        try {
            pool.emplace_back(worker, i);
        } catch (const std::system_error&) { break; }
    }
    worker(0);
    for (std::thread& th : pool) th.join();

    CpuRenderResult result;
    for (const RayCounts& c : per_thread) {
        result.counts.primary += c.primary;
        result.counts.shadow += c.shadow;
        result.counts.reflection += c.reflection;
        result.counts.refraction += c.refraction;
    }
    result.cancelled = cancel.load();
    return result;
}

}  // namespace gpurt
