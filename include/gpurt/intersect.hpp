#pragma once
/// \file intersect.hpp
/// Nearest-hit and any-hit queries of a ray against the whole scene, by testing every
/// primitive (the thesis's brute force, §4.3), and the surface data of a hit.
#include "gpurt/scene_view.hpp"

namespace gpurt {

/// Nearest primitive hit with ray.t_min < t < ray.t_max (SPEC §2), or a Hit with
/// prim == k_no_hit and t == ray.t_max. Ties in t go to the lower primitive index.
GPURT_HD GPURT_INLINE Hit closest_hit(const SceneView& scene, const Ray& ray) {
    Ray r = ray;
    Hit best = no_hit(ray.t_max);
    for (std::uint32_t i = 0; i < scene.sphere_count; ++i) {
        float t;
        if (intersect_sphere(r, scene.spheres[i].center, scene.spheres[i].radius, t)) {
            best = Hit{t, i};
            r.t_max = t;
        }
    }
    const WatertightRay w = make_watertight_ray(r.dir);
    for (std::uint32_t i = 0; i < scene.triangle_count; ++i) {
        const Triangle& tri = scene.triangles[i];
        float t;
        if (intersect_triangle(r, w, tri.a, tri.b, tri.c, t)) {
            best = Hit{t, scene.sphere_count + i};
            r.t_max = t;
        }
    }
    return best;
}

/// True when any primitive lies on the ray with t_min < t < t_max; stops at the first
/// such primitive (shadow rays, §2.3.3).
GPURT_HD GPURT_INLINE bool occluded(const SceneView& scene, const Ray& ray) {
    for (std::uint32_t i = 0; i < scene.sphere_count; ++i) {
        float t;
        if (intersect_sphere(ray, scene.spheres[i].center, scene.spheres[i].radius, t)) return true;
    }
    const WatertightRay w = make_watertight_ray(ray.dir);
    for (std::uint32_t i = 0; i < scene.triangle_count; ++i) {
        const Triangle& tri = scene.triangles[i];
        float t;
        if (intersect_triangle(ray, w, tri.a, tri.b, tri.c, t)) return true;
    }
    return false;
}

/// What shading needs to know about a hit point.
struct SurfacePoint {
    Vec3 position;
    Vec3 normal;  ///< geometric unit normal N (outward for spheres, (B−A)×(C−A) for triangles)
    Vec3 color;
    std::uint32_t material;
};

/// Surface data at `hit` (which must be found()) of `ray`.
GPURT_HD GPURT_INLINE SurfacePoint surface_at(const SceneView& scene, const Ray& ray, const Hit& hit) {
    SurfacePoint s;
    s.position = point_at(ray, hit.t);
    if (hit.prim < scene.sphere_count) {
        const Sphere& sp = scene.spheres[hit.prim];
        s.normal = sphere_normal(sp, s.position);
        s.color = sp.color;
        s.material = sp.material;
    } else {
        const Triangle& tri = scene.triangles[hit.prim - scene.sphere_count];
        s.normal = triangle_normal(tri.a, tri.b, tri.c);
        s.color = tri.color;
        s.material = tri.material;
    }
    return s;
}

}  // namespace gpurt
