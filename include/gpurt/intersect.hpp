#pragma once
/// \file intersect.hpp
/// Nearest-hit and any-hit queries of a ray against the whole scene, through the BVH or by
/// testing every primitive, and the surface data of a hit.
#include "gpurt/scene_view.hpp"

namespace gpurt {

/// Test of ray against a BVH leaf primitive; on a hit with t_min < t < t_max writes t and
/// returns true.
GPURT_HD GPURT_INLINE bool intersect_leaf_prim(const LeafPrim& p, const Ray& ray, const WatertightRay& w, float& t) {
    return p.radius > 0.0f ? intersect_sphere(ray, p.a, p.radius, t) : intersect_triangle(ray, w, p.a, p.b, p.c, t);
}

/// Nearest primitive hit with ray.t_min < t < ray.t_max (SPEC §2), or a Hit with
/// prim == k_no_hit and t == ray.t_max. Through the BVH when the scene has one (thesis
/// §7.2), else by testing every primitive (the thesis's brute force, §4.3); both find the
/// same hit up to ties in t.
GPURT_HD GPURT_INLINE Hit closest_hit(const SceneView& scene, const Ray& ray) {
    Ray r = ray;
    Hit best = no_hit(ray.t_max);
    const WatertightRay w = make_watertight_ray(r.dir);
    if (scene.bvh.node_count > 0) {
        traverse_bvh(scene.bvh, ray, [&](std::uint32_t first, std::uint32_t count, float t_max) {
            r.t_max = t_max;
            for (std::uint32_t i = first; i < first + count; ++i) {
                const LeafPrim p = load_readonly(scene.bvh.leaf_prims + i);
                float t;
                if (intersect_leaf_prim(p, r, w, t)) {
                    best = Hit{t, p.prim};
                    r.t_max = t;
                }
            }
            return r.t_max;
        });
        return best;
    }
    for (std::uint32_t i = 0; i < scene.sphere_count; ++i) {
        const Sphere s = load_readonly(scene.spheres + i);
        float t;
        if (intersect_sphere(r, s.center, s.radius, t)) {
            best = Hit{t, i};
            r.t_max = t;
        }
    }
    for (std::uint32_t i = 0; i < scene.triangle_count; ++i) {
        const Triangle tri = load_readonly(scene.triangles + i);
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
    const WatertightRay w = make_watertight_ray(ray.dir);
    if (scene.bvh.node_count > 0) {
        bool hit = false;
        traverse_bvh(scene.bvh, ray, [&](std::uint32_t first, std::uint32_t count, float t_max) {
            for (std::uint32_t i = first; i < first + count; ++i) {
                float t;
                if (intersect_leaf_prim(load_readonly(scene.bvh.leaf_prims + i), ray, w, t)) {
                    hit = true;
                    return -1.0f;
                }
            }
            return t_max;
        });
        return hit;
    }
    for (std::uint32_t i = 0; i < scene.sphere_count; ++i) {
        const Sphere s = load_readonly(scene.spheres + i);
        float t;
        if (intersect_sphere(ray, s.center, s.radius, t)) return true;
    }
    for (std::uint32_t i = 0; i < scene.triangle_count; ++i) {
        const Triangle tri = load_readonly(scene.triangles + i);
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
        const Sphere sp = load_readonly(scene.spheres + hit.prim);
        s.normal = sphere_normal(sp, s.position);
        s.color = sp.color;
        s.material = sp.material;
    } else {
        const Triangle tri = load_readonly(scene.triangles + (hit.prim - scene.sphere_count));
        s.normal = triangle_normal(tri.a, tri.b, tri.c);
        s.color = tri.color;
        s.material = tri.material;
    }
    return s;
}

}  // namespace gpurt
