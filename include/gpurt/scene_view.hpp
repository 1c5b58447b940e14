#pragma once
/// \file scene_view.hpp
/// The scene as the tracer sees it: plain pointers and counts into arrays that live on
/// the host (CPU renderer) or on the device (CUDA renderer). Trivially copyable, so it is
/// passed to kernels by value. Built by scene.hpp's make_view (host) or cuda/device_scene.hpp.
#include "gpurt/area_light.hpp"
#include "gpurt/bvh.hpp"
#include "gpurt/camera.hpp"
#include "gpurt/light.hpp"
#include "gpurt/load.hpp"
#include "gpurt/material.hpp"
#include "gpurt/shape.hpp"
#include "gpurt/sphere.hpp"
#include "gpurt/spot_light.hpp"
#include "gpurt/texture.hpp"
#include "gpurt/triangle.hpp"
#include "gpurt/triangle_shading.hpp"

#include <type_traits>

namespace gpurt {

struct SceneView {
    const Sphere* spheres;
    const Triangle* triangles;
    const Material* materials;
    const PointLight* lights;
    std::uint32_t sphere_count;
    std::uint32_t triangle_count;
    std::uint32_t material_count;
    std::uint32_t light_count;
    float epsilon;  ///< offset of secondary and shadow ray origins (SPEC §2)
    BvhView bvh;    ///< over all primitives (spheres, then triangles); node_count 0: brute force
    // Version 1.2 (SPEC §8); all counts 0 in an older scene.
    const AreaLight* area_lights;             ///< SPEC §8.3
    const TriangleShading* triangle_shading;  ///< Triangle::shading − 1 indexes it (SPEC §8.5)
    const Texture* textures;                  ///< TriangleShading::texture indexes it
    const Vec3* texels;                       ///< linear RGB of every texture (Texture::offset)
    std::uint32_t area_light_count;
    std::uint32_t triangle_shading_count;
    std::uint32_t texture_count;
    std::uint32_t texel_count;
    // Version 1.3 (docs/scene-format.md); all counts 0 in an older scene. Hit::prim of shape
    // j is sphere_count + triangle_count + j.
    const Shape* shapes;              ///< primitives beyond spheres and triangles, CSG objects and their operands
    const std::uint32_t* top_shapes;  ///< the shapes traced on their own: unbounded ones (planes) first
    const std::uint32_t* csg_ops;     ///< postfix CSG trees (csg.hpp)
    std::uint32_t shape_count;
    std::uint32_t top_shape_count;
    std::uint32_t unbounded_shape_count;  ///< top_shapes[0 .. this) lie outside the BVH, tested first
    std::uint32_t csg_op_count;
    // Spot and directional lights (spot_light.hpp; scene format 1.2, glTF); counts 0 without.
    const SpotLight* spot_lights;
    const DirectionalLight* directional_lights;
    std::uint32_t spot_light_count;
    std::uint32_t directional_light_count;
};
static_assert(std::is_trivially_copyable<SceneView>::value, "SceneView is passed by value to kernels");

/// `scene` with its shape counts the constant 0: a kernel for a scene without format 1.3 shapes
/// traces this view, so that (everything inlined) the shape branches fold away (intersect.hpp,
/// has_shapes) and take the registers of the shape calls with them.
GPURT_HD GPURT_INLINE SceneView without_shapes(const SceneView& scene) {
    SceneView v = scene;
    v.shape_count = 0;
    v.top_shape_count = 0;
    v.unbounded_shape_count = 0;
    v.csg_op_count = 0;
    return v;
}

/// Box of sphere-or-triangle `i` of `scene` (the spheres, then the triangles: Hit::prim order),
/// as every BVH builder takes it (cpu/bvh_builder.hpp, ploc.hpp on both sides).
GPURT_HD GPURT_INLINE Aabb sphere_triangle_box(const SceneView& scene, std::uint32_t i) {
    if (i < scene.sphere_count) {
        const Sphere s = load_readonly(scene.spheres + i);
        return Aabb{s.center - Vec3(s.radius), s.center + Vec3(s.radius)};
    }
    const Triangle& t = scene.triangles[i - scene.sphere_count];
    return Aabb{min_v(min_v(t.a, t.b), t.c), max_v(max_v(t.a, t.b), t.c)};
}

/// The BVH leaf record (bvh.hpp) of sphere-or-triangle `p`, padding zeroed: the arrays are
/// compared and uploaded byte for byte.
GPURT_HD GPURT_INLINE LeafPrim sphere_triangle_leaf(const SceneView& scene, std::uint32_t p) {
    LeafPrim lp{};
    lp.prim = p;
    if (p < scene.sphere_count) {
        lp.a = scene.spheres[p].center;
        lp.radius = scene.spheres[p].radius;
    } else {
        const Triangle& t = scene.triangles[p - scene.sphere_count];
        lp.a = t.a;
        lp.b = t.b;
        lp.c = t.c;
    }
    return lp;
}

}  // namespace gpurt
