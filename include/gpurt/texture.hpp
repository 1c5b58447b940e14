#pragma once
/// \file texture.hpp
/// Image textures of SPEC §8.5 as the tracer sees them: each a W × H block of linear RGB texels
/// (decoded from sRGB once, when the image is read), row 0 at the top, sampled bilinearly with
/// wrap-around. The texels of all textures share one array (SceneView::texels).
#include "gpurt/math.hpp"

#include <cstdint>

namespace gpurt {

/// One texture: texels[offset .. offset + width·height), row-major, row 0 at the top.
struct Texture {
    std::uint32_t width;
    std::uint32_t height;
    std::uint32_t offset;
    std::uint32_t pad;
};
static_assert(sizeof(Texture) == 16, "Texture crosses to the device as 16 bytes");

/// Largest texture side a reader accepts.
constexpr std::uint32_t k_max_texture_side = 16384;

/// Non-negative remainder of a modulo n (n > 0).
GPURT_HD GPURT_INLINE std::uint32_t wrap_index(long long a, std::uint32_t n) {
    long long r = a % static_cast<long long>(n);
    if (r < 0) r += n;
    return static_cast<std::uint32_t>(r);
}

/// Bilinear lookup of texture `t` at texture coordinates (u, v) (SPEC §8.5): x = u·W − 0.5,
/// y = (1 − v)·H − 0.5, the four texels ⌊x⌋, ⌊x⌋+1 × ⌊y⌋, ⌊y⌋+1 modulo W and H (the image
/// repeats), weighted by the fractions of x and y. Texels are linear already.
GPURT_HD GPURT_INLINE Vec3 sample_texture(const Texture& t, const Vec3* texels, float u, float v) {
    if (t.width == 0 || t.height == 0) return Vec3(0.0f);
    // The image repeats, so whole periods of u and v are dropped first: the same texels and
    // weights, and a coordinate like 1e30 keeps its fraction instead of overflowing u·W.
    u -= floor_f(u);
    v -= floor_f(v);
    const float x = u * static_cast<float>(t.width) - 0.5f;
    const float y = (1.0f - v) * static_cast<float>(t.height) - 0.5f;
    const float x0f = floor_f(x), y0f = floor_f(y);
    const float fx = x - x0f, fy = y - y0f;
    // Coordinates far outside [0, 1] (|u·W| ≥ 2^62) are folded first so the cast is defined.
    const float lim = 4.0e18f;
    const long long x0 = static_cast<long long>(clamp_f(x0f, -lim, lim));
    const long long y0 = static_cast<long long>(clamp_f(y0f, -lim, lim));
    const std::uint32_t xa = wrap_index(x0, t.width), xb = wrap_index(x0 + 1, t.width);
    const std::uint32_t ya = wrap_index(y0, t.height), yb = wrap_index(y0 + 1, t.height);
    const Vec3* img = texels + t.offset;
    const Vec3 c00 = img[ya * t.width + xa], c10 = img[ya * t.width + xb];
    const Vec3 c01 = img[yb * t.width + xa], c11 = img[yb * t.width + xb];
    const Vec3 top = (1.0f - fx) * c00 + fx * c10;
    const Vec3 bottom = (1.0f - fx) * c01 + fx * c11;
    return (1.0f - fy) * top + fy * bottom;
}

}  // namespace gpurt
