#pragma once
/// \file scene.hpp
/// A whole scene on the host: the owning arrays that the readers of io/ fill (or a program
/// builds itself), the limits every reader holds, ε of SPEC §2, and the SceneView over the
/// arrays that the CPU renderer traces and cuda/device_scene.hpp uploads. Needs only the core
/// and <vector>; the BVH is built apart (cpu/bvh_builder.hpp: build_scene_bvh).
#include "gpurt/bvh_arrays.hpp"
#include "gpurt/csg.hpp"
#include "gpurt/render_settings.hpp"
#include "gpurt/scene_view.hpp"

#include <cstddef>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace gpurt {

/// Limits of the scene file reader and the renderer (docs/scene-format.md).
constexpr int k_max_image_side = 16384;
constexpr std::uint32_t k_max_objects = 1u << 24;  ///< spheres + triangles + shapes per file
constexpr std::uint32_t k_max_lights = 1024;       ///< point, area, spot and directional lights together
constexpr std::uint32_t k_max_materials = 1u << 16;
constexpr std::size_t k_max_scene_file_bytes = std::size_t(1) << 30;  ///< 1 GiB

struct Scene {
    Camera camera;            ///< width and height are the image size from <Screen>
    RenderSettings settings;  ///< from <Screen> (depth, and the 1.2 keys); the CLI overrides them
    std::vector<Sphere> spheres;
    std::vector<Triangle> triangles;
    std::vector<Material> materials;
    std::vector<PointLight> lights;
    // Version 1.2 (SPEC §8)
    std::vector<AreaLight> area_lights;             ///< <AreaLight> blocks (each counts as one light)
    std::vector<TriangleShading> triangle_shading;  ///< Triangle::shading − 1 indexes it
    std::vector<Texture> textures;                  ///< TriangleShading::texture indexes it
    std::vector<Vec3> texels;                       ///< linear RGB texels of all textures
    // Version 1.3: primitives of shapes/shape_table.hpp and CSG objects (csg.hpp). shapes and
    // shape_descs run in parallel (the writer writes the descs); add_shape and add_csg fill
    // them and keep top_shapes (unbounded first) and unbounded_shapes up to date.
    std::vector<Shape> shapes;
    std::vector<ShapeDesc> shape_descs;
    std::vector<std::uint32_t> csg_ops;
    std::vector<std::uint32_t> top_shapes;
    std::uint32_t unbounded_shapes = 0;
    std::vector<SpotLight> spot_lights;             ///< <SpotLight> blocks, glTF spot lights
    std::vector<DirectionalLight> directional_lights;  ///< <DirectionalLight>, glTF directional lights
    float epsilon = 0.0f;  ///< 1e-4 × bounding-box diagonal of all primitives (SPEC §2)
    Bvh bvh;               ///< empty unless build_scene_bvh() ran: then traced through it
    /// The files the reader opened besides the scene file itself (meshes, MTL libraries),
    /// as it named them: the program refuses an output that is one of them.
    std::vector<std::string> input_files;

    std::uint32_t object_count() const {
        return static_cast<std::uint32_t>(spheres.size() + triangles.size() + shapes.size());
    }
};

/// Extends [lo, hi] by the world box of every bounded top-level shape and by the point of
/// each plane nearest its frame's origin (for ε of SPEC §2).
inline void extend_by_shapes(const Scene& scene, Vec3& lo, Vec3& hi) {
    for (std::uint32_t i : scene.top_shapes) {
        Aabb b = shape_world_box(scene.shapes.data(), scene.csg_ops.data(), i);
        const Vec3 e = b.extent();
        if (!(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z))) {
            const Shape& s = scene.shapes[i];
            if (s.kind != k_shape_kind_plane) continue;  // a CSG object open to infinity
            const Vec3 p = shape_to_world_point(s, s.param[0].w * Vec3(s.param[0]));
            b = Aabb{p, p};
        }
        lo = min_v(lo, b.lo);
        hi = max_v(hi, b.hi);
    }
}

/// Appends a top-level primitive made from `d`; returns make_shape's complaint (the shape is
/// then not added) or nullptr.
inline const char* add_shape(Scene& scene, const ShapeDesc& d) {
    Shape s;
    if (const char* e = make_shape(d, s)) return e;
    const auto index = static_cast<std::uint32_t>(scene.shapes.size());
    scene.shapes.push_back(s);
    scene.shape_descs.push_back(d);
    const Vec3 e = shape_world_bounds(s).extent();
    const bool unbounded = !(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z));
    if (unbounded) {
        scene.top_shapes.insert(scene.top_shapes.begin() + scene.unbounded_shapes, index);
        ++scene.unbounded_shapes;
    } else {
        scene.top_shapes.push_back(index);
    }
    return nullptr;
}

/// Appends a CSG object: its operands `leaves` (postfix order) and its postfix tree `ops`
/// (CsgOp codes, k_csg_leaf once per leaf). The caller checks the tree (operands closed,
/// k_csg_max_leaves, k_csg_max_depth: csg_tree_error). Returns make_shape's complaint about
/// an operand, or nullptr. Each operand's normal is flipped where it bounds the result from
/// the other side (under an odd number of right-hand sides of differences).
inline const char* add_csg(Scene& scene, const std::vector<ShapeDesc>& leaves, const std::vector<std::uint32_t>& ops) {
    std::vector<Shape> made(leaves.size());
    for (std::size_t i = 0; i < leaves.size(); ++i)
        if (const char* e = make_shape(leaves[i], made[i])) return e;
    // leaf ranges of the operands on the evaluation stack, to flip a right-hand side
    std::vector<std::pair<std::size_t, std::size_t>> stack;
    std::size_t leaf = 0;
    for (std::uint32_t op : ops) {
        if (op == k_csg_leaf) {
            stack.emplace_back(leaf, leaf + 1);
            ++leaf;
            continue;
        }
        const auto b = stack.back();
        stack.pop_back();
        if (op == k_csg_difference)
            for (std::size_t i = b.first; i < b.second; ++i) made[i].flags ^= k_shape_flip;
        stack.back().second = b.second;
    }
    const auto base = static_cast<std::uint32_t>(scene.shapes.size());
    for (std::size_t i = 0; i < made.size(); ++i) {
        made[i].flags |= k_shape_csg_leaf;
        scene.shapes.push_back(made[i]);
        scene.shape_descs.push_back(leaves[i]);
    }
    Shape root{};
    root.kind = k_shape_kind_csg;
    root.first = static_cast<std::uint32_t>(scene.csg_ops.size());
    root.count = static_cast<std::uint32_t>(ops.size());
    root.param[0] = Vec4(static_cast<float>(base), static_cast<float>(leaves.size()), 0.0f, 0.0f);
    root.material = leaves.empty() ? 0 : leaves[0].material;
    scene.csg_ops.insert(scene.csg_ops.end(), ops.begin(), ops.end());
    const auto index = static_cast<std::uint32_t>(scene.shapes.size());
    scene.shapes.push_back(root);
    ShapeDesc rd;
    rd.kind = k_shape_kind_csg;
    scene.shape_descs.push_back(rd);
    const Vec3 e = shape_world_box(scene.shapes.data(), scene.csg_ops.data(), index).extent();
    if (!(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.z))) {
        scene.top_shapes.insert(scene.top_shapes.begin() + scene.unbounded_shapes, index);
        ++scene.unbounded_shapes;
    } else {
        scene.top_shapes.push_back(index);
    }
    return nullptr;
}

/// ε of SPEC §2: 1e-4 × the diagonal of the bounding box of all spheres and triangles
/// (lights and camera excluded); 0 for an empty scene.
inline float scene_epsilon(const std::vector<Sphere>& spheres, const std::vector<Triangle>& triangles) {
    if (spheres.empty() && triangles.empty()) return 0.0f;
    Vec3 lo(infinity_f()), hi(-infinity_f());
    for (const Sphere& s : spheres) {
        lo = min_v(lo, s.center - Vec3(s.radius));
        hi = max_v(hi, s.center + Vec3(s.radius));
    }
    for (const Triangle& t : triangles) {
        lo = min_v(min_v(lo, t.a), min_v(t.b, t.c));
        hi = max_v(max_v(hi, t.a), max_v(t.b, t.c));
    }
    return 1e-4f * glm::length(hi - lo);
}

/// ε of SPEC §2 for a scene with format 1.3 primitives too: their boxes (planes: a point)
/// join the box of the spheres and triangles.
inline float scene_epsilon(const Scene& scene) {
    if (scene.shapes.empty()) return scene_epsilon(scene.spheres, scene.triangles);
    Vec3 lo(infinity_f()), hi(-infinity_f());
    for (const Sphere& s : scene.spheres) {
        lo = min_v(lo, s.center - Vec3(s.radius));
        hi = max_v(hi, s.center + Vec3(s.radius));
    }
    for (const Triangle& t : scene.triangles) {
        lo = min_v(min_v(lo, t.a), min_v(t.b, t.c));
        hi = max_v(max_v(hi, t.a), max_v(t.b, t.c));
    }
    extend_by_shapes(scene, lo, hi);
    if (!(lo.x <= hi.x)) return 0.0f;
    const float e = 1e-4f * glm::length(hi - lo);
    return e > 0.0f ? e : 1e-4f;  // a lone plane: no extent, but rays still need an offset
}

/// View of `scene` over its own arrays; valid while `scene` lives and is not resized.
inline SceneView make_view(const Scene& scene) {
    SceneView v{};
    v.spheres = scene.spheres.data();
    v.triangles = scene.triangles.data();
    v.materials = scene.materials.data();
    v.lights = scene.lights.data();
    v.sphere_count = static_cast<std::uint32_t>(scene.spheres.size());
    v.triangle_count = static_cast<std::uint32_t>(scene.triangles.size());
    v.material_count = static_cast<std::uint32_t>(scene.materials.size());
    v.light_count = static_cast<std::uint32_t>(scene.lights.size());
    v.epsilon = scene.epsilon;
    v.bvh = scene.bvh.view();
    v.area_lights = scene.area_lights.data();
    v.triangle_shading = scene.triangle_shading.data();
    v.textures = scene.textures.data();
    v.texels = scene.texels.data();
    v.area_light_count = static_cast<std::uint32_t>(scene.area_lights.size());
    v.triangle_shading_count = static_cast<std::uint32_t>(scene.triangle_shading.size());
    v.texture_count = static_cast<std::uint32_t>(scene.textures.size());
    v.texel_count = static_cast<std::uint32_t>(scene.texels.size());
    v.shapes = scene.shapes.data();
    v.top_shapes = scene.top_shapes.data();
    v.csg_ops = scene.csg_ops.data();
    v.shape_count = static_cast<std::uint32_t>(scene.shapes.size());
    v.top_shape_count = static_cast<std::uint32_t>(scene.top_shapes.size());
    v.unbounded_shape_count = scene.unbounded_shapes;
    v.csg_op_count = static_cast<std::uint32_t>(scene.csg_ops.size());
    v.spot_lights = scene.spot_lights.data();
    v.directional_lights = scene.directional_lights.data();
    v.spot_light_count = static_cast<std::uint32_t>(scene.spot_lights.size());
    v.directional_light_count = static_cast<std::uint32_t>(scene.directional_lights.size());
    return v;
}

}  // namespace gpurt
