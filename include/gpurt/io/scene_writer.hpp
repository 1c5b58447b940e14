#pragma once
/// \file io/scene_writer.hpp
/// Writes a gpurt::Scene as scene file text, so generated scenes (io/scene_generator.hpp,
/// `gpurt bench --write-scene`) can be rendered and looked at: version 1.0 (SPEC §1) when the
/// scene uses nothing of version 1.2, else version 1.2 (SPEC §8) with its keys and blocks.
/// Numbers are printed with 9 significant digits, which read back as the same floats.
/// Host-only.
#include "gpurt/error.hpp"
#include "gpurt/scene.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace gpurt {

namespace detail {

inline std::string scene_float(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
    return buf;
}

inline std::string scene_vec(const Vec3& v) {
    return scene_float(v.x) + ", " + scene_float(v.y) + ", " + scene_float(v.z);
}

inline bool scene_nonzero(const Vec3& v) { return v.x != 0.0f || v.y != 0.0f || v.z != 0.0f; }

/// True when `scene` uses a feature of version 1.2 (SPEC §8) that the text must say.
inline bool scene_needs_v12(const Scene& scene) {
    const RenderSettings& r = scene.settings;
    if (r.samples != 1 || r.jitter || r.seed != 0 || scene_nonzero(r.background) || r.filtered_shadows) return true;
    if (!scene.area_lights.empty() || !scene.spot_lights.empty() || !scene.directional_lights.empty()) return true;
    for (const Material& m : scene.materials)
        if (m.checker_size > 0.0f || m.flags != 0 || scene_nonzero(m.absorption)) return true;
    for (const Triangle& t : scene.triangles)
        if (t.shading != 0) return true;
    return false;
}

/// The keys of a 1.3 primitive block for `d` (its own keys, then the <Mesh> keys that differ
/// from their defaults), and `name: NAME` when `name` is not empty.
inline std::string scene_shape_keys(const ShapeDesc& d, const std::string& name) {
    std::string s;
    if (d.kind == k_shape_kind_ball) {  // a named <Sphere>
        s += "position: " + scene_vec(d.v[0]) + "\nradius: " + scene_float(d.n[0]) + "\n";
    } else {
        const ShapeKindInfo& info = shape_kind_info(d.kind);
        for (int i = 0; i < info.key_count; ++i) {
            const ShapeKeyDef& k = info.keys[i];
            s += std::string(k.name) + ": ";
            switch (k.kind) {
                case ShapeKeyKind::vec3: s += scene_vec(d.v[k.slot]); break;
                case ShapeKeyKind::number: s += scene_float(d.n[k.slot]); break;
                case ShapeKeyKind::on_off: s += (d.on_off >> k.slot) & 1u ? "on" : "off"; break;
            }
            s += "\n";
        }
        if (d.position != Vec3(0.0f)) s += "position: " + scene_vec(d.position) + "\n";
        if (d.scale != Vec3(1.0f)) s += "scale: " + scene_vec(d.scale) + "\n";
        if (d.rotation_deg != Vec3(0.0f)) s += "rotation: " + scene_vec(d.rotation_deg) + "\n";
    }
    s += "color: " + scene_vec(d.color) + "\n";
    s += "material: " + std::to_string(d.material + 1) + "\n";
    if (!name.empty()) s += "name: " + name + "\n";
    return s;
}

/// Blocks of the 1.3 primitives and CSG objects of `scene`; adds the objects it writes to
/// `objects` (a CSG object is its named operands and one <CSG> per operation).
inline std::string scene_shapes_text(const Scene& scene, std::size_t& objects) {
    std::string s;
    for (std::size_t i = 0; i < scene.shapes.size(); ++i) {
        const Shape& sh = scene.shapes[i];
        if (sh.flags & k_shape_csg_leaf) continue;
        if (sh.kind != k_shape_kind_csg) {
            s += std::string(shape_kind_info(sh.kind).tag) + "\n" + scene_shape_keys(scene.shape_descs[i], "") +
                 "<end>\n\n";
            ++objects;
            continue;
        }
        const std::uint32_t base = csg_leaf_base(sh);
        std::vector<std::string> stack;
        std::uint32_t leaf = 0;
        for (std::uint32_t k = 0; k < sh.count; ++k) {
            const std::uint32_t op = scene.csg_ops[sh.first + k];
            const std::string id = "csg" + std::to_string(i) + "_" + std::to_string(k);
            ++objects;
            if (op == k_csg_leaf) {
                const ShapeDesc& d = scene.shape_descs[base + leaf++];
                s += std::string(d.kind == k_shape_kind_ball ? "<Sphere>" : shape_kind_info(d.kind).tag) + "\n" +
                     scene_shape_keys(d, id) + "<end>\n";
                stack.push_back(id);
                continue;
            }
            const std::string b = stack.back();
            stack.pop_back();
            const std::string a = stack.back();
            stack.pop_back();
            s += "<CSG>\noperation: ";
            s += op == k_csg_union ? "union" : op == k_csg_intersection ? "intersection" : "difference";
            s += "\noperands: " + a + ", " + b + "\n";
            if (k + 1 < sh.count) s += "name: " + id + "\n";
            s += "<end>\n";
            stack.push_back(id);
        }
        s += "\n";
    }
    return s;
}

}  // namespace detail

/// Scene file text of `scene`: header, <Camera> (the scene's camera, image size in
/// <Screen>), lights, materials (numbered from 1), spheres, triangles. The BVH and epsilon
/// are not part of the format (the reader recomputes epsilon). Version 1.0 unless the scene
/// uses a 1.2 feature: then version 1.2, with the <Screen> keys that differ from their
/// defaults, <AreaLight> blocks, the material keys that are on, and `normals` of triangles
/// with vertex normals. A triangle with texture coordinates cannot be written (a texture
/// is a <Mesh> key, with the OBJ file's vt): UsageError. Nor can emission or triangle lights
/// (they come from an OBJ's MTL materials, `mtl: on`): UsageError. With format 1.3 primitives,
/// version 1.3: each primitive its own block, each CSG object its operands (named) and operations.
inline std::string scene_to_text(const Scene& scene) {
    using detail::scene_float;
    using detail::scene_vec;
    const bool v13 = !scene.shapes.empty();
    const bool v12 = v13 || detail::scene_needs_v12(scene);
    std::size_t shape_objects = 0;
    const std::string shapes_text = detail::scene_shapes_text(scene, shape_objects);
    for (const Triangle& t : scene.triangles)
        if (t.shading != 0) {
            if (t.shading > scene.triangle_shading.size())
                GPURT_THROW(UsageError, "scene_to_text: a triangle's shading index is out of range");
            if (scene.triangle_shading[t.shading - 1].flags & k_shade_uv)
                GPURT_THROW(UsageError, "scene_to_text: textured triangles cannot be written as a scene file (a "
                                        "texture needs its <Mesh> and OBJ file)");
        }
    for (const AreaLight& a : scene.area_lights)
        if (a.shape != k_area_rectangle)
            GPURT_THROW(UsageError,
                        "scene_to_text: triangle lights cannot be written as a scene file (they are the "
                        "emissive faces of a <Mesh> with mtl: on)");
    for (const Material& m : scene.materials)
        if (emits(m))
            GPURT_THROW(UsageError,
                        "scene_to_text: emitting materials cannot be written as a scene file (emission "
                        "comes from an MTL material's Ke, <Mesh> with mtl: on)");
    std::string s;
    s += v13 ? "scene file version 1.3\n" : v12 ? "scene file version 1.2\n" : "scene file version 1.0\n";
    s += "Number of lights: " +
         std::to_string(scene.lights.size() + scene.area_lights.size() + scene.spot_lights.size() +
                        scene.directional_lights.size()) +
         "\n";
    s += "Number of objects: " + std::to_string(scene.spheres.size() + scene.triangles.size() + shape_objects) + "\n";
    s += "Number of materials: " + std::to_string(scene.materials.size()) + "\n\n";

    const Camera& c = scene.camera;
    s += "<Camera>\n";
    s += "position: " + scene_vec(c.position) + "\n";
    s += "direction: " + scene_vec(c.dir) + "\n";
    s += "up direction: " + scene_vec(c.up) + "\n";
    s += "right direction: " + scene_vec(c.right) + "\n";
    s += "zoom: " + scene_float(c.zoom) + "\n<end>\n\n";

    s += "<Screen>\nwidth: " + std::to_string(c.width) + "\nheight: " + std::to_string(c.height) +
         "\ndepth: " + std::to_string(scene.settings.depth) + "\n";
    const RenderSettings& rs = scene.settings;
    if (rs.samples != 1) s += "samples: " + std::to_string(rs.samples) + "\n";
    if (rs.jitter) s += "jitter: on\n";
    if (rs.seed != 0) s += "seed: " + std::to_string(rs.seed) + "\n";
    if (detail::scene_nonzero(rs.background)) s += "background: " + scene_vec(rs.background) + "\n";
    if (rs.filtered_shadows) s += "shadows: filtered\n";
    s += "<end>\n\n";
    for (const AreaLight& a : scene.area_lights) {
        s += "<AreaLight>\n";
        s += "corner: " + scene_vec(a.corner) + "\n";
        s += "edge1: " + scene_vec(a.edge1) + "\n";
        s += "edge2: " + scene_vec(a.edge2) + "\n";
        s += "color: " + scene_vec(a.color) + "\n";
        s += "samples: " + std::to_string(a.n1) + ", " + std::to_string(a.n2) + "\n";
        if (a.jitter) s += "jitter: on\n";
        s += "<end>\n\n";
    }
    for (const SpotLight& l : scene.spot_lights) {
        const double k = 180.0 / 3.14159265358979323846;
        s += "<SpotLight>\n";
        s += "position: " + scene_vec(l.position) + "\n";
        s += "direction: " + scene_vec(l.direction) + "\n";
        s += "color: " + scene_vec(l.color) + "\n";
        s += "angle: " + scene_float(static_cast<float>(std::acos(std::clamp(l.cos_outer, -1.0f, 1.0f)) * k)) + "\n";
        if (l.cos_inner != l.cos_outer)
            s +=
                "inner angle: " + scene_float(static_cast<float>(std::acos(std::clamp(l.cos_inner, -1.0f, 1.0f)) * k)) +
                "\n";
        s += "<end>\n\n";
    }
    for (const DirectionalLight& l : scene.directional_lights) {
        s += "<DirectionalLight>\n";
        s += "direction: " + scene_vec(l.direction) + "\ncolor: " + scene_vec(l.color) + "\n<end>\n\n";
    }

    if (!scene.lights.empty()) {
        s += "<Light>\n";
        for (std::size_t i = 0; i < scene.lights.size(); ++i) {
            if (i) s += "<next>\n";
            s += "position: " + scene_vec(scene.lights[i].position) + "\n";
            s += "color: " + scene_vec(scene.lights[i].color) + "\n";
        }
        s += "<end>\n\n";
    }
    for (std::size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        s += "<Material>\n";
        s += "shininess: " + scene_float(m.shininess) + "\n";
        s += "specular: " + scene_float(m.specular) + "\n";
        s += "reflection: " + scene_float(m.reflection) + "\n";
        s += "refraction: " + scene_float(m.refraction) + "\n";
        s += "transparency: " + scene_float(m.transparency) + "\n";
        if (m.checker_size > 0.0f)
            s += "checker: " + scene_vec(m.checker) + "\nchecker size: " + scene_float(m.checker_size) + "\n";
        if (m.flags & k_material_fresnel) s += "fresnel: on\n";
        if (detail::scene_nonzero(m.absorption)) s += "absorption: " + scene_vec(m.absorption) + "\n";
        s += "<end>\n";
    }
    if (!scene.materials.empty()) s += "\n";
    if (!scene.spheres.empty()) {
        s += "<Sphere>\n";
        for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
            const Sphere& sp = scene.spheres[i];
            if (i) s += "<next>\n";
            s += "position: " + scene_vec(sp.center) + "\n";
            s += "radius: " + scene_float(sp.radius) + "\n";
            s += "color: " + scene_vec(sp.color) + "\n";
            s += "material: " + std::to_string(sp.material + 1) + "\n";
        }
        s += "<end>\n\n";
    }
    if (!scene.triangles.empty()) {
        s += "<Triangle>\n";
        for (std::size_t i = 0; i < scene.triangles.size(); ++i) {
            const Triangle& t = scene.triangles[i];
            if (i) s += "<next>\n";
            s += "vertices: " + scene_vec(t.a) + "; " + scene_vec(t.b) + "; " + scene_vec(t.c) + "\n";
            s += "color: " + scene_vec(t.color) + "\n";
            s += "material: " + std::to_string(t.material + 1) + "\n";
            if (t.shading != 0) {
                const TriangleShading& sh = scene.triangle_shading[t.shading - 1];
                if (sh.flags & k_shade_normals)
                    s += "normals: " + scene_vec(sh.na) + "; " + scene_vec(sh.nb) + "; " + scene_vec(sh.nc) + "\n";
            }
        }
        s += "<end>\n";
    }
    if (!shapes_text.empty()) s += "\n" + shapes_text;
    return s;
}

/// Writes scene_to_text(scene) to `path`. Throws IoError naming the path and the reason.
inline void write_scene_file(const Scene& scene, const std::string& path) {
    const std::string text = scene_to_text(scene);
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) GPURT_THROW(IoError, "cannot write " + path + ": " + std::strerror(errno));
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const int e = errno;
    if (std::fclose(f) != 0 || !ok) GPURT_THROW(IoError, "cannot write " + path + ": " + std::strerror(e));
}

}  // namespace gpurt
