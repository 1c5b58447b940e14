// libFuzzer target: MTL material libraries through load_obj's material reader (io/obj.hpp:
// the pre-scan that checks the values of the keys gpurt reads and makes every other line a
// comment, then tinyobjloader's LoadMtl, compiled here from its header so that it is
// instrumented too), and through the whole-material path of `mtl: on` (add_mtl_materials,
// place_obj_mesh with triangle lights; textures are not opened). The input is written as m.mtl
// beside a fixed two-triangle OBJ that names it and uses materials "a" and "b". Dictionary:
// fuzz/mtl.dict. Invariants: either an InputError/IoError with a message, or both triangles
// with finite, non-negative colours, every material in range (specular, transparency and
// reflection in [0, 1], shininess >= 0, refraction > 0, absorption and emission finite and
// >= 0, all finite), and one triangle light per emissive face.
#define TINYOBJLOADER_IMPLEMENTATION
#include "gpurt/io/obj.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <unistd.h>

namespace {

[[noreturn]] void broken(const char* what) {
    std::fprintf(stderr, "fuzz_mtl: invariant broken: %s\n", what);
    std::abort();
}

void write_file(const std::string& path, const char* data, std::size_t size) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
    if (fd < 0) broken("cannot create the temporary file");
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = ::write(fd, data + done, size - done);
        if (n <= 0) broken("cannot write the temporary file");
        done += static_cast<std::size_t>(n);
    }
    ::close(fd);
}

const std::string& folder() {
    static const std::string dir = [] {
        const char* base = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        std::string tmpl = std::string(base) + "/gpurt_fuzz_mtl_XXXXXX";
        if (!::mkdtemp(&tmpl[0])) broken("mkdtemp");
        static char paths[3][256];
        std::snprintf(paths[0], sizeof paths[0], "%s/mesh.obj", tmpl.c_str());
        std::snprintf(paths[1], sizeof paths[1], "%s/m.mtl", tmpl.c_str());
        std::snprintf(paths[2], sizeof paths[2], "%s", tmpl.c_str());
        std::atexit([] {
            ::unlink(paths[0]);
            ::unlink(paths[1]);
            ::rmdir(paths[2]);
        });
        const std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\nusemtl b\nf 1 3 2\n";
        write_file(tmpl + "/mesh.obj", obj.data(), obj.size());
        return tmpl;
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string obj_path = folder() + "/mesh.obj";
    write_file(folder() + "/m.mtl", reinterpret_cast<const char*>(data), size);
    try {
        const std::vector<gpurt::Triangle> tris = gpurt::load_obj(obj_path);
        if (tris.size() != 2) broken("not the two triangles of the OBJ");
        for (const gpurt::Triangle& t : tris) {
            const gpurt::Vec3& c = t.color;
            if (!(std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z))) broken("non-finite colour");
            if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) broken("negative colour");
        }
        // The whole materials (`mtl: on`), from a parse of their own.
        gpurt::InputFile file(obj_path, gpurt::detail::obj_spec());
        gpurt::detail::MtlCache cache;
        const gpurt::ObjMesh mesh = gpurt::parse_obj_file(file, obj_path, 16, {}, cache);
        std::vector<gpurt::Material> materials;
        const gpurt::ObjSceneMaterials mtl = gpurt::add_mtl_materials(
            mesh, materials, 0, [](const gpurt::ObjMesh::Material&) { return gpurt::k_no_texture; });
        const auto ok3 = [](const gpurt::Vec3& v) {
            return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && v.x >= 0.0f && v.y >= 0.0f &&
                   v.z >= 0.0f;
        };
        std::size_t emissive = 0;
        for (const gpurt::Material& m : materials) {
            if (!(m.specular >= 0.0f && m.specular <= 1.0f)) broken("specular out of [0, 1]");
            if (!(m.transparency >= 0.0f && m.transparency <= 1.0f)) broken("transparency out of [0, 1]");
            if (!(m.reflection >= 0.0f && m.reflection <= 1.0f)) broken("reflection out of [0, 1]");
            if (!(m.shininess >= 0.0f && std::isfinite(m.shininess))) broken("bad shininess");
            if (!(m.refraction > 0.0f && std::isfinite(m.refraction))) broken("bad refraction");
            if (!ok3(m.absorption)) broken("bad absorption");
            if (!ok3(m.emission)) broken("bad emission");
        }
        for (const gpurt::ObjMesh::Face& f : mesh.faces)
            if (f.material >= 0 && gpurt::emits(materials.at(static_cast<std::size_t>(f.material)))) ++emissive;
        gpurt::ObjLoadOptions opt;
        opt.mtl = &mtl;
        std::vector<gpurt::AreaLight> lights;
        opt.emitters = &lights;
        const std::vector<gpurt::Triangle> placed = gpurt::place_obj_mesh(mesh, opt, obj_path);
        if (placed.size() != 2) broken("not the two triangles of the OBJ (mtl: on)");
        if (lights.size() != emissive) broken("not one triangle light per emissive face");
        for (const gpurt::AreaLight& l : lights)
            if (l.shape != gpurt::k_area_triangle || !ok3(l.color)) broken("bad triangle light");
    } catch (const gpurt::InputError& e) {
        if (std::strlen(e.what()) == 0) broken("empty message");
    } catch (const gpurt::IoError& e) {
        if (std::strlen(e.what()) == 0) broken("empty message");
    }
    return 0;
}
