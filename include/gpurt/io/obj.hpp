#pragma once
/// \file io/obj.hpp
/// Wavefront OBJ meshes (thesis §7.2: "loading a standard 3D format") through tinyobjloader:
/// polygons are fan-triangulated, MTL diffuse colours (Kd) are kept per face where present,
/// and a transform (scale, then rotations about x, y, z in degrees, then translation) puts
/// the mesh into the scene. Host-only; link tinyobjloader::tinyobjloader.
#include "gpurt/error.hpp"
#include "gpurt/triangle.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <tiny_obj_loader.h>

namespace gpurt {

/// Placement of a mesh in the scene: p' = R_z R_y R_x (scale ⊙ p) + position.
struct MeshTransform {
    Vec3 position{0.0f};
    Vec3 scale{1.0f};
    Vec3 rotation_deg{0.0f};  ///< about x, then y, then z, right-handed, degrees

    Vec3 apply(const Vec3& p) const {
        Vec3 q = scale * p;
        const float k = 3.14159265358979f / 180.0f;
        const float cx = std::cos(rotation_deg.x * k), sx = std::sin(rotation_deg.x * k);
        const float cy = std::cos(rotation_deg.y * k), sy = std::sin(rotation_deg.y * k);
        const float cz = std::cos(rotation_deg.z * k), sz = std::sin(rotation_deg.z * k);
        q = Vec3(q.x, cx * q.y - sx * q.z, sx * q.y + cx * q.z);
        q = Vec3(cy * q.x + sy * q.z, q.y, -sy * q.x + cy * q.z);
        q = Vec3(cz * q.x - sz * q.y, sz * q.x + cz * q.y, q.z);
        return q + position;
    }
};

struct ObjLoadOptions {
    std::uint32_t material = 0;   ///< 0-based scene material of every triangle
    Vec3 color{0.8f};             ///< colour of faces without an MTL material (or all, if override)
    bool override_color = false;  ///< ignore MTL colours
    MeshTransform transform;
    std::size_t max_triangles = 1u << 24;
};

/// Loads the triangles of OBJ file `path`. Throws InputError naming the file (and the
/// reason: missing, a directory, unreadable, a parse error, no triangles, too many).
/// Faces with a zero-area triangle are dropped (they can never be hit; SPEC §2).
inline std::vector<Triangle> load_obj(const std::string& path, const ObjLoadOptions& opt = {}) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) GPURT_THROW(InputError, path, 0, std::string("cannot open mesh: ") + std::strerror(errno));
    if (S_ISDIR(st.st_mode)) GPURT_THROW(InputError, path, 0, "cannot open mesh: is a directory");
    if (!S_ISREG(st.st_mode)) GPURT_THROW(InputError, path, 0, "cannot open mesh: not a regular file");

    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    const std::size_t slash = path.find_last_of('/');
    config.mtl_search_path = slash == std::string::npos ? std::string("./") : path.substr(0, slash + 1);
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) {
        std::string why = reader.Error();
        while (!why.empty() && (why.back() == '\n' || why.back() == '\r')) why.pop_back();
        GPURT_THROW(InputError, path, 0, "cannot read mesh: " + (why.empty() ? std::string("parse error") : why));
    }
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    const std::vector<tinyobj::material_t>& materials = reader.GetMaterials();
    const std::size_t vertex_count = attrib.vertices.size() / 3;

    std::vector<Triangle> out;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        const tinyobj::mesh_t& mesh = shape.mesh;
        std::size_t offset = 0;
        for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
            const std::size_t fv = mesh.num_face_vertices[f];
            if (fv == 3) {
                Vec3 v[3];
                bool ok = true;
                for (int k = 0; k < 3; ++k) {
                    const int idx = mesh.indices[offset + k].vertex_index;
                    if (idx < 0 || static_cast<std::size_t>(idx) >= vertex_count) {
                        ok = false;
                        break;
                    }
                    v[k] = opt.transform.apply(Vec3(attrib.vertices[3 * idx], attrib.vertices[3 * idx + 1],
                                                    attrib.vertices[3 * idx + 2]));
                }
                if (!ok) GPURT_THROW(InputError, path, 0, "face " + std::to_string(f + 1) + " of shape '" + shape.name + "' has a vertex index out of range");
                Vec3 color = opt.color;
                const int mat = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
                if (!opt.override_color && mat >= 0 && static_cast<std::size_t>(mat) < materials.size()) {
                    color = Vec3(materials[mat].diffuse[0], materials[mat].diffuse[1], materials[mat].diffuse[2]);
                }
                const float area2 = glm::length(glm::cross(v[1] - v[0], v[2] - v[0]));
                if (area2 > 0.0f && std::isfinite(area2)) {
                    Triangle t{};
                    t.a = v[0];
                    t.b = v[1];
                    t.c = v[2];
                    t.color = color;
                    t.material = opt.material;
                    out.push_back(t);
                    if (out.size() > opt.max_triangles)
                        GPURT_THROW(InputError, path, 0, "mesh has more than " + std::to_string(opt.max_triangles) + " triangles");
                }
            }
            offset += fv;
        }
    }
    if (out.empty()) GPURT_THROW(InputError, path, 0, "mesh has no triangles");
    return out;
}

}  // namespace gpurt
