#pragma once
/// \file aabb.hpp
/// Axis-aligned bounding boxes and the slab test against a ray with precomputed reciprocals.
#include "gpurt/math.hpp"
#include "gpurt/ray.hpp"

namespace gpurt {

struct Aabb {
    Vec3 lo;
    Vec3 hi;

    /// The empty box: lo = +inf, hi = −inf; any union with it is the other box.
    GPURT_HD static Aabb empty() { return Aabb{Vec3(infinity_f()), Vec3(-infinity_f())}; }
    GPURT_HD void extend(const Vec3& p) {
        lo = min_v(lo, p);
        hi = max_v(hi, p);
    }
    GPURT_HD void extend(const Aabb& b) {
        lo = min_v(lo, b.lo);
        hi = max_v(hi, b.hi);
    }
    GPURT_HD Vec3 extent() const { return hi - lo; }
    GPURT_HD Vec3 center() const { return 0.5f * (lo + hi); }
    /// Half the surface area (the SAH only compares ratios); 0 for an empty or flat-less box.
    GPURT_HD float half_area() const {
        const Vec3 e = extent();
        if (!(e.x >= 0.0f && e.y >= 0.0f && e.z >= 0.0f)) return 0.0f;
        return e.x * e.y + e.y * e.z + e.z * e.x;
    }
};

/// Ray constants of the slab test: the origin and 1/dir.
struct RayInv {
    Vec3 origin;
    Vec3 inv_dir;
};

/// Reciprocals of `ray.dir`; a zero component becomes ±1e30 (sign kept), not inf, so that
/// 0 · inv never makes a NaN in the slab test.
GPURT_HD GPURT_INLINE RayInv make_ray_inv(const Ray& ray) {
    constexpr float k_tiny = 1e-30f;
    auto safe_inv = [](float d) {
        const float ad = d < 0.0f ? -d : d;
        return 1.0f / (ad > k_tiny ? d : (d < 0.0f ? -k_tiny : k_tiny));
    };
    return RayInv{ray.origin, Vec3(safe_inv(ray.dir.x), safe_inv(ray.dir.y), safe_inv(ray.dir.z))};
}

/// Slab test (Kay and Kajiya 1986): true when the ray meets box [lo, hi] within
/// [t_min, t_max]; writes the entry distance (clamped to t_min) to t_enter.
/// Each plane distance is (plane − origin) · (1/dir): the subtraction keeps the error
/// relative to the distance itself (the cheaper plane·inv − origin·inv cancels badly when
/// the ray passes close to a box face far from the origin, and leaked rays through shared
/// edges). The exit distance is then scaled up by 1 + 4·2⁻²³, which covers the rounding of
/// both steps, so no primitive lying on a box face is lost (Ize, "Robust BVH Ray
/// Traversal", JCGT 2013): the BVH is as watertight as the triangle test.
GPURT_HD GPURT_INLINE bool intersect_aabb(const RayInv& r, const Vec3& lo, const Vec3& hi, float t_min, float t_max,
                                          float& t_enter) {
    const float tx0 = (lo.x - r.origin.x) * r.inv_dir.x, tx1 = (hi.x - r.origin.x) * r.inv_dir.x;
    const float ty0 = (lo.y - r.origin.y) * r.inv_dir.y, ty1 = (hi.y - r.origin.y) * r.inv_dir.y;
    const float tz0 = (lo.z - r.origin.z) * r.inv_dir.z, tz1 = (hi.z - r.origin.z) * r.inv_dir.z;
    const float t0 = max_f(max_f(min_f(tx0, tx1), min_f(ty0, ty1)), max_f(min_f(tz0, tz1), t_min));
    const float t1 = min_f(min_f(max_f(tx0, tx1), max_f(ty0, ty1)), min_f(max_f(tz0, tz1), t_max));
    t_enter = t0;
    return t0 <= t1 * 1.00000048f;
}

}  // namespace gpurt
