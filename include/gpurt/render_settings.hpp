#pragma once
/// \file render_settings.hpp
/// Everything a render needs besides the scene and the camera, as one value: read from the
/// scene file's <Screen> block, overridden by the command line, passed by value to every
/// backend (CPU threads, GPU kernels, tiles, MPI ranks: one broadcast). POD: crosses to the
/// device. A new per-pixel option is a field here and its use in pixel.hpp or trace.hpp.
#include "gpurt/math.hpp"

#include <cstdint>
#include <type_traits>

namespace gpurt {

/// Largest ray-tree depth a render accepts (SPEC §5); bounds the explicit stack.
constexpr int k_max_depth = 16;
/// Most samples per pixel (SPEC §8.1: k² with k ≤ 32).
constexpr int k_max_samples = 1024;

struct RenderSettings {
    int depth = 0;           ///< ray-tree depth, 0 .. k_max_depth (SPEC §5)
    int samples = 1;         ///< samples per pixel, a square k² in 1 .. k_max_samples (SPEC §8.1)
    std::uint32_t seed = 0;  ///< of rnd (sampling.hpp, SPEC §8.1)
    bool jitter = false;     ///< jittered samples (SPEC §8.1); off: the centres of a k × k grid
    Vec3 background{0.0f};   ///< color of a ray that hits nothing (SPEC §8.2); shadow rays unaffected
    bool filtered_shadows = false;  ///< `shadows: filtered` (SPEC §8.6): glass lets a shadow ray through by its transparency
};
static_assert(std::is_trivially_copyable<RenderSettings>::value, "RenderSettings is passed by value to kernels");

/// k of samples = k² (the side of the sample grid); 0 when `samples` is not a square in
/// 1 .. k_max_samples.
GPURT_HD GPURT_INLINE int sample_grid_side(int samples) {
    if (samples < 1 || samples > k_max_samples) return 0;
    for (int k = 1; k * k <= samples; ++k) {
        if (k * k == samples) return k;
    }
    return 0;
}

}  // namespace gpurt
