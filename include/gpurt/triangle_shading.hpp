#pragma once
/// \file triangle_shading.hpp
/// What a triangle may carry besides its geometry (SPEC §8.5): per-vertex shading normals
/// (smooth shading) and texture coordinates with the texture they index. A Triangle whose
/// `shading` field is 0 has none (flat, its own color); otherwise it names
/// SceneView::triangle_shading[shading − 1].
#include "gpurt/math.hpp"

#include <cstdint>

namespace gpurt {

/// TriangleShading::flags bits.
constexpr std::uint32_t k_shade_normals = 1u;  ///< na, nb, nc are the vertex normals (unit)
constexpr std::uint32_t k_shade_uv = 2u;       ///< ua/va .. uc/vc are the vertex texture coordinates

/// No texture (TriangleShading::texture).
constexpr std::uint32_t k_no_texture = 0xffffffffu;

struct alignas(16) TriangleShading {
    Vec3 na;
    std::uint32_t flags;  ///< k_shade_normals | k_shade_uv
    Vec3 nb;
    std::uint32_t texture;  ///< index into SceneView::textures, or k_no_texture
    Vec3 nc;
    float pad0;
    float ua, va, ub, vb;
    float uc, vc, pad1, pad2;
};
static_assert(sizeof(TriangleShading) == 80, "TriangleShading crosses to the device as 80 bytes");

/// The shading normal N_s at barycentrics (β, γ) (P = (1−β−γ)A + βB + γC):
/// normalize((1−β−γ)n_A + βn_B + γn_C) (SPEC §8.5).
GPURT_HD GPURT_INLINE Vec3 interpolated_normal(const TriangleShading& s, float beta, float gamma) {
    const float alpha = 1.0f - beta - gamma;
    return glm::normalize(alpha * s.na + beta * s.nb + gamma * s.nc);
}

/// Texture coordinates (u, v) at barycentrics (β, γ).
GPURT_HD GPURT_INLINE void interpolated_uv(const TriangleShading& s, float beta, float gamma, float& u, float& v) {
    const float alpha = 1.0f - beta - gamma;
    u = alpha * s.ua + beta * s.ub + gamma * s.uc;
    v = alpha * s.va + beta * s.vb + gamma * s.vc;
}

}  // namespace gpurt
