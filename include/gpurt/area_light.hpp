#pragma once
/// \file area_light.hpp
/// The rectangular area light of SPEC §8.3: a parallelogram corner + [0,1]·edge1 + [0,1]·edge2
/// that shades exactly as n1 × n2 point lights on a grid over it (optionally jittered by the
/// fixed hash of sampling.hpp). Not geometry: no ray hits it.
#include "gpurt/math.hpp"
#include "gpurt/sampling.hpp"

#include <cstdint>

namespace gpurt {

/// Most samples along one edge of an area light (SPEC §8.3: 1..64).
constexpr std::uint32_t k_max_area_light_side = 64;

struct alignas(16) AreaLight {
    Vec3 corner;
    std::uint32_t n1;  ///< samples along edge1, 1..64
    Vec3 edge1;
    std::uint32_t n2;  ///< samples along edge2, 1..64
    Vec3 edge2;
    std::uint32_t jitter;  ///< 0: grid centres; 1: jittered by rnd (SPEC §8.3)
    Vec3 color;            ///< the whole light's color: each of the n1·n2 samples has color / (n1·n2)
    float pad;
};
static_assert(sizeof(AreaLight) == 64, "AreaLight crosses to the device as 64 bytes");

/// Which pixel and sample a ray tree belongs to: the jitter of area lights draws from it
/// (SPEC §8.3: every level of the tree uses the same light points).
struct SampleId {
    std::uint32_t i = 0;  ///< pixel column
    std::uint32_t j = 0;  ///< pixel row
    std::uint32_t s = 0;  ///< sample index within the pixel
};

/// Sample point Q_uv of `light` (SPEC §8.3), u < n1, v < n2, for the ray tree of `id`:
/// corner + ((u + 0.5 + ξu)/n1)·edge1 + ((v + 0.5 + ξv)/n2)·edge2, ξ = 0 without jitter, else
/// ξu = rnd(i, j, s, 2 + 2q) − 0.5, ξv = rnd(i, j, s, 3 + 2q) − 0.5, q = u·n2 + v.
GPURT_HD GPURT_INLINE Vec3 area_light_point(const AreaLight& light, std::uint32_t seed, const SampleId& id,
                                            std::uint32_t u, std::uint32_t v) {
    float xu = 0.0f, xv = 0.0f;
    if (light.jitter != 0) {
        const std::uint32_t q = u * light.n2 + v;
        xu = rnd(seed, id.i, id.j, id.s, 2u + 2u * q) - 0.5f;
        xv = rnd(seed, id.i, id.j, id.s, 3u + 2u * q) - 0.5f;
    }
    const float fu = (static_cast<float>(u) + 0.5f + xu) / static_cast<float>(light.n1);
    const float fv = (static_cast<float>(v) + 0.5f + xv) / static_cast<float>(light.n2);
    return light.corner + fu * light.edge1 + fv * light.edge2;
}

}  // namespace gpurt
