#pragma once
/// \file refraction.hpp
/// Mirror reflection (§2.3.1) and Snell refraction with total internal reflection (§2.3.2).
#include "gpurt/math.hpp"

namespace gpurt {

/// The facing normal n of SPEC §2: N if N·D < 0, else −N.
GPURT_HD GPURT_INLINE Vec3 facing_normal(const Vec3& geometric_normal, const Vec3& dir) {
    return glm::dot(geometric_normal, dir) < 0.0f ? geometric_normal : -geometric_normal;
}

/// Mirror direction R = D − 2(n·D)n of unit direction D about unit normal n (§2.3.1).
GPURT_HD GPURT_INLINE Vec3 reflect_dir(const Vec3& d, const Vec3& n) { return d - (2.0f * glm::dot(n, d)) * n; }

/// Snell refraction of unit D through a surface with unit facing normal n (n·D ≤ 0),
/// η = n1/n2 (§2.3.2): T = η·D + (η·c − sqrt(1 − η²(1 − c²)))·n, c = −n·D.
/// Returns false on total internal reflection (negative radicand), t_out untouched.
GPURT_HD GPURT_INLINE bool refract_dir(const Vec3& d, const Vec3& n, float eta, Vec3& t_out) {
    const float c = -glm::dot(n, d);
    const float k = 1.0f - eta * eta * (1.0f - c * c);
    if (k < 0.0f) return false;
    t_out = eta * d + (eta * c - sqrt_f(k)) * n;
    return true;
}

}  // namespace gpurt
