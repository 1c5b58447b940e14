// Unit tests of the spot and directional lights (include/gpurt/spot_light.hpp, shading.hpp's
// spot_light_term and directional_light_term), numbers worked out by hand, and of their tags
// in scene files 1.2 (<SpotLight>, <DirectionalLight>: docs/scene-format.md).
#include "gpurt/io/scene_file.hpp"
#include "gpurt/io/scene_writer.hpp"
#include "gpurt/scene.hpp"
#include "gpurt/shading.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace gpurt;

namespace {

/// A unit sphere at the origin, colour (0.8, 0.5, 0.2), material 0, no lights.
Scene one_sphere(float specular = 0.0f, float shininess = 1.0f) {
    Scene s;
    s.spheres.push_back(Sphere{Vec3(0.0f), 1.0f, Vec3(0.8f, 0.5f, 0.2f), 0u});
    s.materials.push_back(Material{shininess, specular, 0.0f, 1.0f, 0.0f});
    s.epsilon = scene_epsilon(s.spheres, s.triangles);
    return s;
}

/// local_color at the sphere's top (0, 1, 0), normal +y, seen from straight above.
Vec3 shade_top(const Scene& s, std::uint64_t& shadow_rays) {
    const SceneView v = make_view(s);
    const Vec3 p(0.0f, 1.0f, 0.0f), n(0.0f, 1.0f, 0.0f);
    const Vec3 r = reflect_dir(Vec3(0.0f, -1.0f, 0.0f), n);
    return local_color(v, RenderSettings{}, SampleId{}, p, p + v.epsilon * n, n, r, s.spheres[0].color, s.materials[0],
                       shadow_rays);
}

SpotLight spot(const Vec3& pos, const Vec3& dir, float outer_deg, float inner_deg, const Vec3& color) {
    const float k = 3.14159265358979f / 180.0f;
    SpotLight l{};
    l.position = pos;
    l.direction = glm::normalize(dir);
    l.cos_outer = std::cos(outer_deg * k);
    l.cos_inner = std::cos(inner_deg * k);
    l.color = color;
    return l;
}

void expect_vec(const Vec3& got, double x, double y, double z, double tol = 1e-5) {
    EXPECT_NEAR(got.x, x, tol);
    EXPECT_NEAR(got.y, y, tol);
    EXPECT_NEAR(got.z, z, tol);
}

}  // namespace

// Outer cone 60°, inner 30°: cos_outer = 0.5, cos_inner = √3/2 = 0.8660254. At 45° from the
// axis, c = √2/2 = 0.7071068, t = (0.7071068 − 0.5) / 0.3660254 = 0.5658351, t² = 0.3201694.
TEST(SpotLight, FalloffBetweenTheConesIsTSquared) {
    const SpotLight l = spot(Vec3(0.0f), Vec3(0.0f, -1.0f, 0.0f), 60.0f, 30.0f, Vec3(1.0f));
    const float s45 = std::sqrt(0.5f);
    EXPECT_NEAR(spot_factor(l, Vec3(s45, -s45, 0.0f)), 0.3201694, 1e-5);
    EXPECT_FLOAT_EQ(spot_factor(l, Vec3(0.0f, -1.0f, 0.0f)), 1.0f);  // on the axis
    const float k = 3.14159265358979f / 180.0f;
    EXPECT_FLOAT_EQ(spot_factor(l, Vec3(std::sin(20.0f * k), -std::cos(20.0f * k), 0.0f)), 1.0f);  // inner cone
    EXPECT_FLOAT_EQ(spot_factor(l, Vec3(std::sin(70.0f * k), -std::cos(70.0f * k), 0.0f)), 0.0f);  // outside
    EXPECT_FLOAT_EQ(spot_factor(l, Vec3(0.0f, 1.0f, 0.0f)), 0.0f);                                 // behind
    // 50°: c = 0.6427876, t = 0.1427876 / 0.3660254 = 0.3901030, t² = 0.1521803.
    EXPECT_NEAR(spot_factor(l, Vec3(std::sin(50.0f * k), -std::cos(50.0f * k), 0.0f)), 0.1521803, 1e-5);
}

TEST(SpotLight, EqualConesMakeAHardEdge) {
    const SpotLight l = spot(Vec3(0.0f), Vec3(0.0f, 0.0f, -1.0f), 30.0f, 30.0f, Vec3(1.0f));
    const float k = 3.14159265358979f / 180.0f;
    EXPECT_EQ(spot_factor(l, Vec3(std::sin(29.0f * k), 0.0f, -std::cos(29.0f * k))), 1.0f);
    EXPECT_EQ(spot_factor(l, Vec3(std::sin(31.0f * k), 0.0f, -std::cos(31.0f * k))), 0.0f);
    EXPECT_EQ(spot_factor(l, Vec3(std::nanf(""), 0.0f, 0.0f)), 0.0f);
}

// A spot light at (2, 3, 0) aimed straight down lights the sphere's top (0, 1, 0) from 45° off
// its axis (the way to the point is (−2, −2, 0)/2√2): f = 0.3201694 (above). L = (1, 1, 0)/√2,
// n·L = 0.7071068, so diffuse = C_o · f · 0.7071068 = (0.8, 0.5, 0.2) · 0.2263921.
TEST(SpotLight, ShadesAsAPointLightTimesItsFalloff) {
    Scene s = one_sphere();
    s.spot_lights.push_back(spot(Vec3(2.0f, 3.0f, 0.0f), Vec3(0.0f, -1.0f, 0.0f), 60.0f, 30.0f, Vec3(1.0f)));
    std::uint64_t rays = 0;
    expect_vec(shade_top(s, rays), 0.8 * 0.2263921, 0.5 * 0.2263921, 0.2 * 0.2263921);
    EXPECT_EQ(rays, 1u);
    // Turned away (axis up): the point is outside the cone, no shadow ray is spent on it.
    s.spot_lights[0].direction = Vec3(0.0f, 1.0f, 0.0f);
    rays = 0;
    expect_vec(shade_top(s, rays), 0.0, 0.0, 0.0);
    EXPECT_EQ(rays, 0u);
}

// A directional light travelling along (0, −1, −1)/√2: L = (0, 1, 1)/√2 everywhere, n·L =
// 0.7071068; the view straight down mirrors to R = (0, 1, 0), R·L = 0.7071068, and with
// k_s = 0.5, shininess 2 the specular term is 0.5 · 0.5 = 0.25. Color (0.8, 0.5, 0.2), C_L = 1:
// (0.5656854 + 0.25, 0.3535534 + 0.25, 0.1414214 + 0.25).
TEST(DirectionalLight, DiffuseAndSpecularFromOneDirection) {
    Scene s = one_sphere(0.5f, 2.0f);
    s.directional_lights.push_back(DirectionalLight{glm::normalize(Vec3(0.0f, -1.0f, -1.0f)), 0.0f, Vec3(1.0f), 0.0f});
    std::uint64_t rays = 0;
    expect_vec(shade_top(s, rays), 0.8156854, 0.6035534, 0.3914214);
    EXPECT_EQ(rays, 1u);
}

// The shadow ray of a light at infinity has no end: a blocker 1000 units away along −direction
// still shades the point, where a point light nearer than the blocker would not be blocked.
TEST(DirectionalLight, ABlockerFarAwayStillCastsAShadow) {
    Scene s = one_sphere();
    s.spheres.push_back(Sphere{Vec3(0.0f, 1001.0f, 0.0f), 5.0f, Vec3(1.0f), 0u});
    s.epsilon = scene_epsilon(s.spheres, s.triangles);
    s.directional_lights.push_back(DirectionalLight{Vec3(0.0f, -1.0f, 0.0f), 0.0f, Vec3(1.0f), 0.0f});
    std::uint64_t rays = 0;
    expect_vec(shade_top(s, rays), 0.0, 0.0, 0.0);
    EXPECT_EQ(rays, 1u);
    s.directional_lights.clear();
    s.lights.push_back(PointLight{Vec3(0.0f, 10.0f, 0.0f), Vec3(1.0f)});
    expect_vec(shade_top(s, rays), 0.8, 0.5, 0.2);
    // Light from below the surface adds nothing and costs no shadow ray.
    s.lights.clear();
    s.directional_lights.push_back(DirectionalLight{Vec3(0.0f, 1.0f, 0.0f), 0.0f, Vec3(1.0f), 0.0f});
    rays = 0;
    expect_vec(shade_top(s, rays), 0.0, 0.0, 0.0);
    EXPECT_EQ(rays, 0u);
}

namespace {

const std::string k_head =
    "scene file version 1.2\n<Camera>\nposition: 0, 0, 5\nlook at: 0, 0, 0\nup: 0, 1, 0\nfov: 40\n<end>\n"
    "<Screen>\nwidth: 8\nheight: 6\ndepth: 1\n<end>\n";

std::string error_of(const std::string& text) {
    try {
        parse_scene_text(text, "s.txt");
    } catch (const InputError& e) { return e.what(); }
    return "(no error)";
}

}  // namespace

TEST(SpotLightTags, ReadAndWrittenBack) {
    const Scene s = parse_scene_text(k_head +
                                         "<SpotLight>\nposition: 1, 2, 3\ndirection: 0, -2, 0\ncolor: 1, 0.5, 0\n"
                                         "angle: 60\ninner angle: 30\n<end>\n"
                                         "<SpotLight>\nposition: 0, 0, 0\ndirection: 1, 0, 0\ncolor: 1, 1, 1\n"
                                         "angle: 10\n<end>\n"
                                         "<DirectionalLight>\ndirection: 0, 0, -3\ncolor: 0.2, 0.3, 0.4\n<end>\n",
                                     "s.txt");
    ASSERT_EQ(s.spot_lights.size(), 2u);
    expect_vec(s.spot_lights[0].position, 1, 2, 3);
    expect_vec(s.spot_lights[0].direction, 0, -1, 0);
    EXPECT_NEAR(s.spot_lights[0].cos_outer, 0.5, 1e-6);
    EXPECT_NEAR(s.spot_lights[0].cos_inner, 0.8660254, 1e-6);
    EXPECT_EQ(s.spot_lights[1].cos_inner, s.spot_lights[1].cos_outer);  // no inner angle: a hard edge
    ASSERT_EQ(s.directional_lights.size(), 1u);
    expect_vec(s.directional_lights[0].direction, 0, 0, -1);
    expect_vec(s.directional_lights[0].color, 0.2, 0.3, 0.4);

    const Scene back = parse_scene_text(scene_to_text(s), "back.txt");
    ASSERT_EQ(back.spot_lights.size(), 2u);
    ASSERT_EQ(back.directional_lights.size(), 1u);
    EXPECT_NEAR(back.spot_lights[0].cos_outer, 0.5, 1e-6);
    EXPECT_NEAR(back.spot_lights[0].cos_inner, 0.8660254, 1e-6);
    EXPECT_EQ(back.spot_lights[1].cos_inner, back.spot_lights[1].cos_outer);
    expect_vec(back.directional_lights[0].direction, 0, 0, -1);
}

TEST(SpotLightTags, BadValuesAreErrorsOnTheirLine) {
    EXPECT_EQ(
        error_of(k_head + "<SpotLight>\nposition: 0, 0, 0\ndirection: 0, 0, 0\ncolor: 1, 1, 1\nangle: 10\n<end>\n"),
        "s.txt:15: spot light direction must be a non-zero vector, got 0, 0, 0");
    EXPECT_EQ(
        error_of(k_head + "<SpotLight>\nposition: 0, 0, 0\ndirection: 0, 0, 1\ncolor: 1, 1, 1\nangle: 95\n<end>\n"),
        "s.txt:17: spot light angle (degrees from the axis) must be in 0..90, got 95");
    EXPECT_EQ(error_of(k_head + "<SpotLight>\nposition: 0, 0, 0\ndirection: 0, 0, 1\ncolor: 1, 1, 1\nangle: 10\n"
                                "inner angle: 20\n<end>\n"),
              "s.txt:18: spot light inner angle must be <= angle (the outer cone), got '20' > '10'");
    EXPECT_EQ(error_of(k_head + "<SpotLight>\nposition: 0, 0, 0\ncolor: 1, 1, 1\nangle: 10\n<end>\n"),
              "s.txt:13: <SpotLight> is missing key 'direction' (required: position, direction, color, angle)");
    EXPECT_EQ(error_of(k_head + "<DirectionalLight>\ndirection: 0, -1, 0\ncolor: -1, 1, 1\n<end>\n"),
              "s.txt:15: directional light color components must be >= 0, got -1, 1, 1");
    std::string old = k_head;
    old.replace(old.find("1.2\n"), 4, "1.1\nNumber of lights: 1\nNumber of objects: 0\nNumber of materials: 0\n");
    old.erase(old.find("look at"), std::string("look at: 0, 0, 0\nup: 0, 1, 0\nfov: 40\n").size());
    old.insert(old.find("<end>"), "direction: 0, 0, -1\nup direction: 0, 1, 0\nright direction: 1, 0, 0\nzoom: 5\n");
    EXPECT_NE(error_of(old + "<DirectionalLight>\ndirection: 0, -1, 0\ncolor: 1, 1, 1\n<end>\n")
                  .find("; <DirectionalLight> needs 'scene file version 1.2'"),
              std::string::npos);
}
