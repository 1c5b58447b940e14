// Unit tests of the independent reference tracer (tests/support/independent_whitted.hpp) on
// the features of scene file version 1.2 (SPEC §8). The expected numbers are worked out by
// hand (or with a few lines of Python written apart from the tracer) and written here as
// numbers, not computed by the code under test.
#include "independent_whitted.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

using independent::parse_world;
using independent::Tracer;
using independent::V3;
using independent::World;

/// Image point (x, y) whose primary ray goes towards `target` (SPEC §3 solved for x and y).
void aim(const World& w, V3 target, double& x, double& y) {
    const V3 v = target - w.eye.pos;
    const double along = independent::dot(v, w.eye.d);
    x = 0.5 * w.eye.width + w.eye.zoom * independent::dot(v, w.eye.r) / along;
    y = 0.5 * w.eye.height - w.eye.zoom * independent::dot(v, w.eye.u) / along;
}

V3 color_towards(const World& w, V3 target) {
    double x, y;
    aim(w, target, x, y);
    return Tracer(w).pixel_at(x, y).color;
}

// ---- §8.1 the hash and rnd ------------------------------------------------------------------

TEST(Independent12, hash_first_values) {
    // h(0): every step keeps 0 (x ^ x>>k of 0 is 0, 0 × c is 0).
    EXPECT_EQ(independent::hash32(0u), 0u);
    EXPECT_EQ(independent::hash32(1u), 0x688990c0u);
    EXPECT_EQ(independent::hash32(2u), 0xd1132181u);
    EXPECT_EQ(independent::hash32(0xffffffffu), 0x6768824au);
}

TEST(Independent12, rnd_first_values) {
    // Seed 0 at (0, 0, 0, 0): h(h(h(h(h(0)^0)^0)^0)^0) = 0, so rnd = 0 exactly.
    EXPECT_EQ(independent::rnd(0, 0, 0, 0, 0), 0.0);
    // The others: (h(...) >> 8) / 2^24 with the 24-bit integers written out.
    EXPECT_EQ(independent::rnd(0, 0, 0, 0, 1), 6850960.0 / 16777216.0);
    EXPECT_EQ(independent::rnd(0, 1, 0, 0, 0), 5089560.0 / 16777216.0);
    EXPECT_EQ(independent::rnd(0, 3, 2, 1, 0), 15367122.0 / 16777216.0);
    EXPECT_EQ(independent::rnd(0, 3, 2, 1, 1), 3455924.0 / 16777216.0);
    EXPECT_EQ(independent::rnd(1, 0, 0, 0, 0), 6697106.0 / 16777216.0);
    EXPECT_EQ(independent::rnd(12345, 7, 5, 3, 2), 16142671.0 / 16777216.0);
    EXPECT_EQ(independent::rnd(0xffffffffu, 47, 35, 8, 1), 8339201.0 / 16777216.0);
}

// ---- §8.0 reading by hand ---------------------------------------------------------------------

const char* k_look_at_scene = R"(scene file version 1.2
# counts left out; comments anywhere
<Camera>   # the look-at form
position: 0, 0, 10   # eye
look at: 0, 0, 0
up: 0, 1, 1          # not perpendicular to d: r = normalize(d x up), u = r x d
fov: 90
<end>
<Screen>
width: 48
height: 36
depth: 2
samples: 4
jitter: on
seed: 7
background: 0.25, 0.5, 1
shadows: filtered
<end>
)";

TEST(Independent12, reads_comments_optional_counts_and_look_at_camera) {
    const World w = parse_world(k_look_at_scene);
    EXPECT_EQ(w.eye.width, 48);
    EXPECT_EQ(w.eye.height, 36);
    EXPECT_EQ(w.depth, 2);
    EXPECT_EQ(w.samples, 4);
    EXPECT_TRUE(w.jitter);
    EXPECT_EQ(w.seed, 7u);
    EXPECT_TRUE(w.filtered_shadows);
    EXPECT_DOUBLE_EQ(w.background.z, 1.0);
    // d = (0, 0, -1); r = normalize(d x (0, 1, 1)) = normalize((1, 0, 0)); u = r x d = (0, 1, 0).
    EXPECT_NEAR(w.eye.d.z, -1.0, 1e-15);
    EXPECT_NEAR(w.eye.r.x, 1.0, 1e-15);
    EXPECT_NEAR(w.eye.u.y, 1.0, 1e-15);
    EXPECT_NEAR(w.eye.u.z, 0.0, 1e-15);
    // zoom = (H/2) / tan(45°) = 18.
    EXPECT_NEAR(w.eye.zoom, 18.0, 1e-12);
}

TEST(Independent12, sample_positions_of_a_2x2_grid) {
    World w = parse_world(k_look_at_scene);
    w.jitter = false;
    const Tracer t(w);
    ASSERT_EQ(t.grid_side(), 2);
    double x, y;
    t.sample_point(3, 4, 0, x, y);  // s = a·k + b: s = 1 is b = 1 (to the right)
    EXPECT_DOUBLE_EQ(x, 3.25);
    EXPECT_DOUBLE_EQ(y, 4.25);
    t.sample_point(3, 4, 1, x, y);
    EXPECT_DOUBLE_EQ(x, 3.75);
    EXPECT_DOUBLE_EQ(y, 4.25);
    t.sample_point(3, 4, 2, x, y);
    EXPECT_DOUBLE_EQ(x, 3.25);
    EXPECT_DOUBLE_EQ(y, 4.75);
}

TEST(Independent12, jittered_sample_position) {
    World w = parse_world(k_look_at_scene);
    w.seed = 0;
    const Tracer t(w);
    double x, y;
    // Pixel (0, 0), s = 0, seed 0: δx = rnd(0,0,0,0) − 0.5 = −0.5, δy = 6850960/2^24 − 0.5.
    t.sample_point(0, 0, 0, x, y);
    EXPECT_DOUBLE_EQ(x, 0.0);
    EXPECT_DOUBLE_EQ(y, (0.5 + (6850960.0 / 16777216.0 - 0.5)) / 2.0);
    EXPECT_NEAR(y, 0.2041745185852051, 1e-15);
}

// ---- §8.1, §8.2 mean of samples over a background ---------------------------------------------

TEST(Independent12, pixel_is_the_mean_of_its_samples) {
    // 1×1 image, 4 samples at x = 0.25 and 0.75: a black wall covers the left half of the view,
    // the white background the right half. Mean: 0.5.
    const World w = parse_world(R"(scene file version 1.2
<Camera>
position: 0, 0, 10
direction: 0, 0, -1
up direction: 0, 1, 0
right direction: 1, 0, 0
zoom: 1
<end>
<Screen>
width: 1
height: 1
depth: 0
samples: 4
background: 1, 1, 1
<end>
<Material>
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: 0
<end>
<Triangle>
vertices: -100, -100, 0; 0, -100, 0; 0, 100, 0
color: 0, 0, 0
material: 1
<next>
vertices: -100, -100, 0; 0, 100, 0; -100, 100, 0
color: 0, 0, 0
material: 1
<end>
)");
    const Tracer::Pixel p = Tracer(w).pixel(0, 0, 0.05);
    EXPECT_DOUBLE_EQ(p.color.x, 0.5);
    EXPECT_DOUBLE_EQ(p.color.y, 0.5);
    EXPECT_TRUE(p.stable);
}

// ---- §8.6 Fresnel ---------------------------------------------------------------------------

TEST(Independent12, fresnel_at_normal_incidence_and_critical_angle) {
    // R0 = ((1 − 1.5) / (1 + 1.5))² = 0.2² = 0.04; at c = 1, F = R0.
    EXPECT_NEAR(independent::fresnel_schlick(1.0, 1.5, 1.0), 0.04, 1e-15);
    // Leaving glass at normal incidence: c' = sqrt(1 − 2.25·0) = 1, F = R0 again.
    EXPECT_NEAR(independent::fresnel_schlick(1.5, 1.0, 1.0), 0.04, 1e-15);
    // Critical angle from inside: sin θc = 1/1.5, c = sqrt(1 − 1/2.25) = sqrt(5)/3, c' = 0, F = 1.
    EXPECT_NEAR(independent::fresnel_schlick(1.5, 1.0, std::sqrt(5.0) / 3.0), 1.0, 1e-7);
    EXPECT_EQ(independent::fresnel_schlick(1.5, 1.0, 0.5), 1.0);  // beyond it: TIR
    EXPECT_EQ(independent::fresnel_schlick(1.0, 1.5, 0.0), 1.0);  // grazing: (1 − 0)^5 = 1
    // c = 0.5 entering: 0.04 + 0.96 · 0.5^5 = 0.07.
    EXPECT_NEAR(independent::fresnel_schlick(1.0, 1.5, 0.5), 0.07, 1e-15);
}

const char* k_fresnel_scene = R"(scene file version 1.2
<Camera>
position: 0, 0, 10
look at: 0, 0, 0
up: 0, 1, 0
fov: 40
<end>
<Screen>
width: 8
height: 8
depth: 1
background: 1, 1, 1
<end>
<Material>   # glass pane: black, no highlight, all transparency
shininess: 1
specular: 0
reflection: 0
refraction: 1.5
transparency: 1
fresnel: FRESNEL
<end>
<Material>   # black wall behind the camera: what the mirror branch sees
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: 0
<end>
<Triangle>
vertices: -5, -5, 0; 5, -5, 0; 0, 5, 0
color: 0, 0, 0
material: 1
<next>
vertices: -100, -100, 20; 100, -100, 20; 0, 100, 20
color: 0, 0, 0
material: 2
<end>
)";

TEST(Independent12, fresnel_weights_at_normal_incidence) {
    std::string text = k_fresnel_scene;
    const std::string on = text.replace(text.find("FRESNEL"), 7, "on");
    // Head-on: the mirror branch (weight R0 = 0.04) sees the black wall, the refracted one
    // (weight 0.96) the white background.
    const V3 c = color_towards(parse_world(on), V3{0, 0, 0});
    EXPECT_NEAR(c.x, 0.96, 1e-9);
    std::string text2 = k_fresnel_scene;
    const std::string off = text2.replace(text2.find("FRESNEL"), 7, "off");
    EXPECT_NEAR(color_towards(parse_world(off), V3{0, 0, 0}).x, 1.0, 1e-12);
}

// ---- §8.3 area light, §8.6 filtered shadows ---------------------------------------------------

std::string penumbra_scene(const char* shadows, const char* occluder_transparency) {
    // Floor y = 0 around the origin (colour 0.5); area light corner (−2, 10, −1), edge1 (4, 0, 0),
    // edge2 (0, 0, 2), 2×1 samples: points (−1, 10, 0) and (1, 10, 0), colour 2 → 1 each. A small
    // sphere at (0.5, 5, 0) hides the second point from the origin, not the first (1 away).
    return std::string(R"(scene file version 1.2
<Camera>
position: 0, 3, 6
look at: 0, 0, 0
up: 0, 1, 0
fov: 30
<end>
<Screen>
width: 1
height: 1
depth: 0
shadows: )") + shadows + R"(
<end>
<AreaLight>
corner: -2, 10, -1
edge1: 4, 0, 0
edge2: 0, 0, 2
color: 2, 2, 2
samples: 2, 1
<end>
<Material>
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: )" + occluder_transparency + R"(
<end>
<Material>
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: 0
<end>
<Triangle>
vertices: -10, 0, 10; 10, 0, 10; 0, 0, -10
color: 0.5, 0.5, 0.5
material: 2
<end>
<Sphere>
position: 0.5, 5, 0
radius: 0.3
color: 1, 1, 1
material: 1
<end>
)";
}

TEST(Independent12, half_of_an_area_light_hidden_gives_half_the_diffuse) {
    // One visible point: 0.5 · 1 · n·L with L = (−1, 10, 0)/sqrt(101): 0.5 · 10/sqrt(101).
    const World w = parse_world(penumbra_scene("hard", "0"));
    ASSERT_EQ(w.area_lamps.size(), 1u);
    const V3 c = Tracer(w).pixel(0, 0).color;
    EXPECT_NEAR(c.x, 0.4975185951049946, 1e-6);
    // Hard shadows: a transparent occluder blocks as well (SPEC §4).
    EXPECT_NEAR(Tracer(parse_world(penumbra_scene("hard", "0.5"))).pixel(0, 0).color.x, 0.4975185951049946, 1e-6);
}

TEST(Independent12, filtered_shadow_through_a_glass_sphere_is_tau_squared) {
    // The second point is seen through the sphere, crossed twice: visibility 0.5² = 0.25.
    // 0.5 · (1 + 0.25) · 10/sqrt(101).
    const V3 c = Tracer(parse_world(penumbra_scene("filtered", "0.5"))).pixel(0, 0).color;
    EXPECT_NEAR(c.x, 0.6218982438812433, 1e-6);
    // An opaque occluder is 0 whatever the mode.
    EXPECT_NEAR(Tracer(parse_world(penumbra_scene("filtered", "0"))).pixel(0, 0).color.x, 0.4975185951049946, 1e-6);
}

// ---- §8.4 checker ---------------------------------------------------------------------------

TEST(Independent12, checker_parity_in_world_space) {
    const World w = parse_world(R"(scene file version 1.2
<Camera>
position: 0, 10, 0.001
look at: 0, 0, 0
up: 0, 0, -1
fov: 60
<end>
<Screen>
width: 16
height: 16
depth: 0
<end>
<Light>
position: 0, 100, 0
color: 1, 1, 1
<end>
<Material>
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: 0
checker: 0, 0, 1
checker size: 1
<end>
<Triangle>   # the plane y = 0.5: ⌊0.5⌋ = 0
vertices: -50, 0.5, 50; 50, 0.5, 50; 0, 0.5, -50
color: 1, 0, 0
material: 1
<end>
)");
    // (0.5, 0.5, 0.5): 0 + 0 + 0 even → own colour (red).
    V3 c = color_towards(w, V3{0.5, 0.5, 0.5});
    EXPECT_GT(c.x, 0.5);
    EXPECT_EQ(c.z, 0.0);
    // (1.5, 0.5, 0.5): 1 odd → checker (blue).
    c = color_towards(w, V3{1.5, 0.5, 0.5});
    EXPECT_EQ(c.x, 0.0);
    EXPECT_GT(c.z, 0.5);
    // (−0.5, 0.5, −0.5): −1 + 0 − 1 = −2 even → red; (−0.5, 0.5, 0.5): −1 odd → blue.
    c = color_towards(w, V3{-0.5, 0.5, -0.5});
    EXPECT_GT(c.x, 0.5);
    c = color_towards(w, V3{-0.5, 0.5, 0.5});
    EXPECT_GT(c.z, 0.5);
    EXPECT_EQ(c.x, 0.0);
}

// ---- §8.5 textures and smooth normals ---------------------------------------------------------

independent::Texture two_by_two() {
    // Top-left red, top-right green, bottom-left blue, bottom-right white (sRGB 0 and 255 are
    // linear 0 and 1).
    const std::vector<unsigned char> rgb = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
    return independent::Texture::from_srgb_bytes(2, 2, rgb);
}

TEST(Independent12, texel_lookup_at_a_corner_wraps_to_all_four_texels) {
    const independent::Texture t = two_by_two();
    // (u, v) = (0, 0): x = −0.5, y = 2 − 0.5 = 1.5 → texels x ∈ {−1 ≡ 1, 0}, y ∈ {1, 2 ≡ 0},
    // each weighted 1/4: the mean of all four, (0.5, 0.5, 0.5).
    V3 c = t.at(0.0, 0.0);
    EXPECT_DOUBLE_EQ(c.x, 0.5);
    EXPECT_DOUBLE_EQ(c.y, 0.5);
    EXPECT_DOUBLE_EQ(c.z, 0.5);
    // (1, 1) is the same corner of the repeated image.
    c = t.at(1.0, 1.0);
    EXPECT_DOUBLE_EQ(c.x, 0.5);
    EXPECT_DOUBLE_EQ(c.z, 0.5);
    // (0.25, 0.75): x = 0, y = 0 → exactly the top-left texel.
    c = t.at(0.25, 0.75);
    EXPECT_DOUBLE_EQ(c.x, 1.0);
    EXPECT_DOUBLE_EQ(c.y, 0.0);
    EXPECT_DOUBLE_EQ(c.z, 0.0);
    // (0.5, 0.75): halfway between top-left and top-right.
    c = t.at(0.5, 0.75);
    EXPECT_DOUBLE_EQ(c.x, 0.5);
    EXPECT_DOUBLE_EQ(c.y, 0.5);
    EXPECT_DOUBLE_EQ(c.z, 0.0);
}

TEST(Independent12, texels_are_decoded_from_srgb) {
    EXPECT_DOUBLE_EQ(independent::srgb_to_linear(0), 0.0);
    EXPECT_DOUBLE_EQ(independent::srgb_to_linear(255), 1.0);
    EXPECT_NEAR(independent::srgb_to_linear(10), 0.003035269835488375, 1e-15);  // 10/255/12.92
    EXPECT_NEAR(independent::srgb_to_linear(128), 0.21586050011389926, 1e-14);
}

class TempDir {
public:
    TempDir() {
        char tmpl[] = "/tmp/gpurt_indep12_XXXXXX";
        const char* d = mkdtemp(tmpl);
        if (d) path_ = d;
    }
    ~TempDir() {
        for (const std::string& f : files_) std::remove(f.c_str());
        if (!path_.empty()) rmdir(path_.c_str());
    }
    std::string write(const std::string& name, const std::string& text) {
        const std::string p = path_ + "/" + name;
        std::ofstream(p, std::ios::binary) << text;
        files_.push_back(p);
        return p;
    }
    const std::string& path() const { return path_; }

private:
    std::string path_;
    std::vector<std::string> files_;
};

std::string mesh_scene(const std::string& mesh_keys) {
    return R"(scene file version 1.2
<Camera>
position: 0, 0, 10
look at: 0, 0, 0
up: 0, 1, 0
fov: 40
<end>
<Screen>
width: 8
height: 8
depth: 0
<end>
<Light>
position: 0, 0, 100
color: 1, 1, 1
<end>
<Material>
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: 0
<end>
<Mesh>
)" + mesh_keys + R"(
<end>
)";
}

TEST(Independent12, obj_reader_fans_polygons_and_counts_back_negative_indices) {
    TempDir dir;
    // A quad (fan: 2 triangles) in v/vt/vn form and a triangle in v//vn with negative indices.
    dir.write("quad.obj", R"(# test mesh
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
f 1/1/1 2/2/1 3/3/1 4/4/1
v 0 0 1
f -1//-1 -4//1 -5//1
)");
    const std::string scene = dir.write("s.txt", mesh_scene("file: quad.obj\nmaterial: 1\ncolor: 1, 1, 1\n"
                                                            "scale: 2, 3, 4\nrotation: 90, 90, 90\nposition: 10, 20, 30"));
    const World w = independent::load_world(scene);
    ASSERT_EQ(w.tris.size(), 3u);
    // docs/scene-format.md: (1,0,0) → (10,20,28), (0,1,0) → (10,23,30), (0,0,1) → (14,20,30).
    const V3 b = w.tris[0].b;  // v 2 = (1, 0, 0)
    EXPECT_NEAR(b.x, 10, 1e-12);
    EXPECT_NEAR(b.y, 20, 1e-12);
    EXPECT_NEAR(b.z, 28, 1e-12);
    const V3 d = w.tris[1].c;  // second fan triangle: 1, 3, 4 → c = v 4 = (0, 1, 0)
    EXPECT_NEAR(d.x, 10, 1e-12);
    EXPECT_NEAR(d.y, 23, 1e-12);
    EXPECT_NEAR(d.z, 30, 1e-12);
    const V3 e = w.tris[2].a;  // v −1 at that line = v 5 = (0, 0, 1)
    EXPECT_NEAR(e.x, 14, 1e-12);
    EXPECT_NEAR(e.y, 20, 1e-12);
    EXPECT_NEAR(e.z, 30, 1e-12);
    const V3 f = w.tris[2].b;  // v −4 = v 2
    EXPECT_NEAR(f.z, 28, 1e-12);
    EXPECT_FALSE(w.tris[0].has_normals);  // smooth is off by default
}

TEST(Independent12, smooth_normals_from_vn_and_from_faces) {
    TempDir dir;
    // vn (1, 0, 1) under scale (1, 1, 2): the inverse transpose divides by the scale,
    // (1, 0, 0.5), normalized: (1, 0, 0.5)/√1.25.
    dir.write("vn.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 1\nf 1//1 2//1 3//1\n");
    World w = independent::load_world(
        dir.write("a.txt", mesh_scene("file: vn.obj\nmaterial: 1\ncolor: 1,1,1\nsmooth: on\nscale: 1, 1, 2")));
    ASSERT_EQ(w.tris.size(), 1u);
    ASSERT_TRUE(w.tris[0].has_normals);
    EXPECT_NEAR(w.tris[0].na.x, 1 / std::sqrt(1.25), 1e-12);
    EXPECT_NEAR(w.tris[0].na.z, 0.5 / std::sqrt(1.25), 1e-12);
    // A tent: two faces sharing the edge v1–v2; the shared corners get the normalized sum of
    // both faces' cross products, the lone corners their own face's.
    dir.write("tent.obj", "v -1 0 0\nv 1 0 0\nv 0 -1 -1\nv 0 1 -1\nf 1 2 3\nf 2 1 4\n");
    w = independent::load_world(dir.write("b.txt", mesh_scene("file: tent.obj\nmaterial: 1\nsmooth: on")));
    ASSERT_EQ(w.tris.size(), 2u);
    // Face 1 = v1, v2, v3: (2,0,0)×(1,−1,−1) = (0, 2, −2); face 2 = v2, v1, v4:
    // (−2,0,0)×(−1,1,−1) = (0, −2, −2). Sum at v1 and v2: (0, 0, −4) → (0, 0, −1); v3 keeps
    // (0, 2, −2)/|·| = (0, 1, −1)/√2.
    EXPECT_NEAR(w.tris[0].na.z, -1.0, 1e-12);
    EXPECT_NEAR(w.tris[0].nc.y, 1 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(w.tris[0].nc.z, -1 / std::sqrt(2.0), 1e-12);
    // Without a color key and without MTL: 0.8 grey.
    EXPECT_DOUBLE_EQ(w.tris[0].color.x, 0.8);
}

TEST(Independent12, triangle_normals_replace_the_shading_normal) {
    // Floor y = 0; light at (0, 10, 10) from the origin: L = (0, 1, 1)/√2. Flat: n·L = 1/√2;
    // with normals (0, 1, 1) everywhere the shading normal is L itself: n_s·L = 1.
    const std::string base = R"(scene file version 1.2
<Camera>
position: 0, 5, 0.001
look at: 0, 0, 0
up: 0, 0, -1
fov: 30
<end>
<Screen>
width: 4
height: 4
depth: 0
<end>
<Light>
position: 0, 10, 10
color: 1, 1, 1
<end>
<Material>
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: 0
<end>
<Triangle>
vertices: -10, 0, 10; 10, 0, 10; 0, 0, -10
color: 0.5, 0.5, 0.5
material: 1
NORMALS
<end>
)";
    std::string flat = base, smooth = base;
    flat.replace(flat.find("NORMALS"), 7, "");
    smooth.replace(smooth.find("NORMALS"), 7, "normals: 0, 1, 1; 0, 2, 2; 0, 0.5, 0.5");
    EXPECT_NEAR(color_towards(parse_world(flat), V3{0, 0, 0}).x, 0.5 / std::sqrt(2.0), 1e-6);
    EXPECT_NEAR(color_towards(parse_world(smooth), V3{0, 0, 0}).x, 0.5, 1e-6);
}

TEST(Independent12, texture_on_a_mesh_replaces_the_colour) {
    TempDir dir;
    // The decoder is the test's: any path gives the 2×2 image of two_by_two().
    independent::image_decoder() = [](const std::string&, int& w, int& h, std::vector<unsigned char>& rgb) {
        w = 2;
        h = 2;
        rgb = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
        return true;
    };
    // A square facing the camera at z = 0, (u, v) = (x, y) over [−1, 1] → [0, 1]; the hit at
    // (−0.5, 0.5, 0) has (u, v) = (0.25, 0.75): the top-left texel, red. The light is head-on
    // (n·L = 1), so the colour is the texel itself.
    dir.write("sq.obj",
              "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
    const World w = independent::load_world(dir.write(
        "t.txt", mesh_scene("file: sq.obj\nmaterial: 1\ncolor: 0.1, 0.1, 0.1\ntexture: tex.png")));
    independent::image_decoder() = nullptr;
    ASSERT_EQ(w.textures.size(), 1u);
    double x, y;
    aim(w, V3{-0.5, 0.5, 0}, x, y);
    // The point light at (0, 0, 100) is not quite head-on at (−0.5, 0.5): n·L = 100/|(0.5,−0.5,100)|.
    const double nl = 100.0 / std::sqrt(0.25 + 0.25 + 10000.0);
    const V3 c = Tracer(w).pixel_at(x, y).color;
    EXPECT_NEAR(c.x, nl, 1e-6);
    EXPECT_NEAR(c.y, 0.0, 1e-9);
    EXPECT_NEAR(c.z, 0.0, 1e-9);
}

// ---- §8.6 Beer–Lambert ------------------------------------------------------------------------

TEST(Independent12, beer_lambert_through_a_sphere_of_known_chord) {
    // A sphere of radius 1 at the origin, index 1 (no bending), transparency 1, absorption
    // (0.5, 1, 0), black, no highlight; white background. The central ray enters at z = 1 and
    // starts again at z = 1 − ε (ε = 1e-4 · 2√3, the box diagonal), so it travels 2 − ε inside:
    // colour exp(−σ(2 − ε)) = (e^−1, e^−2, 1) up to ε.
    const World w = parse_world(R"(scene file version 1.2
<Camera>
position: 0, 0, 10
look at: 0, 0, 0
up: 0, 1, 0
fov: 30
<end>
<Screen>
width: 1
height: 1
depth: 2
background: 1, 1, 1
<end>
<Material>
shininess: 1
specular: 0
reflection: 0
refraction: 1
transparency: 1
absorption: 0.5, 1, 0
<end>
<Sphere>
position: 0, 0, 0
radius: 1
color: 0, 0, 0
material: 1
<end>
)");
    EXPECT_NEAR(w.eps, 3.4641016151377546e-4, 1e-15);
    const V3 c = Tracer(w).pixel(0, 0).color;
    EXPECT_NEAR(c.x, 0.3679431652782695, 1e-9);  // exp(−0.5 (2 − ε))
    EXPECT_NEAR(c.y, 0.1353821728749919, 1e-9);  // exp(−(2 − ε))
    EXPECT_NEAR(c.z, 1.0, 1e-12);
}

}  // namespace
