// libFuzzer target: the scene file reader (parse_scene_text, versions 1.0, 1.1 and 1.2).
// Run with -dict=fuzz/scene.dict (the tags, keys and words of every version).
// Any input must either parse into a scene that keeps the reader's documented invariants
// or throw gpurt::InputError; anything else (a crash, a sanitizer report, another
// exception, a broken invariant) is a finding. docs/robustness.md says how to run it.
// tinyobjloader is compiled here from its header (instrumented), for the <Mesh> path.
#define TINYOBJLOADER_IMPLEMENTATION
// tinygltf too (a <Mesh> may name a glTF file), as fuzz_gltf.cpp compiles it.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include "gpurt/io/scene_file.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#ifndef GPURT_FUZZ_MESH_DIR
#error "GPURT_FUZZ_MESH_DIR must name fuzz/meshes"
#endif

namespace {

[[noreturn]] void broken(const char* what) {
    std::fprintf(stderr, "fuzz_scene: invariant broken: %s\n", what);
    std::abort();
}

bool finite3(const gpurt::Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void check(const gpurt::Scene& s) {
    using namespace gpurt;
    if (s.camera.width < 1 || s.camera.width > k_max_image_side) broken("width");
    if (s.camera.height < 1 || s.camera.height > k_max_image_side) broken("height");
    if (s.settings.depth < 0 || s.settings.depth > k_max_depth) broken("depth");
    if (s.lights.size() + s.area_lights.size() + s.spot_lights.size() + s.directional_lights.size() > k_max_lights)
        broken("light count");
    if (sample_grid_side(s.settings.samples) == 0) broken("samples");
    if (!finite3(s.settings.background) || s.settings.background.x < 0.0f || s.settings.background.y < 0.0f ||
        s.settings.background.z < 0.0f)
        broken("background");
    for (const AreaLight& a : s.area_lights) {
        if (a.n1 < 1 || a.n1 > k_max_area_light_side || a.n2 < 1 || a.n2 > k_max_area_light_side) broken("area samples");
        if (!finite3(a.corner) || !finite3(a.edge1) || !finite3(a.edge2) || !finite3(a.color)) broken("area light");
        if (a.shape != k_area_rectangle && a.shape != k_area_triangle) broken("area light shape");
    }
    for (const Material& m : s.materials)
        if (m.checker_size < 0.0f || !finite3(m.absorption) || !finite3(m.checker) || !finite3(m.emission))
            broken("material");
    std::size_t texels = 0;
    for (const Texture& t : s.textures) {
        if (t.width < 1 || t.width > k_max_texture_side || t.height < 1 || t.height > k_max_texture_side)
            broken("texture size");
        if (t.offset != texels) broken("texture offset");
        texels += std::size_t(t.width) * t.height;
    }
    if (texels != s.texels.size()) broken("texel count");
    for (const TriangleShading& sh : s.triangle_shading) {
        if (sh.flags == 0 || (sh.flags & ~(k_shade_normals | k_shade_uv)) != 0) broken("shading flags");
        if ((sh.flags & k_shade_uv) ? sh.texture >= s.textures.size() : sh.texture != k_no_texture)
            broken("shading texture");
        if ((sh.flags & k_shade_normals) && !(finite3(sh.na) && finite3(sh.nb) && finite3(sh.nc))) broken("normals");
    }
    if (s.materials.size() > k_max_materials) broken("material count");
    if (s.spheres.size() + s.triangles.size() > k_max_objects) broken("object count");
    if (!(s.camera.zoom > 0.0f) || !finite3(s.camera.position) || !finite3(s.camera.dir)) broken("camera");
    if (!std::isfinite(s.epsilon) || s.epsilon < 0.0f) broken("epsilon");
    for (const Sphere& sp : s.spheres) {
        if (sp.material >= s.materials.size()) broken("sphere material index");
        if (!(sp.radius > 0.0f) || !finite3(sp.center)) broken("sphere");
    }
    for (const Triangle& t : s.triangles) {
        if (t.material >= s.materials.size()) broken("triangle material index");
        if (!finite3(t.a) || !finite3(t.b) || !finite3(t.c)) broken("triangle vertex");
        if (t.shading > s.triangle_shading.size()) broken("triangle shading index");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Mesh paths with a '/' could name any file on this machine (a device, /proc): the
    // harness keeps <Mesh> inside fuzz/meshes. The file cases are tested in tests/robustness.
    if (std::memchr(data, '/', size) != nullptr) return -1;
    const std::string text(reinterpret_cast<const char*>(data), size);
    std::vector<std::string> warnings;
    try {
        const gpurt::Scene s = gpurt::parse_scene_text(text, GPURT_FUZZ_MESH_DIR "/scene.txt", &warnings);
        check(s);
    } catch (const gpurt::InputError& e) {
        if (std::strlen(e.what()) == 0) broken("empty message");
    } catch (const gpurt::IoError& e) {
        // A file the OS refuses (a mesh or MTL that is missing or unreadable): docs/cli.md's rule.
        if (std::strlen(e.what()) == 0) broken("empty message");
    }
    return 0;
}
