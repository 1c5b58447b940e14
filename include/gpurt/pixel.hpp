#pragma once
/// \file pixel.hpp
/// The one pixel path: the linear color of pixel (i, j) from the scene, the camera and the
/// render settings. Every backend (CPU threads, CPU tiles, GPU frames and tiles, several
/// GPUs, MPI ranks) computes a pixel through render_sample and nothing else — the CPU by
/// render_pixel, the GPU each thread its pixel's samples into the frame, summed in
/// render_pixel's order — so they agree
/// by construction; what happens to the color afterwards (a float film, or bytes through
/// color.hpp) is the output step's.
#include "gpurt/camera.hpp"
#include "gpurt/render_settings.hpp"
#include "gpurt/sampling.hpp"
#include "gpurt/trace.hpp"

namespace gpurt {

/// Image-plane point of sample s = a·k + b of pixel (i, j) (SPEC §8.1): (i + (b + 0.5 + δx)/k,
/// j + (a + 0.5 + δy)/k), δ from rnd with settings.jitter, else 0; k = √settings.samples.
GPURT_HD GPURT_INLINE void sample_point(const RenderSettings& settings, int i, int j, int s, float& x, float& y) {
    float dx = 0.0f, dy = 0.0f;
    if (settings.jitter) {
        const auto ui = static_cast<std::uint32_t>(i), uj = static_cast<std::uint32_t>(j);
        dx = rnd(settings.seed, ui, uj, static_cast<std::uint32_t>(s), 0u) - 0.5f;
        dy = rnd(settings.seed, ui, uj, static_cast<std::uint32_t>(s), 1u) - 0.5f;
    }
    // One sample: a = b = 0 and the division by k = 1 is exact, so it is left out (the GPU's
    // one-sample kernels then carry no division).
    if (settings.samples <= 1) {
        x = static_cast<float>(i) + (0.5f + dx);
        y = static_cast<float>(j) + (0.5f + dy);
        return;
    }
    const int k0 = sample_grid_side(settings.samples);
    const int k = k0 < 1 ? 1 : k0;
    const int a = s / k, b = s - a * k;
    const float kf = static_cast<float>(k);
    x = static_cast<float>(i) + (static_cast<float>(b) + 0.5f + dx) / kf;
    y = static_cast<float>(j) + (static_cast<float>(a) + 0.5f + dy) / kf;
}

/// Linear color of sample s of pixel (i, j): the ray tree of the primary ray through
/// sample_point. With one sample and no jitter the point is (i + 0.5, j + 0.5) exactly: the
/// thesis's ray through the pixel centre.
template <int Capacity = k_max_depth + 1>
GPURT_HD GPURT_INLINE Vec3 render_sample(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                                         int i, int j, int s, RayCounts& counts) {
    float x = 0.0f, y = 0.0f;
    sample_point(settings, i, j, s, x, y);
    const SampleId id{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j), static_cast<std::uint32_t>(s)};
    return trace_tree<Capacity>(scene, settings, camera_ray(cam, x, y), counts, id);
}

/// Samples per pixel `settings` asks for (k², 1 for a value that is not a legal square).
GPURT_HD GPURT_INLINE int sample_count(const RenderSettings& settings) {
    const int k = sample_grid_side(settings.samples);
    return k < 1 ? 1 : k * k;
}

/// Linear color of pixel column i, row j (row 0 at the top): the mean of its samples,
/// unclamped (SPEC §8.1) — sample 0, plus sample 1, plus … in that order, divided by the
/// count (one sample: itself). Every backend makes these operations in this order (nvcc
/// contracts multiply-adds inside the trace into FMAs, g++ does not): the CPU calls
/// this; the GPU, to keep its kernels at the one-sample register count, adds each sample into
/// the frame's float buffer in the same order instead of a register, dividing after the last
/// (cuda/render.cuh). Rays traced are added to `counts`.
template <int Capacity = k_max_depth + 1>
GPURT_HD GPURT_INLINE Vec3 render_pixel(const SceneView& scene, const Camera& cam, const RenderSettings& settings,
                                        int i, int j, RayCounts& counts) {
    const int n = sample_count(settings);
    Vec3 sum = render_sample<Capacity>(scene, cam, settings, i, j, 0, counts);
    for (int s = 1; s < n; ++s) sum = sum + render_sample<Capacity>(scene, cam, settings, i, j, s, counts);
    return n > 1 ? sum / static_cast<float>(n) : sum;
}

}  // namespace gpurt
