#pragma once
/// \file intersect.hpp
/// Nearest-hit and any-hit queries of a ray against the whole scene, through the BVH or by
/// testing every primitive, and the surface data of a hit.
#include "gpurt/csg.hpp"
#include "gpurt/scene_view.hpp"

namespace gpurt {

/// False when the scene has no format 1.3 shapes. A kernel of a scene without any traces a
/// view whose shape counts are the constant 0 (cuda/render.cuh, kernel_view), so that every
/// branch guarded by this folds away and the shape calls, with the registers they reserve,
/// leave the kernel.
GPURT_HD GPURT_INLINE bool has_shapes(const SceneView& scene) { return scene.shape_count != 0; }

/// Test of ray against a BVH leaf primitive; on a hit with t_min < t < t_max writes t and
/// returns true.
GPURT_HD GPURT_INLINE bool intersect_leaf_prim(const LeafPrim& p, const Ray& ray, const WatertightRay& w, float& t) {
    return p.radius > 0.0f ? intersect_sphere(ray, p.a, p.radius, t) : intersect_triangle(ray, w, p.a, p.b, p.c, t);
}

/// The arrays the shape calls read, passed by value: a call that took the view's address
/// would keep the whole view in memory, its shape counts unknown to the compiler even in a
/// kernel where they are the constant 0 (has_shapes).
struct ShapeArrays {
    const Shape* shapes;
    const std::uint32_t* csg_ops;
    const Material* materials;
};

GPURT_HD GPURT_INLINE ShapeArrays shape_arrays(const SceneView& scene) {
    return ShapeArrays{scene.shapes, scene.csg_ops, scene.materials};
}

/// Nearest hit of top-level shape `index` (a primitive, or a CSG object: its first
/// surface point, csg.hpp) with t_min < t < t_max: its t and the shape index whose surface it
/// is (the operand, for CSG) in prim; prim == k_no_hit on a miss. On the GPU a real call. The
/// ray goes by reference: by value (sm_90, ptxas) it cost the shape-free kernels, where the call
/// is compiled out, 2 registers and 3 % of their speed, and the shape kernels 8 registers and
/// half again the spill loads.
GPURT_HD GPURT_SHAPE_CALL Hit shape_closest(const ShapeArrays scene, std::uint32_t index, const Ray& ray) {
    const Shape s = load_readonly(scene.shapes + index);
    if (s.kind != k_shape_kind_csg) {
        const float t = shape_leaf_hit(s, shape_object_ray(s, ray), ray.t_min, ray.t_max);
        return t < infinity_f() ? Hit{t, index} : no_hit(ray.t_max);
    }
    Hit h = no_hit(ray.t_max);
    csg_walk(scene.shapes, scene.csg_ops, s, ray, [&](float at, std::uint32_t which) {
        h = Hit{at, which};
        return false;
    });
    return h;
}

/// Transparency of shape `index`'s material.
GPURT_HD GPURT_INLINE float shape_transparency(const ShapeArrays& scene, std::uint32_t index) {
    return load_readonly(scene.materials + load_readonly(scene.shapes + index).material).transparency;
}

/// SPEC §8.6's product of transparencies over the crossings of `ray` with top-level shape
/// `index` in (t_min, t_max); for a CSG object, the crossings of its solid's surface.
GPURT_HD GPURT_SHAPE_CALL float shape_transmittance(const ShapeArrays scene, std::uint32_t index, const Ray& ray) {
    const Shape s = load_readonly(scene.shapes + index);
    float through = 1.0f;
    if (s.kind != k_shape_kind_csg) {
        const int n = shape_leaf_crossings(s, ray);
        if (n == 0) return 1.0f;
        const float tau = shape_transparency(scene, index);
        for (int i = 0; i < n; ++i) through *= tau;
        return through;
    }
    csg_walk(scene.shapes, scene.csg_ops, s, ray, [&](float, std::uint32_t which) {
        through *= shape_transparency(scene, which);
        return through > 0.0f;
    });
    return through;
}

/// How many shapes of the kinds shape_kind_deferred names closest_hit keeps for after its walk
/// (a ray that meets more boxes of such shapes walks the tree a second time for them).
constexpr std::uint32_t k_deferred_shapes = 8;

/// Nearest primitive hit with ray.t_min < t < ray.t_max (SPEC §2), or a Hit with
/// prim == k_no_hit and t == ray.t_max. Through the BVH when the scene has one (thesis
/// §7.2), else by testing every primitive (the thesis's brute force, §4.3); both find the
/// same hit up to ties in t.
GPURT_HD GPURT_INLINE Hit closest_hit(const SceneView& scene, const Ray& ray) {
#if !GPURT_DEVICE_CODE
    if (scene.bvh.host != nullptr && scene.bvh.node_count > 0 && !has_shapes(scene))  // the wide tree: no shapes
        return scene.bvh.host->closest(*scene.bvh.host, scene, ray);
#endif
    Ray r = ray;
    Hit best = no_hit(ray.t_max);
    const WatertightRay w = make_watertight_ray(r.dir);
    const std::uint32_t shape_base = scene.sphere_count + scene.triangle_count;
    for (std::uint32_t i = 0; i < scene.unbounded_shape_count; ++i) {  // planes: before the BVH, to cull it
        const Hit h = shape_closest(shape_arrays(scene), scene.top_shapes[i], r);
        if (h.found()) {
            best = Hit{h.t, shape_base + h.prim};
            r.t_max = h.t;
        }
    }
    if (scene.bvh.node_count > 0) {
        // Shapes whose test is a call (shape_kind_deferred: tori, CSG objects) wait in `later`
        // until the walk is done, so that no call sits in its loop (on the GPU the caller saves
        // the walk's state around every call: docs/performance.md, "Primitives, round three").
        // The walk then does not shorten the ray at them; the answer is the same.
        std::uint32_t later[k_deferred_shapes];
        std::uint32_t later_count = 0;  // more than k_deferred_shapes: the rest were not kept
        traverse_bvh(scene.bvh, r, [&](std::uint32_t first, std::uint32_t count, float t_max) {
            r.t_max = t_max;
            for (std::uint32_t i = first; i < first + count; ++i) {
                const LeafPrim p = load_readonly(scene.bvh.leaf_prims + i);
                float t;
                if (p.radius >= 0.0f || !has_shapes(scene)) {
                    if (intersect_leaf_prim(p, r, w, t)) {
                        best = Hit{t, p.prim};
                        r.t_max = t;
                    }
                } else {
                    const std::uint32_t index = p.prim - shape_base;
                    const Shape s = load_readonly(scene.shapes + index);
                    if (shape_kind_deferred(s.kind)) {
                        if (later_count < k_deferred_shapes) later[later_count] = index;
                        ++later_count;
                    } else {
                        t = shape_leaf_hit<false>(s, shape_object_ray(s, r), r.t_min, r.t_max);
                        if (t < infinity_f()) {
                            best = Hit{t, p.prim};
                            r.t_max = t;
                        }
                    }
                }
            }
            return r.t_max;
        });
        if (has_shapes(scene) && later_count > 0) {
            const auto test_shape = [&](std::uint32_t index) {
                const Hit h = shape_closest(shape_arrays(scene), index, r);
                if (h.found()) {
                    best = Hit{h.t, shape_base + h.prim};
                    r.t_max = h.t;
                }
            };
            const std::uint32_t kept = later_count < k_deferred_shapes ? later_count : k_deferred_shapes;
            for (std::uint32_t k = 0; k < kept; ++k) test_shape(later[k]);
            if (later_count > k_deferred_shapes) {  // more than `later` holds: a second walk for them all
                traverse_bvh(scene.bvh, r, [&](std::uint32_t first, std::uint32_t count, float t_max) {
                    r.t_max = t_max;
                    for (std::uint32_t i = first; i < first + count; ++i) {
                        const LeafPrim p = load_readonly(scene.bvh.leaf_prims + i);
                        if (p.radius < 0.0f &&
                            shape_kind_deferred(load_readonly(scene.shapes + (p.prim - shape_base)).kind))
                            test_shape(p.prim - shape_base);
                    }
                    return r.t_max;
                });
            }
        }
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
    for (std::uint32_t i = scene.unbounded_shape_count; i < scene.top_shape_count; ++i) {
        const Hit h = shape_closest(shape_arrays(scene), scene.top_shapes[i], r);
        if (h.found()) {
            best = Hit{h.t, shape_base + h.prim};
            r.t_max = h.t;
        }
    }
    return best;
}

/// True when any primitive lies on the ray with t_min < t < t_max; stops at the first
/// such primitive (shadow rays, §2.3.3).
GPURT_HD GPURT_INLINE bool occluded(const SceneView& scene, const Ray& ray) {
#if !GPURT_DEVICE_CODE
    if (scene.bvh.host != nullptr && scene.bvh.node_count > 0 && !has_shapes(scene))  // the wide tree: no shapes
        return scene.bvh.host->occluded(*scene.bvh.host, scene, ray);
#endif
    const WatertightRay w = make_watertight_ray(ray.dir);
    const std::uint32_t shape_base = scene.sphere_count + scene.triangle_count;
    float t;
    for (std::uint32_t i = 0; i < scene.unbounded_shape_count; ++i)
        if (shape_closest(shape_arrays(scene), scene.top_shapes[i], ray).found()) return true;
    if (scene.bvh.node_count > 0) {
        bool hit = false;
        traverse_bvh(scene.bvh, ray, [&](std::uint32_t first, std::uint32_t count, float t_max) {
            for (std::uint32_t i = first; i < first + count; ++i) {
                const LeafPrim p = load_readonly(scene.bvh.leaf_prims + i);
                if (p.radius >= 0.0f || !has_shapes(scene)
                        ? intersect_leaf_prim(p, ray, w, t)
                        : shape_closest(shape_arrays(scene), p.prim - shape_base, ray).found()) {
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
        if (intersect_sphere(ray, s.center, s.radius, t)) return true;
    }
    for (std::uint32_t i = 0; i < scene.triangle_count; ++i) {
        const Triangle tri = load_readonly(scene.triangles + i);
        if (intersect_triangle(ray, w, tri.a, tri.b, tri.c, t)) return true;
    }
    for (std::uint32_t i = scene.unbounded_shape_count; i < scene.top_shape_count; ++i)
        if (shape_closest(shape_arrays(scene), scene.top_shapes[i], ray).found()) return true;
    return false;
}

/// Transparency of primitive `prim` (Hit::prim numbering): its material's.
GPURT_HD GPURT_INLINE float prim_transparency(const SceneView& scene, std::uint32_t prim) {
    const std::uint32_t shape_base = scene.sphere_count + scene.triangle_count;
    const std::uint32_t m = prim < scene.sphere_count ? load_readonly(scene.spheres + prim).material
                            : prim < shape_base || !has_shapes(scene)
                                ? load_readonly(scene.triangles + (prim - scene.sphere_count)).material
                                : load_readonly(scene.shapes + (prim - shape_base)).material;
    return load_readonly(scene.materials + m).transparency;
}

/// How many times `ray` crosses the surface of the sphere within (t_min, t_max): 0, 1 or 2.
GPURT_HD GPURT_INLINE int sphere_crossings(const Ray& ray, const Vec3& center, float radius) {
    const Vec3 v = center - ray.origin;
    const float t_c = glm::dot(v, ray.dir);
    const Vec3 off = v - t_c * ray.dir;
    const float t_h2 = radius * radius - glm::dot(off, off);
    if (!(t_h2 >= 0.0f)) return 0;
    const float t_h = sqrt_f(t_h2);
    const float t_near = t_c - t_h, t_far = t_c + t_h;
    if (t_h == 0.0f) return t_near > ray.t_min && t_near < ray.t_max ? 1 : 0;  // tangent: one crossing
    return (t_near > ray.t_min && t_near < ray.t_max ? 1 : 0) + (t_far > ray.t_min && t_far < ray.t_max ? 1 : 0);
}

/// The filtered visibility of SPEC §8.6: the product, over every point where `ray` crosses a
/// surface with t_min < t < t_max, of that object's transparency (0 as soon as an opaque
/// object is met: the walk stops there). The ray is not bent. A tangent ray meets a sphere once.
GPURT_HD GPURT_INLINE float transmittance(const SceneView& scene, const Ray& ray) {
#if !GPURT_DEVICE_CODE
    if (scene.bvh.host != nullptr && scene.bvh.node_count > 0 && !has_shapes(scene))  // the wide tree: no shapes
        return scene.bvh.host->transmittance(*scene.bvh.host, scene, ray);
#endif
    const WatertightRay w = make_watertight_ray(ray.dir);
    float through = 1.0f;
    const auto cross_prim = [&](std::uint32_t prim, bool sphere, const Vec3& a, float radius, const Vec3& b,
                                const Vec3& c) {
        int n = 0;
        if (sphere) {
            n = sphere_crossings(ray, a, radius);
        } else {
            float t;
            n = intersect_triangle(ray, w, a, b, c, t) ? 1 : 0;
        }
        if (n == 0) return;
        const float tau = prim_transparency(scene, prim);
        through *= n == 2 ? tau * tau : tau;
    };
    const std::uint32_t shape_base = scene.sphere_count + scene.triangle_count;
    for (std::uint32_t i = 0; i < scene.unbounded_shape_count && through > 0.0f; ++i)
        through *= shape_transmittance(shape_arrays(scene), scene.top_shapes[i], ray);
    if (!(through > 0.0f)) return 0.0f;
    if (scene.bvh.node_count > 0) {
        traverse_bvh(scene.bvh, ray, [&](std::uint32_t first, std::uint32_t count, float t_max) {
            for (std::uint32_t i = first; i < first + count; ++i) {
                const LeafPrim p = load_readonly(scene.bvh.leaf_prims + i);
                if (p.radius >= 0.0f || !has_shapes(scene))
                    cross_prim(p.prim, p.radius > 0.0f, p.a, p.radius, p.b, p.c);
                else through *= shape_transmittance(shape_arrays(scene), p.prim - shape_base, ray);
                if (!(through > 0.0f)) return -1.0f;
            }
            return t_max;
        });
        return through > 0.0f ? through : 0.0f;
    }
    for (std::uint32_t i = 0; i < scene.sphere_count && through > 0.0f; ++i) {
        const Sphere s = load_readonly(scene.spheres + i);
        cross_prim(i, true, s.center, s.radius, s.center, s.center);
    }
    for (std::uint32_t i = 0; i < scene.triangle_count && through > 0.0f; ++i) {
        const Triangle tri = load_readonly(scene.triangles + i);
        cross_prim(scene.sphere_count + i, false, tri.a, 0.0f, tri.b, tri.c);
    }
    for (std::uint32_t i = scene.unbounded_shape_count; i < scene.top_shape_count && through > 0.0f; ++i)
        through *= shape_transmittance(shape_arrays(scene), scene.top_shapes[i], ray);
    return through > 0.0f ? through : 0.0f;
}

/// What shading needs to know about a hit point.
struct SurfacePoint {
    Vec3 position;
    Vec3 normal;          ///< geometric unit normal N (outward for spheres and shapes, (B−A)×(C−A) for triangles)
    Vec3 shading_normal;  ///< N_s of SPEC §8.5 (interpolated vertex normals), else N; not yet facing
    Vec3 color;           ///< the object's color, or its texture's at this point (SPEC §8.5)
    std::uint32_t material;
    bool textured;  ///< color came from a texture (which wins over a checker, SPEC §8.4)
};

/// Surface data at `hit` (which must be found()) of `ray`. A shape's hit is first made as exact
/// as its kind can (shape_leaf_refine: the torus's float root polished in double).
GPURT_HD GPURT_INLINE SurfacePoint surface_at(const SceneView& scene, const Ray& ray, const Hit& hit) {
    SurfacePoint s;
    s.position = point_at(ray, hit.t);
    s.textured = false;
    const std::uint32_t shape_base = scene.sphere_count + scene.triangle_count;
    if (has_shapes(scene) &&
        hit.prim >= shape_base) {  // format 1.3 primitives; for CSG the operand, its normal turned to the result
        const Shape sh = load_readonly(scene.shapes + (hit.prim - shape_base));
        s.position = point_at(ray, shape_leaf_refine(sh, shape_object_ray(sh, ray), hit.t));
        const Vec3 n = shape_normal_to_world(sh, shape_leaf_normal(sh, shape_to_object_point(sh, s.position)));
        s.normal = (sh.flags & k_shape_flip) ? -n : n;
        s.shading_normal = s.normal;
        s.color = sh.color;
        s.material = sh.material;
    } else if (hit.prim < scene.sphere_count) {
        const Sphere sp = load_readonly(scene.spheres + hit.prim);
        s.normal = sphere_normal(sp, s.position);
        s.shading_normal = s.normal;
        s.color = sp.color;
        s.material = sp.material;
    } else {
        const Triangle tri = load_readonly(scene.triangles + (hit.prim - scene.sphere_count));
        s.normal = triangle_normal(tri.a, tri.b, tri.c);
        s.shading_normal = s.normal;
        s.color = tri.color;
        s.material = tri.material;
        if (tri.shading != 0) {  // vertex normals and/or texture coordinates (SPEC §8.5)
            const TriangleShading sh = scene.triangle_shading[tri.shading - 1];
            float beta, gamma;
            triangle_barycentrics(ray, tri.a, tri.b, tri.c, beta, gamma);
            if (sh.flags & k_shade_normals) {
                const Vec3 ns = interpolated_normal(sh, beta, gamma);
                if (glm::dot(ns, ns) > 0.0f) s.shading_normal = ns;  // opposite corner normals: stay flat
            }
            if ((sh.flags & k_shade_uv) && sh.texture != k_no_texture) {
                float u, v;
                interpolated_uv(sh, beta, gamma, u, v);
                s.color = sample_texture(scene.textures[sh.texture], scene.texels, u, v);
                s.textured = true;
            }
        }
    }
    return s;
}

}  // namespace gpurt
