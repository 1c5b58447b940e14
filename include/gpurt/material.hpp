#pragma once
/// \file material.hpp
/// Surface material of the scene format (SPEC §1, thesis appendix B) and the version 1.2
/// additions: the 3D checker (SPEC §8.4), Fresnel and absorption (SPEC §8.6), and the emission
/// of an OBJ/MTL `Ke` material (docs/rendering.md, "Emission and triangle lights").
#include "gpurt/math.hpp"

#include <cstdint>

namespace gpurt {

/// Material::flags bits.
constexpr std::uint32_t k_material_fresnel = 1u;  ///< Schlick's Fresnel weights (SPEC §8.6)

/// Coefficients of the shading of §2.3 and the ray tree of §5. The first five fields are
/// the thesis's; the rest default to "off", so `Material{shininess, specular, reflection,
/// refraction, transparency}` is a version 1.0 material.
struct alignas(16) Material {
    float shininess;     ///< specular exponent
    float specular;      ///< specular weight k_s
    float reflection;    ///< weight of the mirror branch, [0, 1]
    float refraction;    ///< index of refraction of the object's inside, > 0
    float transparency;  ///< weight of the refracted branch, [0, 1]
    float checker_size = 0.0f;  ///< > 0: the 3D checker of SPEC §8.4 with cells of this size; 0: none
    std::uint32_t flags = 0;  ///< k_material_fresnel
    float pad = 0.0f;
    Vec3 checker{0.0f};  ///< the checker's second color (the object's own color is the first)
    float pad1 = 0.0f;
    Vec3 absorption{0.0f};  ///< σ per unit length, per channel (Beer–Lambert, SPEC §8.6); 0: none
    float pad2 = 0.0f;
    /// Emitted radiance (linear RGB, MTL `Ke`): added to the local color of every hit, lit or
    /// not, so an emitter seen directly (or in a mirror) shows this color; 0: none. The light
    /// it casts on other surfaces comes from the triangle lights made of its faces
    /// (area_light.hpp, k_area_triangle), not from here.
    Vec3 emission{0.0f};
    float pad3 = 0.0f;
};
// 80 bytes, five 16-byte loads: emission is an RGB color, and the three free floats of the
// 64-byte layout (pad, pad1, pad2) lie in three different words; splitting a Vec3 over them
// would make every reader of the struct reassemble it. 80 keeps the 16-byte alignment that
// load_readonly needs.
static_assert(sizeof(Material) == 80, "Material crosses to the device as 80 bytes (five 16-byte loads)");
static_assert(alignof(Material) == 16, "Material is loaded in whole 16-byte words (load.hpp)");

/// True when the material absorbs light inside (any σ > 0).
GPURT_HD GPURT_INLINE bool absorbs(const Material& m) {
    return m.absorption.x > 0.0f || m.absorption.y > 0.0f || m.absorption.z > 0.0f;
}

/// True when the material emits light (any emission > 0).
GPURT_HD GPURT_INLINE bool emits(const Material& m) {
    return m.emission.x > 0.0f || m.emission.y > 0.0f || m.emission.z > 0.0f;
}

/// The color of an object of color `own` and material `m` at world point p (SPEC §8.4): `own`
/// where ⌊px/f⌋ + ⌊py/f⌋ + ⌊pz/f⌋ is even, the checker color where it is odd; `own` without
/// a checker.
GPURT_HD GPURT_INLINE Vec3 checker_color(const Material& m, const Vec3& own, const Vec3& p) {
    if (!(m.checker_size > 0.0f)) return own;
    // The parity of ⌊x/f⌋ as fmod(⌊x/f⌋, 2) ∈ {−1, 0, 1}, kept in floats: exact for any float,
    // and no cast of a value that may be infinite or NaN (x/f overflowing for a tiny f), which
    // host and device would convert differently.
    const float f = m.checker_size;
    const bool odd_x = fmod_f(floor_f(p.x / f), 2.0f) != 0.0f;
    const bool odd_y = fmod_f(floor_f(p.y / f), 2.0f) != 0.0f;
    const bool odd_z = fmod_f(floor_f(p.z / f), 2.0f) != 0.0f;
    return (odd_x != odd_y) == odd_z ? own : m.checker;
}

}  // namespace gpurt
