#pragma once
/// \file area_light.hpp
/// The rectangular area light of SPEC §8.3: a parallelogram corner + [0,1]·edge1 + [0,1]·edge2
/// that shades exactly as n1 × n2 point lights on a grid over it (optionally jittered by the
/// fixed hash of sampling.hpp). Not geometry: no ray hits it.
///
/// The same struct, with shape k_area_triangle, is the light of an emissive triangle of an
/// OBJ/MTL mesh (`Ke`, docs/rendering.md) or a glTF model (`emissiveFactor`): the triangle
/// corner, corner + edge1, corner + edge2, sampled by the same n × n grid folded onto the
/// triangle (triangle_fold), each sample a point
/// light whose color follows the emitter's radiance, area, cosine and distance
/// (triangle_sample_color). The triangle itself is geometry (it is in the mesh); the light is not.
#include "gpurt/math.hpp"
#include "gpurt/sampling.hpp"

#include <cstdint>

namespace gpurt {

/// Most samples along one edge of an area light (SPEC §8.3: 1..64).
constexpr std::uint32_t k_max_area_light_side = 64;

/// AreaLight::shape.
constexpr std::uint32_t k_area_rectangle = 0;  ///< the <AreaLight> of SPEC §8.3
constexpr std::uint32_t k_area_triangle = 1;   ///< an emissive OBJ/MTL triangle (docs/rendering.md)

/// Samples along each edge of the grid of an emissive triangle: 4 × 4 = 16 points a triangle,
/// the centroids of the 16 equal triangles that cutting each edge in 4 makes.
constexpr std::uint32_t k_triangle_light_side = 4;

struct alignas(16) AreaLight {
    Vec3 corner;
    std::uint32_t n1;  ///< samples along edge1, 1..64
    Vec3 edge1;
    std::uint32_t n2;  ///< samples along edge2, 1..64
    Vec3 edge2;
    std::uint32_t jitter;  ///< 0: grid centres; 1: jittered by rnd (SPEC §8.3)
    Vec3 color;            ///< rectangle: the whole light's color (each sample has color / (n1·n2));
                           ///< triangle: the emitted radiance (MTL Ke)
    std::uint32_t shape = 0;  ///< k_area_rectangle (SPEC §8.3) or k_area_triangle
};
static_assert(sizeof(AreaLight) == 64, "AreaLight crosses to the device as 64 bytes");

/// The triangle light of an emissive face a, b, c of radiance `emission` (an MTL `Ke`, a glTF
/// `emissiveFactor`): k_triangle_light_side² fixed samples (docs/rendering.md).
inline AreaLight triangle_light(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& emission) {
    AreaLight light{};
    light.corner = a;
    light.edge1 = b - a;
    light.edge2 = c - a;
    light.n1 = light.n2 = k_triangle_light_side;
    light.jitter = 0;
    light.color = emission;
    light.shape = k_area_triangle;
    return light;
}

/// Which pixel and sample a ray tree belongs to: the jitter of area lights draws from it
/// (SPEC §8.3: every level of the tree uses the same light points).
struct SampleId {
    std::uint32_t i = 0;  ///< pixel column
    std::uint32_t j = 0;  ///< pixel row
    std::uint32_t s = 0;  ///< sample index within the pixel
};

/// The fold that maps the grid of the parallelogram corner + [0,1]·edge1 + [0,1]·edge2 onto its
/// half, the triangle corner, corner + edge1, corner + edge2: a point (fu, fv) with
/// fu + fv > 1 goes to (1 − fu, 1 − fv), its mirror image through the middle of the diagonal.
/// With the grid points ((u + 1/3)/n, (v + 1/3)/n) of area_light_point, the n(n+1)/2 points
/// with u + v < n are the centroids of the upright small triangles of the triangle cut n times
/// along each edge, and the n(n−1)/2 folded ones (u + v ≥ n) are the centroids of the upside-down
/// ones, ((n−1−u) + 2/3)/n: every one of the n² equal small triangles gets one point, and fu + fv
/// stays at least 1/(3n) from 1, so rounding never moves a point across the fold.
GPURT_HD GPURT_INLINE void triangle_fold(float& fu, float& fv) {
    if (fu + fv > 1.0f) {
        fu = 1.0f - fu;
        fv = 1.0f - fv;
    }
}

/// Sample point Q_uv of `light`, u < n1, v < n2, for the ray tree of `id`. A rectangle (SPEC
/// §8.3): corner + ((u + 0.5 + ξu)/n1)·edge1 + ((v + 0.5 + ξv)/n2)·edge2, ξ = 0 without jitter,
/// else ξu = rnd(i, j, s, 2 + 2q) − 0.5, ξv = rnd(i, j, s, 3 + 2q) − 0.5, q = u·n2 + v. A triangle:
/// the same with 1/3 in place of 0.5 (ξ = rnd − 1/3 with jitter: still uniform over the grid
/// cell), then triangle_fold.
GPURT_HD GPURT_INLINE Vec3 area_light_point(const AreaLight& light, std::uint32_t seed, const SampleId& id,
                                            std::uint32_t u, std::uint32_t v) {
    const bool triangle = light.shape == k_area_triangle;
    const float offset = triangle ? 1.0f / 3.0f : 0.5f;
    float xu = 0.0f, xv = 0.0f;
    if (light.jitter != 0) {
        const std::uint32_t q = u * light.n2 + v;
        xu = rnd(seed, id.i, id.j, id.s, 2u + 2u * q) - offset;
        xv = rnd(seed, id.i, id.j, id.s, 3u + 2u * q) - offset;
    }
    float fu = (static_cast<float>(u) + offset + xu) / static_cast<float>(light.n1);
    float fv = (static_cast<float>(v) + offset + xv) / static_cast<float>(light.n2);
    if (triangle) triangle_fold(fu, fv);
    return light.corner + fu * light.edge1 + fv * light.edge2;
}

/// The color of one of the N = n1·n2 point lights of emissive triangle `light` (k_area_triangle)
/// as seen from point `p`: with `q` the sample point, r = |p − q|, n_e the unit normal
/// edge1 × edge2 / |edge1 × edge2| (the front side of an OBJ face, counter-clockwise) and
/// cos θ_e = n_e·(p − q)/r,
///
///     C = Ke · (A / N) · cos θ_e / (π r²)        (0 where cos θ_e ≤ 0: one-sided)
///
/// A = |edge1 × edge2|/2 the triangle's area, Ke = light.color its radiance. Summed over the N
/// samples, C ⊙ C_o · n·L is the irradiance of a Lambertian emitter of radiance Ke times the
/// diffuse reflectance C_o/π: a diffuse surface shows what a physically based renderer's
/// direct light would give it. 0 for a degenerate triangle, or p on the emitter.
GPURT_HD GPURT_INLINE Vec3 triangle_sample_color(const AreaLight& light, const Vec3& p, const Vec3& q) {
    const Vec3 c = glm::cross(light.edge1, light.edge2);
    const float twice_area = glm::length(c);
    const Vec3 d = p - q;
    const float r2 = glm::dot(d, d);
    if (!(twice_area > 0.0f) || !(r2 > 0.0f)) return Vec3(0.0f);
    const float cos_e = glm::dot(c, d) / (twice_area * sqrt_f(r2));
    if (!(cos_e > 0.0f)) return Vec3(0.0f);
    const float n = static_cast<float>(light.n1 * light.n2);
    const float k_inv_pi = 0.318309886183790672f;
    return light.color * (0.5f * twice_area / n * cos_e * k_inv_pi / r2);
}

}  // namespace gpurt
