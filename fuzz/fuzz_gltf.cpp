// libFuzzer target: glTF 2.0 models through parse_gltf_file and place_gltf (io/gltf.hpp) and
// tinygltf, which this target compiles from its header (with nlohmann::json's, and without
// tinygltf's stb_image: images go through gpurt's own decoder by the loader hook) so that the
// fuzzer sees and instruments it too; the program links Debian's libtinygltf.so instead.
// The input is a .glb when it starts with the magic "glTF", else a .gltf; it is written to a
// private temporary folder, so a buffer or image URI naming another file finds none.
// tinygltf 2.7 forms &buffer.data[bufferView.byteOffset] of an image's view before it checks the
// view (an address only: gpurt's hook reads nothing there and checks the view itself); with
// _GLIBCXX_ASSERTIONS that subscript aborts inside tinygltf, so this target goes without them.
// AddressSanitizer still sees every read past an allocation.
#undef _GLIBCXX_ASSERTIONS
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include "gpurt/io/gltf.hpp"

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
    std::fprintf(stderr, "fuzz_gltf: invariant broken: %s\n", what);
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
        std::string tmpl = std::string(base) + "/gpurt_fuzz_gltf_XXXXXX";
        if (!::mkdtemp(&tmpl[0])) broken("mkdtemp");
        static char paths[3][256];
        std::snprintf(paths[0], sizeof paths[0], "%s/model.gltf", tmpl.c_str());
        std::snprintf(paths[1], sizeof paths[1], "%s/model.glb", tmpl.c_str());
        std::snprintf(paths[2], sizeof paths[2], "%s", tmpl.c_str());
        std::atexit([] {
            ::unlink(paths[0]);
            ::unlink(paths[1]);
            ::rmdir(paths[2]);
        });
        return tmpl;
    }();
    return dir;
}

bool finite(const gpurt::Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool unit(const gpurt::Vec3& v) { return std::fabs(glm::length(v) - 1.0f) < 1e-3f; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::string path = folder() + (glb ? "/model.glb" : "/model.gltf");
    write_file(path, reinterpret_cast<const char*>(data), size);

    gpurt::GltfLoadOptions opt;
    opt.max_triangles = 1u << 16;  // small, so that the limit itself gets exercised
    opt.transform.rotation_deg = gpurt::Vec3(10.0f, 20.0f, 30.0f);
    try {
        const gpurt::GltfModel m = gpurt::load_gltf(path, opt);
        if (m.triangles.empty()) broken("no triangles but no error");
        if (m.triangles.size() > opt.max_triangles) broken("more triangles than the limit");
        for (const gpurt::Triangle& t : m.triangles) {
            if (!finite(t.a) || !finite(t.b) || !finite(t.c)) broken("non-finite vertex");
            if (!finite(t.color) || t.color.x < 0.0f || t.color.y < 0.0f || t.color.z < 0.0f) broken("color");
            if (t.material != gpurt::k_gltf_no_material && t.material >= m.materials.size()) broken("material index");
            if (t.shading > m.shading.size()) broken("shading index");
        }
        for (const gpurt::TriangleShading& s : m.shading) {
            if ((s.flags & gpurt::k_shade_normals) && !(unit(s.na) && unit(s.nb) && unit(s.nc)))
                broken("shading normal not unit");
            if ((s.flags & gpurt::k_shade_uv) && s.texture >= m.textures.size()) broken("texture index");
        }
        for (const gpurt::Texture& t : m.textures)
            if (static_cast<std::size_t>(t.offset) + std::size_t(t.width) * t.height > m.texels.size())
                broken("texture past the texels");
        for (const gpurt::Material& mat : m.materials) {
            if (!(mat.refraction > 0.0f) || !(mat.transparency >= 0.0f && mat.transparency <= 1.0f) ||
                !(mat.reflection >= 0.0f && mat.reflection <= 1.0f) || !(mat.shininess >= 1.0f) ||
                !finite(mat.absorption) || !finite(mat.emission) ||
                !(mat.emission.x >= 0.0f && mat.emission.y >= 0.0f && mat.emission.z >= 0.0f))
                broken("material out of range");
        }
        if (m.triangle_lights.size() > gpurt::k_max_triangle_lights) broken("too many triangle lights");
        for (const gpurt::AreaLight& l : m.triangle_lights)
            if (l.shape != gpurt::k_area_triangle || !finite(l.corner) || !finite(l.edge1) || !finite(l.edge2) ||
                !finite(l.color) || !(l.color.x > 0.0f || l.color.y > 0.0f || l.color.z > 0.0f))
                broken("triangle light");
        for (const gpurt::PointLight& l : m.point_lights)
            if (!finite(l.position) || !finite(l.color)) broken("point light");
        for (const gpurt::SpotLight& l : m.spot_lights)
            if (!finite(l.position) || !finite(l.color) || !unit(l.direction) || !(l.cos_inner >= l.cos_outer))
                broken("spot light");
        for (const gpurt::DirectionalLight& l : m.directional_lights)
            if (!finite(l.color) || !unit(l.direction)) broken("directional light");
        if (m.camera.set && (!unit(m.camera.dir) || !unit(m.camera.up) || !finite(m.camera.position))) broken("camera");
    } catch (const gpurt::InputError& e) {
        if (std::strlen(e.what()) == 0) broken("empty message");
    } catch (const gpurt::IoError& e) {
        if (std::strlen(e.what()) == 0) broken("empty message");
    }
    return 0;
}
