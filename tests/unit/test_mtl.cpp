// OBJ/MTL materials (docs/scene-format.md, "OBJ/MTL materials") and the triangle lights of
// emissive faces (area_light.hpp, k_area_triangle; docs/rendering.md, "Emission and triangle
// lights"). Fixtures: tests/unit/data/meshes/mtl/ (keys.obj, keys.mtl: one material per key);
// the malformed MTL files are written by the tests. Every expected number is worked out by hand
// (the working is in the comments).
#include "gpurt/io/quick_look.hpp"
#include "gpurt/io/scene_file.hpp"
#include "gpurt/io/scene_writer.hpp"
#include "gpurt/shading.hpp"
#include "gpurt/trace.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <stdlib.h>
#include <unistd.h>

namespace {

using namespace gpurt;

const std::string k_dir = std::string(GPURT_SOURCE_DIR) + "/tests/unit/data/meshes/mtl";

void expect_vec(const Vec3& v, double x, double y, double z, double tol = 1e-6) {
    EXPECT_NEAR(v.x, x, tol);
    EXPECT_NEAR(v.y, y, tol);
    EXPECT_NEAR(v.z, z, tol);
}

/// A 1.2 scene in `dir` with two materials of its own and one <Mesh> of `obj` (`mesh_keys`
/// added to the block), then a third <Material> (to check that a block after a mesh keeps its
/// number).
std::string mesh_scene(const std::string& obj, const std::string& mesh_keys, const char* version = "1.2") {
    std::string s = std::string("scene file version ") + version + "\n";
    if (std::string(version) != "1.2") s += "Number of lights: 1\nNumber of objects: 1\nNumber of materials: 3\n";
    s += "<Camera>\nposition: 0, 0, 5\ndirection: 0, 0, -1\nup direction: 0, 1, 0\nright direction: 1, 0, 0\n"
         "zoom: 50\n<end>\n<Screen>\nwidth: 8\nheight: 8\ndepth: 1\n<end>\n"
         "<Light>\nposition: 0, 0, 5\ncolor: 1, 1, 1\n<end>\n"
         "<Material>\nshininess: 1\nspecular: 0\nreflection: 0\nrefraction: 1\ntransparency: 0\n<end>\n"
         "<Material>\nshininess: 2\nspecular: 0\nreflection: 0\nrefraction: 1\ntransparency: 0\n<end>\n"
         "<Mesh>\nfile: " +
         obj + "\nmaterial: 2\n" + mesh_keys +
         "<end>\n"
         "<Material>\nshininess: 3\nspecular: 0\nreflection: 0\nrefraction: 1\ntransparency: 0\n<end>\n";
    return s;
}

Scene read_keys_scene(const std::string& mesh_keys = "mtl: on\n") {
    return parse_scene_text(mesh_scene("keys.obj", mesh_keys), k_dir + "/scene.txt");
}

/// The scene material of face `f` of keys.obj.
const Material& face_material(const Scene& s, std::size_t f) { return s.materials.at(s.triangles.at(f).material); }

/// A temporary folder with `mesh.obj` (one triangle of material "m" from m.mtl) and m.mtl = `mtl`.
class TempMesh {
public:
    explicit TempMesh(const std::string& mtl) {
        char tmpl[] = "/tmp/gpurt_mtl_XXXXXX";
        const char* d = mkdtemp(tmpl);
        if (d == nullptr) throw std::runtime_error("mkdtemp");
        dir_ = d;
        write("mesh.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nusemtl m\nf 1/1 2/1 3/1\n");
        write("m.mtl", mtl);
    }
    ~TempMesh() {
        for (const std::string& f : files_) ::unlink((dir_ + "/" + f).c_str());
        ::rmdir(dir_.c_str());
    }
    void write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ + "/" + name, std::ios::binary) << text;
        files_.push_back(name);
    }
    const std::string& dir() const { return dir_; }
    /// Reads the 1.2 scene around mesh.obj with `mtl: on`; returns the error message or "".
    std::string error() const {
        try {
            parse_scene_text(mesh_scene("mesh.obj", "mtl: on\n"), dir_ + "/scene.txt");
        } catch (const Error& e) { return e.what(); }
        return "";
    }

private:
    std::string dir_;
    std::vector<std::string> files_;
};

}  // namespace

// ---- each key ------------------------------------------------------------------------------

// Without `mtl: on` a mesh reads as in 1.1: Kd colours only, every face the mesh's material, no
// lights from Ke, the scene's three materials only.
TEST(Mtl, WithoutMtlKeyOnlyKdIsRead) {
    const Scene s = read_keys_scene("");
    ASSERT_EQ(s.triangles.size(), 9u);
    EXPECT_EQ(s.materials.size(), 3u);
    for (const Triangle& t : s.triangles) EXPECT_EQ(t.material, 1u);
    expect_vec(s.triangles[0].color, 0.5, 0.25, 0.125);
    EXPECT_TRUE(s.area_lights.empty());
    EXPECT_TRUE(s.triangle_shading.empty());
    EXPECT_TRUE(s.textures.empty());
}

// With it every MTL material becomes a scene material, after the file's own three (a
// <Material> after the <Mesh> kept number 3); the face without a material keeps the mesh's.
TEST(Mtl, MaterialsFollowTheFilesOwn) {
    const Scene s = read_keys_scene();
    ASSERT_EQ(s.triangles.size(), 9u);
    ASSERT_EQ(s.materials.size(), 3u + 8u);
    EXPECT_EQ(s.materials[2].shininess, 3.0f);  // the block after the mesh
    for (std::size_t f = 0; f < 8; ++f) EXPECT_EQ(s.triangles[f].material, 3u + f) << "face " << f;
    EXPECT_EQ(s.triangles[8].material, 1u);  // usemtl of an unknown name: the mesh's material
    expect_vec(s.triangles[8].color, 0.8, 0.8, 0.8);
}

// Kd is the colour; Ka, Pr and map_Bump (unknown to gpurt) change nothing; tinyobjloader's
// defaults (Ks 0, Ns 1, Ni 1, d 1) give a plain diffuse material.
TEST(Mtl, KdAndUnknownKeys) {
    const Scene s = read_keys_scene();
    expect_vec(s.triangles[0].color, 0.5, 0.25, 0.125);
    const Material& m = face_material(s, 0);
    EXPECT_EQ(m.specular, 0.0f);
    EXPECT_EQ(m.shininess, 1.0f);
    EXPECT_EQ(m.refraction, 1.0f);
    EXPECT_EQ(m.transparency, 0.0f);
    EXPECT_EQ(m.reflection, 0.0f);
    expect_vec(m.absorption, 0, 0, 0);
    expect_vec(m.emission, 0, 0, 0);
}

// Ks 0.3 0.6 0.9 → specular (0.3 + 0.6 + 0.9)/3 = 0.6; Ns 25 → shininess 25; illum absent (0):
// no mirror branch.
TEST(Mtl, KsAndNs) {
    const Material m = face_material(read_keys_scene(), 1);
    EXPECT_NEAR(m.specular, 0.6f, 1e-6);
    EXPECT_EQ(m.shininess, 25.0f);
    EXPECT_EQ(m.reflection, 0.0f);
}

// Ni 1.33 → refraction; d 0.25 → transparency 0.75; Tf 0.5 1 0.25 → absorption −ln Tf =
// (ln 2, 0, ln 4); illum 7 → Fresnel, and the mirror branch weighs Ks (0 here).
TEST(Mtl, NiDTfIllum7) {
    const Material m = face_material(read_keys_scene(), 2);
    EXPECT_NEAR(m.refraction, 1.33f, 1e-6);
    EXPECT_NEAR(m.transparency, 0.75f, 1e-6);
    expect_vec(m.absorption, std::log(2.0), 0.0, std::log(4.0), 1e-6);
    EXPECT_TRUE(m.flags & k_material_fresnel);
    EXPECT_EQ(m.reflection, 0.0f);
}

// Tr 0.75 → transparency 0.75 (Tr is 1 − d); Ni 0 reads as 1. With both d 0.5 and Tr 0.1, d
// wins: transparency 0.5.
TEST(Mtl, TrAndDWins) {
    const Scene s = read_keys_scene();
    EXPECT_NEAR(face_material(s, 3).transparency, 0.75f, 1e-6);
    EXPECT_EQ(face_material(s, 3).refraction, 1.0f);
    EXPECT_FALSE(face_material(s, 3).flags & k_material_fresnel);
    EXPECT_NEAR(face_material(s, 4).transparency, 0.5f, 1e-6);
}

// illum 3 (ray-traced reflection) → reflection = specular = mean Ks = 0.4.
TEST(Mtl, Illum3Mirror) {
    const Material m = face_material(read_keys_scene(), 5);
    EXPECT_NEAR(m.reflection, 0.4f, 1e-6);
    EXPECT_NEAR(m.specular, 0.4f, 1e-6);
}

// Ke 2 3 4 → emission, and the face (0,0,0), (1,0,0), (0,1,0) becomes one triangle light:
// corner A, edges B − A and C − A, 4 × 4 samples, not jittered, colour = Ke. No other face emits.
TEST(Mtl, KeMakesATriangleLight) {
    const Scene s = read_keys_scene();
    expect_vec(face_material(s, 6).emission, 2, 3, 4);
    EXPECT_TRUE(emits(face_material(s, 6)));
    EXPECT_FALSE(emits(face_material(s, 0)));
    ASSERT_EQ(s.area_lights.size(), 1u);
    const AreaLight& l = s.area_lights[0];
    EXPECT_EQ(l.shape, k_area_triangle);
    expect_vec(l.corner, 0, 0, 0);
    expect_vec(l.edge1, 1, 0, 0);
    expect_vec(l.edge2, 0, 1, 0);
    EXPECT_EQ(l.n1, 4u);
    EXPECT_EQ(l.n2, 4u);
    EXPECT_EQ(l.jitter, 0u);
    expect_vec(l.color, 2, 3, 4);
}

// The lights follow the mesh's placement, and a mesh placed twice gives two lights (but its
// materials once).
TEST(Mtl, TriangleLightsArePlaced) {
    const std::string text = mesh_scene("keys.obj", "mtl: on\nposition: 1, 2, 3\nscale: 2\n") +
                             "<Mesh>\nfile: keys.obj\nmaterial: 1\nmtl: on\n<end>\n";
    const Scene s = parse_scene_text(text, k_dir + "/scene.txt");
    ASSERT_EQ(s.area_lights.size(), 2u);
    expect_vec(s.area_lights[0].corner, 1, 2, 3);
    expect_vec(s.area_lights[0].edge1, 2, 0, 0);
    expect_vec(s.area_lights[1].corner, 0, 0, 0);
    EXPECT_EQ(s.materials.size(), 3u + 8u);
    EXPECT_EQ(s.triangles[6].material, s.triangles[9 + 6].material);
}

// map_Kd two.png (its -s option ignored): the face with vt gets a texture record; the texture
// is the 2 × 1 PNG (red, blue), decoded to linear: texel 0 is (1, 0, 0). vt (0.25, 0.5) samples
// x = 0.25·2 − 0.5 = 0, y = 0.5·1 − 0.5 = 0: exactly texel 0. The faces without vt keep Kd.
TEST(Mtl, MapKdTexturesFacesWithVt) {
    const Scene s = read_keys_scene();
    ASSERT_EQ(s.textures.size(), 1u);
    EXPECT_EQ(s.textures[0].width, 2u);
    EXPECT_EQ(s.textures[0].height, 1u);
    expect_vec(s.texels[0], 1, 0, 0);
    expect_vec(s.texels[1], 0, 0, 1);
    const Triangle& t = s.triangles[7];
    ASSERT_NE(t.shading, 0u);
    const TriangleShading& sh = s.triangle_shading[t.shading - 1];
    EXPECT_TRUE(sh.flags & k_shade_uv);
    EXPECT_EQ(sh.texture, 0u);
    EXPECT_EQ(s.triangle_shading.size(), 1u);  // no other face has a record (no smooth, no vt)
    // Traced: a ray straight down onto the textured face sees red, lit by the light at z = 5.
    Scene one = s;
    one.triangles = {t};
    one.area_lights.clear();
    one.epsilon = scene_epsilon(one.spheres, one.triangles);
    RayCounts counts{};
    const Vec3 c = trace_tree(make_view(one), RenderSettings{},
                              Ray{Vec3(0.2f, 0.2f, 5.0f), 0.0f, Vec3(0, 0, -1), infinity_f()}, counts);
    // Diffuse red × n·L: the light at (0, 0, 5) seen from (0.2, 0.2, 0), n·L = 5/√25.08.
    expect_vec(c, 5.0 / std::sqrt(25.08), 0, 0, 1e-5);
}

// The <Mesh>'s own texture wins over map_Kd.
TEST(Mtl, MeshTextureWinsOverMapKd) {
    const std::string png = std::string(GPURT_SOURCE_DIR) + "/scenes/meshes/crate.png";
    const Scene s = read_keys_scene("mtl: on\ntexture: " + png + "\n");
    ASSERT_EQ(s.textures.size(), 2u);  // the mesh's (crate.png, 64 × 64), then map_Kd's
    EXPECT_EQ(s.textures[0].width, 64u);
    EXPECT_EQ(s.triangle_shading.at(s.triangles[7].shading - 1).texture, 0u);
}

TEST(Mtl, MtlKeyNeedsVersion12) {
    try {
        parse_scene_text(mesh_scene("keys.obj", "mtl: on\n", "1.1"), k_dir + "/scene.txt");
        FAIL() << "no error";
    } catch (const InputError& e) { EXPECT_NE(std::string(e.what()).find("1.2"), std::string::npos) << e.what(); }
}

// ---- malformed values: FILE:LINE errors on the MTL line --------------------------------------

TEST(Mtl, MalformedValuesNameTheirLine) {
    const std::pair<const char*, const char*> cases[] = {
        {"newmtl m\nKd -1 0 0\n", "m.mtl:2: MTL Kd: must be >= 0, got -1"},
        {"newmtl m\n\nKd 0.5 abc 0\n", "m.mtl:3: MTL Kd: 'abc' is not a number"},
        {"newmtl m\nKd 1 1 1 1\n", "m.mtl:2: MTL Kd: has more than 3 values"},
        {"newmtl m\nKs inf 0 0\n", "m.mtl:2: MTL Ks: 'inf' is not a number"},
        {"newmtl m\nKe 1e39 0 0\n", "m.mtl:2: MTL Ke: '1e39' is out of the range of a float"},
        {"newmtl m\nTf spectral f.rfl\n", "m.mtl:2: MTL Tf: 'spectral' is not a number (spectral and xyz"},
        {"newmtl m\nNs -5\n", "m.mtl:2: MTL Ns: must be >= 0, got -5"},
        {"newmtl m\nNi 1.5 2\n", "m.mtl:2: MTL Ni: has more than one value"},
        {"newmtl m\nNi -1\n", "m.mtl:2: MTL Ni: must be >= 0"},
        {"newmtl m\nd 1.5\n", "m.mtl:2: MTL d: must be in [0, 1], got 1.5"},
        {"newmtl m\nTr -0.1\n", "m.mtl:2: MTL Tr: must be in [0, 1]"},
        {"newmtl m\nillum 2.5\n", "m.mtl:2: MTL illum: must be an integer 0..10"},
        {"newmtl m\nillum 11\n", "m.mtl:2: MTL illum: must be an integer 0..10"},
        {"newmtl m\nKd 0x10 0 0\n", "m.mtl:2: MTL Kd: '0x10' is not a number"},
        {"newmtl m\nmap_Kd   \n", "m.mtl:2: MTL map_Kd: names no texture file"},
        {"newmtl m\nd \t\n", "m.mtl:2: MTL d: has no value"},
    };
    for (const auto& c : cases) {
        TempMesh t(c.first);
        const std::string e = t.error();
        EXPECT_NE(e.find(c.second), std::string::npos) << "MTL:\n" << c.first << "error: " << e;
        EXPECT_NE(e.find("/scene.txt:"), std::string::npos) << e;  // the scene file's <Mesh> line leads
    }
}

// Good values pass (a trailing comment too), and a value check does not depend on `mtl: on`:
// a malformed MTL is an error in a 1.1-style read as well (its Kd was always read).
TEST(Mtl, GoodValuesAndCheckWithoutMtlKey) {
    TempMesh ok("newmtl m\nKd 1 0.5 .25 # comment\nKs 1e-1\nNs 0\nd 0\nTr 1\nillum 10\nKe +2 0 0\n");
    EXPECT_EQ(ok.error(), "");
    TempMesh bad("newmtl m\nKd 1 -2 0\n");
    try {
        parse_scene_text(mesh_scene("mesh.obj", ""), bad.dir() + "/scene.txt");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("m.mtl:2: MTL Kd: must be >= 0, got -2"), std::string::npos) << e.what();
    }
}

// A map_Kd whose file is missing is an error naming the MTL file and the map_Kd line.
TEST(Mtl, MissingTextureNamesTheMapKdLine) {
    TempMesh t("newmtl m\nKd 1 1 1\nmap_Kd nosuch.png\n");
    const std::string e = t.error();
    EXPECT_NE(e.find("m.mtl:3: cannot load texture of material 'm'"), std::string::npos) << e;
    // A texture that is no image: the same, with the decoder's reason.
    TempMesh u("newmtl m\nmap_Kd bad.png\n");
    u.write("bad.png", "not a png");
    const std::string f = u.error();
    EXPECT_NE(f.find("m.mtl:2: cannot load texture of material 'm'"), std::string::npos) << f;
    EXPECT_NE(f.find("not a PNG or JPEG"), std::string::npos) << f;
}

// mtl_scan hands on one record per material LoadMtl makes (its rules: a nameless first
// material is dropped at the first newmtl; the last is always kept), so map_Kd lines and Tf
// follow the right material.
TEST(Mtl, ScanFollowsLoadMtlsMaterials) {
    std::string text = "Kd 1 1 1\nnewmtl a\nTf 1 1 1\nnewmtl b\nmap_Kd x.png\nnewmtl\nnewmtl c\n";
    const std::vector<detail::MtlScanMaterial> m = detail::mtl_scan(text, "x.mtl", ReadControl{});
    ASSERT_EQ(m.size(), 3u);  // a, b, c ("newmtl" alone is no newmtl)
    EXPECT_TRUE(m[0].has_tf);
    EXPECT_EQ(m[1].map_kd_line, 5u);
    EXPECT_FALSE(m[2].has_tf);
    EXPECT_EQ(m[2].map_kd_line, 0u);
    // Lines gpurt does not read became comments; the ones it reads are kept.
    EXPECT_NE(text.find("#ewmtl\n"), std::string::npos);
    EXPECT_NE(text.find("map_Kd x.png"), std::string::npos);
}

// ---- the triangle light's sampling pattern ---------------------------------------------------

// With n = 2 the grid points ((u + 1/3)/2, (v + 1/3)/2) are (1/6, 1/6), (1/6, 2/3), (2/3, 1/6)
// and (2/3, 2/3); the last has fu + fv = 4/3 > 1 and folds to (1/3, 1/3). On the triangle
// corner 0, edge1 (0, 2, 0), edge2 (2, 0, 0) the points are (2fv, 2fu, 0).
TEST(Mtl, TrianglePatternFirstPointsByHand) {
    AreaLight l{};
    l.edge1 = Vec3(0, 2, 0);
    l.edge2 = Vec3(2, 0, 0);
    l.n1 = l.n2 = 2;
    l.shape = k_area_triangle;
    expect_vec(area_light_point(l, 0u, SampleId{}, 0, 0), 1.0 / 3, 1.0 / 3, 0);
    expect_vec(area_light_point(l, 0u, SampleId{}, 0, 1), 4.0 / 3, 1.0 / 3, 0);
    expect_vec(area_light_point(l, 0u, SampleId{}, 1, 0), 1.0 / 3, 4.0 / 3, 0);
    expect_vec(area_light_point(l, 0u, SampleId{}, 1, 1), 2.0 / 3, 2.0 / 3, 0);
    // The same struct as a rectangle keeps SPEC §8.3's centres (u + 0.5)/n.
    l.shape = k_area_rectangle;
    expect_vec(area_light_point(l, 0u, SampleId{}, 1, 1), 1.5, 1.5, 0);
}

// n = 4 (what an emissive face gets): 16 distinct points, each the centroid of one of the 16
// equal small triangles — so they lie inside the triangle, at least 1/12 of an edge from each
// side, and their mean is the triangle's centroid. Jittered, each point stays inside.
TEST(Mtl, TrianglePatternCoversTheTriangleEvenly) {
    AreaLight l{};
    l.corner = Vec3(1, 1, 1);
    l.edge1 = Vec3(3, 0, 0);
    l.edge2 = Vec3(0, 3, 0);
    l.n1 = l.n2 = k_triangle_light_side;
    l.shape = k_area_triangle;
    std::set<std::pair<long, long>> seen;
    Vec3 sum(0.0f);
    for (std::uint32_t u = 0; u < 4; ++u) {
        for (std::uint32_t v = 0; v < 4; ++v) {
            const Vec3 q = area_light_point(l, 0u, SampleId{}, u, v);
            const double a = (q.x - 1) / 3, b = (q.y - 1) / 3;  // fractions of edge1, edge2
            EXPECT_GE(a, 1.0 / 12 - 1e-6);
            EXPECT_GE(b, 1.0 / 12 - 1e-6);
            EXPECT_LE(a + b, 1.0 - 1.0 / 12 + 1e-6);
            // Centroids of the small triangles: (i + 1/3)/4 or (i + 2/3)/4 in both fractions.
            const double ai = a * 12, bi = b * 12;
            EXPECT_NEAR(ai, std::round(ai), 1e-4);
            EXPECT_NEAR(bi, std::round(bi), 1e-4);
            seen.insert({std::lround(ai), std::lround(bi)});
            sum += q;
        }
    }
    EXPECT_EQ(seen.size(), 16u);
    expect_vec(sum / 16.0f, 2, 2, 1, 1e-5);
    l.jitter = 1;
    for (std::uint32_t u = 0; u < 4; ++u) {
        for (std::uint32_t v = 0; v < 4; ++v) {
            const Vec3 q = area_light_point(l, 5u, SampleId{3, 4, 1}, u, v);
            const double a = (q.x - 1) / 3, b = (q.y - 1) / 3;
            EXPECT_GE(a, 0.0);
            EXPECT_GE(b, 0.0);
            EXPECT_LE(a + b, 1.0 + 1e-6);
        }
    }
}

// ---- the light an emissive triangle casts: a number by hand -----------------------------------

namespace {

/// An emitter A = (0,0,2), B = (0,2,2), C = (2,0,2) (area 2; (B − A) × (C − A) = (0,0,−4), so
/// its front faces down) of radiance Ke = (π, π, π) sampled 2 × 2, over a point P = (2/3, 2/3, 0)
/// facing up, right under its centroid. The emitter is geometry too (material 0, emissive).
Scene emitter_scene(bool blocker) {
    Scene s;
    Material lamp{1.0f, 0.0f, 0.0f, 1.0f, 0.0f};
    lamp.emission = Vec3(3.14159265358979f);
    s.materials.push_back(lamp);
    s.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});
    Triangle e{};
    e.a = Vec3(0, 0, 2);
    e.b = Vec3(0, 2, 2);
    e.c = Vec3(2, 0, 2);
    e.color = Vec3(1.0f);
    e.material = 0;
    s.triangles.push_back(e);
    if (blocker) {  // in the plane z = 1, over x ≤ 0.58 (see below)
        Triangle b{};
        b.a = Vec3(-5, -5, 1);
        b.b = Vec3(0.58f, -5, 1);
        b.c = Vec3(0.58f, 10, 1);
        b.color = Vec3(1.0f);
        b.material = 1;
        s.triangles.push_back(b);
    }
    AreaLight l{};
    l.corner = e.a;
    l.edge1 = e.b - e.a;
    l.edge2 = e.c - e.a;
    l.n1 = l.n2 = 2;
    l.color = lamp.emission;
    l.shape = k_area_triangle;
    s.area_lights.push_back(l);
    s.epsilon = 1e-5f;
    return s;
}

Vec3 shade_under_emitter(const Scene& s, std::uint64_t& shadow_rays) {
    const Vec3 p(2.0f / 3, 2.0f / 3, 0.0f), n(0, 0, 1);
    return local_color(make_view(s), RenderSettings{}, SampleId{}, p, p + s.epsilon * n, n,
                       reflect_dir(Vec3(0, 0, -1), n), Vec3(1.0f), Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f}, shadow_rays);
}

}  // namespace

// The samples (TrianglePatternFirstPointsByHand, lifted by 2) are (1/3, 1/3, 2), (4/3, 1/3, 2),
// (1/3, 4/3, 2) and (2/3, 2/3, 2). From P, q − P has z = 2, so cos θ_e = n·L = 2/r and each
// sample gives Ke·(A/N)·cos θ_e·n·L/(π r²) = π·(2/4)·(4/r²)/(π r²) = 2/r⁴, with r² = 38/9, 41/9,
// 41/9 and 4: 2·[(9/38)² + 2·(9/41)² + 1/16] = 0.4299308. Four shadow rays, none blocked (the
// points are lifted off the emitter, which is in the scene, so it does not shadow itself).
TEST(Mtl, TriangleLightByHand) {
    std::uint64_t shadow_rays = 0;
    const Vec3 c = shade_under_emitter(emitter_scene(false), shadow_rays);
    expect_vec(c, 0.4299308, 0.4299308, 0.4299308, 2e-6);
    EXPECT_EQ(shadow_rays, 4u);
}

// Half the samples hidden: the blocker at z = 1 over x ≤ 0.58 meets the shadow rays to the two
// samples with x = 1/3 (they cross z = 1 at x = (2/3 + 1/3)/2 = 0.5) and misses the others
// (x = 1 and 2/3 there). What is left: 2·[(9/41)² + 1/16] = 0.2213712.
TEST(Mtl, TriangleLightHalfOccludedByHand) {
    std::uint64_t shadow_rays = 0;
    const Vec3 c = shade_under_emitter(emitter_scene(true), shadow_rays);
    expect_vec(c, 0.2213712, 0.2213712, 0.2213712, 2e-6);
    EXPECT_EQ(shadow_rays, 4u);
}

// One-sided: a point above the emitter (behind its front) gets nothing and costs no shadow ray.
TEST(Mtl, TriangleLightIsOneSided) {
    const Scene s = emitter_scene(false);
    std::uint64_t shadow_rays = 0;
    const Vec3 p(2.0f / 3, 2.0f / 3, 4.0f), n(0, 0, -1);
    const Vec3 c =
        local_color(make_view(s), RenderSettings{}, SampleId{}, p, p + s.epsilon * n, n, reflect_dir(Vec3(0, 0, 1), n),
                    Vec3(1.0f), Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f}, shadow_rays);
    expect_vec(c, 0, 0, 0);
    EXPECT_EQ(shadow_rays, 0u);
}

// Seen directly, the emitter's front shows its emission (it does not light itself: its own
// samples lie in its plane); its back shows nothing.
TEST(Mtl, EmitterSeenDirectlyShowsItsEmission) {
    const Scene s = emitter_scene(false);
    RayCounts counts{};
    const Vec3 front = trace_tree(make_view(s), RenderSettings{},
                                  Ray{Vec3(0.5f, 0.5f, 0.0f), 0.0f, Vec3(0, 0, 1), infinity_f()}, counts);
    expect_vec(front, 3.14159265, 3.14159265, 3.14159265, 1e-5);
    const Vec3 back = trace_tree(make_view(s), RenderSettings{},
                                 Ray{Vec3(0.5f, 0.5f, 5.0f), 0.0f, Vec3(0, 0, -1), infinity_f()}, counts);
    expect_vec(back, 0, 0, 0);
}

// ---- the quick look --------------------------------------------------------------------------

// keys.obj emits (its lamp face): the quick look keeps its MTL materials after its own two
// (model, floor), makes the lamp a triangle light and adds none of its two point lights.
TEST(Mtl, QuickLookUsesTheModelsLight) {
    const Scene s = quick_look_scene(k_dir + "/keys.obj", 64, 36);
    EXPECT_TRUE(s.lights.empty());
    ASSERT_EQ(s.area_lights.size(), 1u);
    EXPECT_EQ(s.area_lights[0].shape, k_area_triangle);
    ASSERT_EQ(s.materials.size(), 2u + 8u);
    EXPECT_EQ(s.triangles[6].material, 2u + 6u);
    EXPECT_EQ(s.triangles[8].material, 0u);  // no MTL material: the quick look's plastic
    expect_vec(s.materials[2 + 6].emission, 2, 3, 4);
    EXPECT_EQ(s.textures.size(), 1u);
}

// A model without Ke keeps the two quick-look lights.
TEST(Mtl, QuickLookWithoutEmittersKeepsItsLights) {
    const Scene s = quick_look_scene(std::string(GPURT_SOURCE_DIR) + "/tests/unit/data/meshes/tetra.obj", 64, 36);
    EXPECT_EQ(s.lights.size(), 2u);
    EXPECT_TRUE(s.area_lights.empty());
}

// The Cornell box of ../shared/meshes (CornellBox-Original: Ke 17 12 4 on the ceiling light, a
// quad): two triangle lights, and the floor under the light is lit. Skipped where the folder is
// absent.
TEST(Mtl, SharedCornellBoxIsLitFromItsCeiling) {
    const std::string path = std::string(GPURT_SOURCE_DIR) + "/../shared/meshes/cornell/CornellBox-Original.obj";
    if (::access(path.c_str(), R_OK) != 0) GTEST_SKIP() << path << " is absent";
    const Scene s = quick_look_scene(path, 64, 36);
    ASSERT_EQ(s.area_lights.size(), 2u);
    for (const AreaLight& l : s.area_lights) {
        expect_vec(l.color, 17, 12, 4);
        EXPECT_LT(glm::cross(l.edge1, l.edge2).y, 0.0f);  // its front faces down, into the room
    }
    EXPECT_TRUE(s.lights.empty());
    // A point of the floor (y = 0) under the light, facing up, gets light from it.
    std::uint64_t shadow_rays = 0;
    const Vec3 p(-0.3f, 0.0f, 0.4f), n(0, 1, 0);  // beside both blocks
    const Vec3 c = local_color(make_view(s), s.settings, SampleId{}, p, p + s.epsilon * n, n, Vec3(0, 1, 0), Vec3(0.7f),
                               Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f}, shadow_rays);
    EXPECT_GT(c.x, 0.05f);
    EXPECT_GT(c.x, c.z);  // warm: Ke 17 12 4
    EXPECT_EQ(shadow_rays, 32u);
}

// The scene writer cannot write what only an OBJ's MTL materials make.
TEST(Mtl, WriterRefusesTriangleLightsAndEmission) {
    Scene s = emitter_scene(false);
    s.camera.width = s.camera.height = 8;
    s.camera.zoom = 10.0f;
    s.camera.dir = Vec3(0, 0, 1);
    s.camera.up = Vec3(0, 1, 0);
    s.camera.right = Vec3(-1, 0, 0);
    EXPECT_THROW(scene_to_text(s), UsageError);
    s.area_lights.clear();
    EXPECT_THROW(scene_to_text(s), UsageError);  // the lamp's emission is still there
    s.materials[0].emission = Vec3(0.0f);
    EXPECT_NO_THROW(scene_to_text(s));
}
