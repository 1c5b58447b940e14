#pragma once
/// \file ray.hpp
/// A ray O + tD over the open interval (t_min, t_max) (thesis §2.2.1), and the hit record.
#include "gpurt/math.hpp"

namespace gpurt {

/// 32 bytes, the layout of the shared "mesh-rays" workload: origin, t_min, direction, t_max.
/// `dir` is unit length for every ray the renderer makes; intersection routines
/// return t in units of |dir| either way.
struct alignas(16) Ray {
    Vec3 origin;
    float t_min;
    Vec3 dir;
    float t_max;
};
static_assert(sizeof(Ray) == 32 && alignof(Ray) == 16, "Ray crosses to the device as two 16-byte words");

/// Primitive index meaning "no hit".
constexpr std::uint32_t k_no_hit = 0xFFFFFFFFu;

/// The nearest hit found so far. `prim` indexes the scene's primitives: spheres first
/// (0 .. sphere_count-1), then triangles; k_no_hit when nothing was hit.
struct Hit {
    float t;
    std::uint32_t prim;
    GPURT_HD bool found() const { return prim != k_no_hit; }
};
static_assert(sizeof(Hit) == 8, "Hit is 8 bytes");

GPURT_HD GPURT_INLINE Hit no_hit(float t_max) { return Hit{t_max, k_no_hit}; }

GPURT_HD GPURT_INLINE Vec3 point_at(const Ray& r, float t) { return r.origin + t * r.dir; }

}  // namespace gpurt
