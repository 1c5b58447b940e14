#pragma once
/// \file scene.hpp
/// A whole scene on the host: the owning arrays that the readers of io/ fill (or a program
/// builds itself), the limits every reader holds, ε of SPEC §2, and the SceneView over the
/// arrays that the CPU renderer traces and cuda/device_scene.hpp uploads. Needs only the core
/// and <vector>; the BVH is built apart (cpu/bvh_builder.hpp: build_scene_bvh).
#include "gpurt/bvh_arrays.hpp"
#include "gpurt/render_settings.hpp"
#include "gpurt/scene_view.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gpurt {

/// Limits of the scene file reader and the renderer (docs/scene-format.md).
constexpr int k_max_image_side = 16384;
constexpr std::uint32_t k_max_objects = 1u << 24;  ///< spheres + triangles per file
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
    std::vector<SpotLight> spot_lights;             ///< <SpotLight> blocks, glTF spot lights
    std::vector<DirectionalLight> directional_lights;  ///< <DirectionalLight>, glTF directional lights
    float epsilon = 0.0f;  ///< 1e-4 × bounding-box diagonal of all primitives (SPEC §2)
    Bvh bvh;               ///< empty unless build_scene_bvh() ran: then traced through it
    /// The files the reader opened besides the scene file itself (meshes, MTL libraries),
    /// as it named them: the program refuses an output that is one of them.
    std::vector<std::string> input_files;

    std::uint32_t object_count() const { return static_cast<std::uint32_t>(spheres.size() + triangles.size()); }
};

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
    v.spot_lights = scene.spot_lights.data();
    v.directional_lights = scene.directional_lights.data();
    v.spot_light_count = static_cast<std::uint32_t>(scene.spot_lights.size());
    v.directional_light_count = static_cast<std::uint32_t>(scene.directional_lights.size());
    return v;
}

}  // namespace gpurt
