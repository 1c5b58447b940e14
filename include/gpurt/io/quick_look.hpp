#pragma once
/// \file io/quick_look.hpp
/// The scene of `gpurt render model.obj` (or model.glb, model.gltf): a mesh on its own, framed
/// by a default camera, lit by two lights (none when the model brings its own: emissive MTL
/// materials or glTF lights), standing on a slightly reflective floor; the model keeps its MTL
/// or glTF materials. A quick look at a model, with
/// no scene file to write. It uses what scene format 1.2 gives: smooth shading (the model's
/// normals, or normals computed from its faces), 2 × 2 samples a pixel; the program writes it
/// sRGB-encoded (docs/cli.md).
#include "gpurt/io/gltf.hpp"
#include "gpurt/io/obj.hpp"
#include "gpurt/io/texture_file.hpp"
#include "gpurt/scene.hpp"

#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace gpurt {

namespace detail {

/// Frames the quick look around the scene's triangles (the model's): unless `keep_camera`,
/// the camera of quick_look_scene; the floor; unless the scene has lights, the two lights.
inline void frame_quick_look(Scene& scene, int width, int height, bool keep_camera) {
    Aabb box = Aabb::empty();
    for (const Triangle& t : scene.triangles) {
        box.extend(t.a);
        box.extend(t.b);
        box.extend(t.c);
    }
    const Vec3 c = box.center(), h = 0.5f * box.extent();
    const float radius = std::max(glm::length(h), 1e-6f);

    const float deg = 3.14159265358979f / 180.0f;
    const float half_fov = 20.0f * deg;
    Camera& cam = scene.camera;
    cam.width = width;
    cam.height = height;
    if (!keep_camera) {
        // Camera: from the front (+z), 30° to the right and 20° above, far enough that the
        // bounding sphere fits the smaller field of view.
        const float aspect = static_cast<float>(width) / static_cast<float>(height);
        const float fit = radius / std::sin(std::min(half_fov, std::atan(std::tan(half_fov) * aspect)));
        const float elev = 20.0f * deg, azim = 30.0f * deg;
        const Vec3 d =
            glm::normalize(Vec3(-std::sin(azim) * std::cos(elev), -std::sin(elev), -std::cos(azim) * std::cos(elev)));
        const Vec3 right = glm::normalize(glm::cross(d, Vec3(0.0f, 1.0f, 0.0f)));
        const Vec3 up = glm::cross(right, d);
        cam.position = c - 1.05f * fit * d;
        cam.dir = d;
        cam.up = up;
        cam.right = right;
        cam.zoom = 0.5f * static_cast<float>(height) / std::tan(half_fov);
    }
    scene.settings.depth = 2;
    scene.settings.samples = 4;  // 2 × 2, not jittered: the same image every time

    // Floor: a large square just under the box, two triangles facing up.
    const float y = box.lo.y - 1e-3f * radius, s = 20.0f * radius;
    Triangle f0{}, f1{};
    f0.a = Vec3(c.x - s, y, c.z - s);
    f0.b = Vec3(c.x - s, y, c.z + s);
    f0.c = Vec3(c.x + s, y, c.z + s);
    f1.a = f0.a;
    f1.b = f0.c;
    f1.c = Vec3(c.x + s, y, c.z - s);
    f0.color = f1.color = Vec3(0.45f, 0.47f, 0.5f);
    f0.material = f1.material = 1;
    scene.triangles.push_back(f0);
    scene.triangles.push_back(f1);

    // One white light above, to the front right; a fainter fill light to the left — unless
    // the model brings its own light (emissive faces, glTF lights): then it is lit as its
    // author lit it.
    if (scene.lights.empty() && scene.area_lights.empty() && scene.spot_lights.empty() &&
        scene.directional_lights.empty()) {
        scene.lights.push_back(PointLight{c + radius * Vec3(2.0f, 4.0f, 3.0f), Vec3(0.9f)});
        scene.lights.push_back(PointLight{c + radius * Vec3(-3.0f, 2.0f, 2.0f), Vec3(0.3f)});
    }
    scene.epsilon = scene_epsilon(scene.spheres, scene.triangles);
}

}  // namespace detail

/// Builds the quick-look scene around the triangles of OBJ file `path`: 1280×720 (or
/// width × height), depth 2, 2 × 2 samples, smooth shading, vertical field of view 40°,
/// looking at the model's bounding box centre from its front — +z, the side OBJ and glTF
/// models face by convention — in a three-quarter view (30° to the right, 20° above), the
/// whole bounding sphere in view. An OBJ model keeps its MTL materials, whole
/// (docs/scene-format.md, "OBJ/MTL materials"), after the two of the quick look; its emissive
/// faces become triangle lights. A `.gltf` or `.glb` file (io/gltf.hpp) brings its own
/// materials (after the two of the quick look), lights and first perspective camera; the
/// quick look's lights and camera stand in where it has none. Its warnings go to `*warnings`.
/// `control` can cancel the read (Cancelled); errors are load_obj's or load_gltf's.
inline Scene quick_look_scene(const std::string& path, int width = 1280, int height = 720,
                              const ReadControl& control = {}, std::vector<std::string>* warnings = nullptr) {
    Scene scene;
    // 1: the model (plastic), 2: the floor (a dim mirror).
    scene.materials.push_back(Material{40.0f, 0.4f, 0.0f, 1.0f, 0.0f});
    scene.materials.push_back(Material{20.0f, 0.2f, 0.3f, 1.0f, 0.0f});
    const Vec3 model_color(0.75f, 0.72f, 0.68f);
    if (is_gltf_path(path)) {
        GltfLoadOptions opt;
        opt.max_triangles = k_max_objects - 2;
        opt.control = control;
        opt.opened_files = &scene.input_files;
        const GltfModel model = load_gltf(path, opt);
        if (model.light_count() > k_max_lights)
            GPURT_THROW(InputError, path, 0,
                        "the model has " + std::to_string(model.light_count()) + " lights, more than the limit of " +
                            std::to_string(k_max_lights));
        if (scene.materials.size() + model.materials.size() > k_max_materials)
            GPURT_THROW(InputError, path, 0,
                        "the model has more materials than the limit of " + std::to_string(k_max_materials));
        if (scene.texels.size() + model.texels.size() > k_max_scene_texels)
            GPURT_THROW(
                InputError, path, 0,
                "the model's textures have more than " + std::to_string(k_max_scene_texels) + " texels together");
        const auto base = static_cast<std::uint32_t>(scene.materials.size());
        scene.materials.insert(scene.materials.end(), model.materials.begin(), model.materials.end());
        append_gltf_to_scene(scene, model, base, 0, model_color, false);
        if (warnings) warnings->insert(warnings->end(), model.warnings.begin(), model.warnings.end());
        if (model.camera.set) {
            Camera cam{};
            const Vec3 right = glm::normalize(glm::cross(model.camera.dir, model.camera.up));
            cam.position = model.camera.position;
            cam.dir = model.camera.dir;
            cam.up = glm::cross(right, model.camera.dir);
            cam.right = right;
            cam.zoom = 0.5f * static_cast<float>(height) / std::tan(0.5f * model.camera.yfov);
            scene.camera = cam;
        }
        detail::frame_quick_look(scene, width, height, model.camera.set);
        return scene;
    }
    ObjLoadOptions opt;
    opt.material = 0;
    opt.color = model_color;
    opt.max_triangles = k_max_objects - 2;
    opt.control = control;
    opt.opened_files = &scene.input_files;
    opt.smooth = true;
    // The model's MTL materials, whole (docs/scene-format.md, "OBJ/MTL materials"), after
    // the two above; its emissive faces become triangle lights.
    InputFile file(path, detail::obj_spec());
    detail::MtlCache mtl_cache;
    const ObjMesh mesh = parse_obj_file(file, path, opt.max_triangles, control, mtl_cache, &scene.input_files);
    std::map<std::string, std::uint32_t> texture_ids;
    const ObjSceneMaterials mtl = add_mtl_materials(mesh, scene.materials, 2, [&](const ObjMesh::Material& o) {
        const auto found = texture_ids.find(o.texture);
        if (found != texture_ids.end()) return found->second;
        TextureImage t;
        try {
            t = read_texture_file(o.texture, control);
            scene.input_files.push_back(o.texture);
        } catch (const InputError& e) {
            GPURT_THROW(InputError, o.library, static_cast<int>(std::min<unsigned long long>(o.texture_line, 1u << 30)),
                        "cannot load texture of material '" + detail::show_text(o.name) + "': " + e.what());
        } catch (const IoError& e) {
            GPURT_THROW(IoError, o.library + ":" + std::to_string(o.texture_line) +
                                     ": cannot load texture of material '" + detail::show_text(o.name) +
                                     "': " + e.what());
        }
        if (scene.texels.size() + t.texels.size() > k_max_scene_texels)
            GPURT_THROW(InputError, o.library, 0,
                        "the textures of the model have more than " + std::to_string(k_max_scene_texels) +
                            " texels together (the limit)");
        const auto index = static_cast<std::uint32_t>(scene.textures.size());
        scene.textures.push_back(Texture{t.width, t.height, static_cast<std::uint32_t>(scene.texels.size()), 0});
        scene.texels.insert(scene.texels.end(), t.texels.begin(), t.texels.end());
        texture_ids.emplace(o.texture, index);
        return index;
    });
    opt.mtl = &mtl;
    opt.emitters = &scene.area_lights;
    scene.triangles = place_obj_mesh(mesh, opt, path, &scene.triangle_shading, 0);
    detail::frame_quick_look(scene, width, height, false);
    return scene;
}

}  // namespace gpurt
