#pragma once
/// \file cpu/render_tile.hpp
/// One tile of a frame on the calling CPU thread: the same per-pixel code as render_cpu
/// (cpu/render.hpp), so a frame assembled from tiles equals the frame rendered whole.
#include "gpurt/cpu/tile_scheduler.hpp"
#include "gpurt/trace.hpp"

#include <cstdint>

namespace gpurt {

/// Traces pixels `rect` of the frame `camera` sees (rect inside camera.width × camera.height)
/// and writes them compact (rect.bytes() bytes, row-major) to `rgb`; adds the rays to `counts`.
inline void render_tile_cpu(const SceneView& scene, const Camera& camera, const TileRect& rect, std::uint8_t* rgb,
                            RayCounts& counts) {
    for (int y = rect.y0; y < rect.y1; ++y) {
        for (int x = rect.x0; x < rect.x1; ++x) {
            const Vec3 c = trace_tree(scene, camera_ray_pixel(camera, x, y), counts);
            std::uint8_t* p = rgb + (static_cast<std::size_t>(y - rect.y0) * rect.width() + (x - rect.x0)) * 3;
            p[0] = to_byte(c.x);
            p[1] = to_byte(c.y);
            p[2] = to_byte(c.z);
        }
    }
}

}  // namespace gpurt
