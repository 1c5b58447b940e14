// Unit tests of the version 1.2 features of the core (SPEC §8), each against numbers worked
// out by hand: the hash, the look-at camera, Schlick's Fresnel, an area light half hidden, a
// filtered shadow through glass, a texel lookup at a corner, the checker's parity, Beer–Lambert
// through a sphere, interpolated vertex normals.
#include "gpurt/camera.hpp"
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/pixel.hpp"
#include "gpurt/scene.hpp"
#include "gpurt/trace.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gpurt;

namespace {

void expect_vec(const Vec3& got, double x, double y, double z, double tol = 1e-5) {
    EXPECT_NEAR(got.x, x, tol);
    EXPECT_NEAR(got.y, y, tol);
    EXPECT_NEAR(got.z, z, tol);
}

Ray ray(const Vec3& o, const Vec3& d) { return Ray{o, 0.0f, glm::normalize(d), infinity_f()}; }

}  // namespace

// h and rnd of SPEC §8.1, values computed apart (by hand-written Python of the formula).
TEST(Features12, HashFirstValues) {
    EXPECT_EQ(hash_u32(0u), 0u);
    EXPECT_EQ(hash_u32(1u), 0x688990c0u);
    EXPECT_EQ(hash_u32(2u), 0xd1132181u);
    EXPECT_EQ(rnd(0u, 0u, 0u, 0u, 0u), 0.0f);
    EXPECT_FLOAT_EQ(rnd(0u, 1u, 0u, 0u, 0u), 0.3033614158630371f);
    EXPECT_FLOAT_EQ(rnd(7u, 3u, 5u, 2u, 1u), 0.6290766596794128f);
}

// SPEC §8.0: fov 90° at 100 px high is zoom 50; d, r = d × up, u = r × d.
TEST(Features12, LookAtCamera) {
    Camera c{};
    ASSERT_EQ(look_at_camera(Vec3(0.0f), Vec3(0, 0, -1), Vec3(0, 2, 0), 90.0f, 100, 100, c), LookAtError::ok);
    EXPECT_NEAR(c.zoom, 50.0f, 1e-4);
    expect_vec(c.dir, 0, 0, -1);
    expect_vec(c.right, 1, 0, 0);
    expect_vec(c.up, 0, 1, 0);
    // An up vector that is not perpendicular is fine: it only picks the plane.
    ASSERT_EQ(look_at_camera(Vec3(0.0f), Vec3(0, 0, -1), Vec3(0, 1, -1), 60.0f, 64, 32, c), LookAtError::ok);
    expect_vec(c.up, 0, 1, 0);
    EXPECT_NEAR(c.zoom, 16.0 / std::tan(30.0 * M_PI / 180.0), 1e-4);
    EXPECT_EQ(look_at_camera(Vec3(1.0f), Vec3(1.0f), Vec3(0, 1, 0), 60.0f, 8, 8, c), LookAtError::same_point);
    EXPECT_EQ(look_at_camera(Vec3(0.0f), Vec3(0, 0, -1), Vec3(0, 1, 0), 180.0f, 8, 8, c), LookAtError::bad_fov);
    EXPECT_EQ(look_at_camera(Vec3(0.0f), Vec3(0, 0, -1), Vec3(0, 0, 3), 60.0f, 8, 8, c), LookAtError::up_parallel);
    // The override keeps a camera that nothing overrides, and --fov alone keeps the view.
    Camera moved{};
    CameraOverride o;
    o.has_fov = true;
    o.fov_degrees = 90.0f;
    ASSERT_EQ(apply_camera_override(c = Camera{Vec3(0, 0, 5), 10.0f, Vec3(0, 0, -1), 20, Vec3(0, 1, 0), 20,
                                               Vec3(1, 0, 0), 0.0f},
                                    o, moved),
              LookAtError::ok);
    EXPECT_NEAR(moved.zoom, 10.0f, 1e-4);  // H/2 / tan(45°)
    expect_vec(moved.position, 0, 0, 5);
    expect_vec(moved.dir, 0, 0, -1);
    EXPECT_NEAR(vertical_fov_degrees(moved), 90.0f, 1e-3);
}

// SPEC §8.6: R0 = ((1 − 1.5)/(1 + 1.5))² = 0.04 at normal incidence, from either side; at the
// critical angle of glass (cos θ = √5/3 inside) and beyond it, F = 1.
TEST(Features12, FresnelAtZeroAndCriticalAngle) {
    EXPECT_NEAR(fresnel_schlick(1.0f, 1.5f, 1.0f), 0.04f, 1e-6);
    EXPECT_NEAR(fresnel_schlick(1.5f, 1.0f, 1.0f), 0.04f, 1e-6);
    EXPECT_NEAR(fresnel_schlick(1.5f, 1.0f, std::sqrt(5.0f) / 3.0f), 1.0f, 2e-3);
    EXPECT_EQ(fresnel_schlick(1.5f, 1.0f, 0.5f), 1.0f);
    // c = 0.5 entering: F = 0.04 + 0.96 · 0.5⁵ = 0.07.
    EXPECT_NEAR(fresnel_schlick(1.0f, 1.5f, 0.5f), 0.07f, 1e-6);
}

// A Fresnel glass pane seen head-on in front of a white background, a black wall behind the
// eye: the refracted branch keeps 1 − 0.04 of the light, the mirror branch sees the wall.
TEST(Features12, FresnelGlassPaneHeadOn) {
    Scene s;
    Material glass{1.0f, 0.0f, 0.0f, 1.5f, 1.0f};
    glass.flags = k_material_fresnel;
    s.materials.push_back(glass);
    s.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});  // black, opaque
    Triangle pane{};
    pane.a = Vec3(-5, -5, 0);
    pane.b = Vec3(5, -5, 0);
    pane.c = Vec3(0, 5, 0);
    pane.material = 0;
    Triangle wall = pane;
    wall.a.z = wall.b.z = wall.c.z = -20.0f;
    wall.material = 1;
    s.triangles = {pane, wall};
    s.epsilon = scene_epsilon(s.spheres, s.triangles);
    s.settings.depth = 1;
    s.settings.background = Vec3(1.0f);
    RayCounts counts{};
    const Vec3 c = trace_tree(make_view(s), s.settings, ray(Vec3(0, 0, -10), Vec3(0, 0, 1)), counts);
    expect_vec(c, 0.96, 0.96, 0.96, 1e-5);
    EXPECT_EQ(counts.reflection, 1u);
    EXPECT_EQ(counts.refraction, 1u);
    // Without Fresnel the whole transparency passes.
    s.materials[0].flags = 0;
    expect_vec(trace_tree(make_view(s), s.settings, ray(Vec3(0, 0, -10), Vec3(0, 0, 1)), counts), 1, 1, 1, 1e-5);
}

namespace {

/// A point P = 0 facing +y under a 2 × 1 area light whose two samples lie at x = −0.5 and
/// x = +0.5, height 10; a small sphere at y = 5 hides the x = +0.5 sample only.
Scene penumbra_scene(float occluder_transparency) {
    Scene s;
    s.spheres.push_back(Sphere{Vec3(0.25f, 5.0f, 0.0f), 0.1f, Vec3(1.0f), 0u});
    s.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, occluder_transparency});
    AreaLight l{};
    l.corner = Vec3(-1.0f, 10.0f, -0.5f);
    l.edge1 = Vec3(2.0f, 0.0f, 0.0f);
    l.edge2 = Vec3(0.0f, 0.0f, 1.0f);
    l.n1 = 2;
    l.n2 = 1;
    l.color = Vec3(2.0f);  // each sample 1.0
    s.area_lights.push_back(l);
    s.epsilon = 1e-5f;
    return s;
}

Vec3 shade_origin(const Scene& s, const RenderSettings& rs, std::uint64_t& shadow_rays) {
    const Vec3 p(0.0f), n(0.0f, 1.0f, 0.0f);
    return local_color(make_view(s), rs, SampleId{}, p, p + s.epsilon * n, n, reflect_dir(Vec3(0, -1, 0), n),
                       Vec3(0.5f), Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f}, shadow_rays);
}

}  // namespace

// SPEC §8.3: the area light shades as its two point lights of color 2/2; one is hidden, so the
// point gets exactly the unhidden one's diffuse 0.5 · 1 · n·L, n·L = 10/√100.25. Two shadow
// rays: n samples cost n shadow rays.
TEST(Features12, AreaLightHalfInPenumbra) {
    const Scene s = penumbra_scene(0.0f);
    std::uint64_t shadow_rays = 0;
    const Vec3 c = shade_origin(s, RenderSettings{}, shadow_rays);
    const double nl = 10.0 / std::sqrt(100.25);
    expect_vec(c, 0.5 * nl, 0.5 * nl, 0.5 * nl, 1e-6);
    EXPECT_EQ(shadow_rays, 2u);
    // The sample points themselves: grid centres (u + 0.5)/n1 of edge1.
    expect_vec(area_light_point(s.area_lights[0], 0u, SampleId{}, 0, 0), -0.5, 10, 0);
    expect_vec(area_light_point(s.area_lights[0], 0u, SampleId{}, 1, 0), 0.5, 10, 0);
    // Jittered: ξu = rnd(i, j, s, 2 + 2q) − 0.5 for q = u·n2 + v.
    AreaLight j = s.area_lights[0];
    j.jitter = 1;
    const Vec3 q1 = area_light_point(j, 7u, SampleId{3, 5, 2}, 1, 0);
    const float xu = rnd(7u, 3u, 5u, 2u, 4u) - 0.5f;
    EXPECT_NEAR(q1.x, -1.0f + 2.0f * (1.5f + xu) / 2.0f, 1e-6);
}

// SPEC §8.6 filtered shadows: the hidden sample's shadow ray crosses the sphere twice, so it
// passes τ² = 0.25 of the light; hard shadows (the default) still block it whole.
TEST(Features12, FilteredShadowThroughGlassSphere) {
    const Scene s = penumbra_scene(0.5f);
    std::uint64_t shadow_rays = 0;
    const double nl_a = 10.0 / std::sqrt(100.25);  // both samples have |x| = 0.5
    expect_vec(shade_origin(s, RenderSettings{}, shadow_rays), 0.5 * nl_a, 0.5 * nl_a, 0.5 * nl_a, 1e-6);
    RenderSettings filtered;
    filtered.filtered_shadows = true;
    const double want = 0.5 * nl_a * (1.0 + 0.25);
    expect_vec(shade_origin(s, filtered, shadow_rays), want, want, want, 1e-6);
    // Transmittance directly: through the whole sphere τ², from its inside out τ.
    const SceneView v = make_view(s);
    EXPECT_NEAR(transmittance(v, Ray{Vec3(0.25f, 0, 0), 0.0f, Vec3(0, 1, 0), 10.0f}), 0.25f, 1e-7);
    EXPECT_NEAR(transmittance(v, Ray{Vec3(0.25f, 5, 0), 0.0f, Vec3(0, 1, 0), 10.0f}), 0.5f, 1e-7);
    EXPECT_NEAR(transmittance(v, Ray{Vec3(0.25f, 0, 0), 0.0f, Vec3(0, 1, 0), 4.0f}), 1.0f, 1e-7);
}

// A BVH over one primitive: its root holds the one leaf twice (bvh.hpp), and each walk (the
// binary one, the host's wide one) must still count the primitive's crossings once, as the
// brute force does (they counted τ⁴ for the sphere and τ² for the triangle before 2026-12-25:
// a glass sphere over a format 1.3 plane, whose BVH holds the sphere alone, cast that shadow).
TEST(Features12, FilteredShadowThroughTheOnlyPrimitiveOfABvh) {
    Scene sphere = penumbra_scene(0.5f);
    Scene triangle;
    Triangle t{};
    t.a = Vec3(-1, 5, -1);
    t.b = Vec3(1, 5, -1);
    t.c = Vec3(0, 5, 1);
    t.color = Vec3(1.0f);
    triangle.triangles.push_back(t);
    triangle.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.5f});
    const Ray up{Vec3(0.25f, 0, 0), 0.0f, Vec3(0, 1, 0), 10.0f};
    for (Scene* s : {&sphere, &triangle}) {
        const float brute = transmittance(make_view(*s), up);
        EXPECT_NEAR(brute, s == &sphere ? 0.25f : 0.5f, 1e-7);
        for (const bool wide : {false, true}) {
            BvhBuildOptions opt;
            opt.host_wide = wide;
            build_scene_bvh(*s, opt);
            ASSERT_GT(s->bvh.nodes.size(), 0u);
            EXPECT_FLOAT_EQ(transmittance(make_view(*s), up), brute) << (wide ? "wide walk" : "binary walk");
            EXPECT_EQ(closest_hit(make_view(*s), up).prim, 0u);
            EXPECT_TRUE(occluded(make_view(*s), up));
        }
    }
}

// SPEC §8.5 bilinear lookup with wrap on a 2 × 2 texture (row 0 at the top: A B / C D).
TEST(Features12, TexelLookupAtCorner) {
    const Vec3 texels[4] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)};
    const Texture t{2, 2, 0, 0};
    // (u, v) = (0, 1) is the top-left corner: x = y = −0.5, so texels −1 ≡ 1 and 0 on both
    // axes with weights ½: the mean of all four.
    expect_vec(sample_texture(t, texels, 0.0f, 1.0f), 0.5, 0.5, 0.5);
    expect_vec(sample_texture(t, texels, 1.0f, 0.0f), 0.5, 0.5, 0.5);  // bottom-right: the same four
    // The centre of texel A: x = 0.25·2 − 0.5 = 0, y = 0.25·2 − 0.5 = 0.
    expect_vec(sample_texture(t, texels, 0.25f, 0.75f), 1, 0, 0);
    // Half-way between A and B.
    expect_vec(sample_texture(t, texels, 0.5f, 0.75f), 0.5, 0.5, 0);
    // The image repeats: u + 3 is u.
    expect_vec(sample_texture(t, texels, 3.25f, 0.75f), 1, 0, 0);
    expect_vec(sample_texture(t, texels, -0.75f, -1.25f), 1, 0, 0);
    // sRGB decoding (the reader decodes texels once): 0.5 → 0.214041.
    EXPECT_NEAR(srgb_decode(0.5f), 0.2140411f, 1e-6);
    EXPECT_NEAR(srgb_decode(0.04f), 0.04f / 12.92f, 1e-8);
}

// SPEC §8.4: ⌊x/f⌋ + ⌊y/f⌋ + ⌊z/f⌋ even → own color, odd → checker color; negative cells too.
TEST(Features12, CheckerParity) {
    Material m{1.0f, 0.0f, 0.0f, 1.0f, 0.0f};
    m.checker_size = 2.0f;
    m.checker = Vec3(1, 0, 0);
    const Vec3 own(0, 0, 1);
    expect_vec(checker_color(m, own, Vec3(1, 1, 1)), 0, 0, 1);      // 0 + 0 + 0
    expect_vec(checker_color(m, own, Vec3(3, 1, 1)), 1, 0, 0);      // 1 + 0 + 0
    expect_vec(checker_color(m, own, Vec3(-1, 1, 1)), 1, 0, 0);     // −1 + 0 + 0
    expect_vec(checker_color(m, own, Vec3(-3, 1, 1)), 0, 0, 1);     // −2
    expect_vec(checker_color(m, own, Vec3(-1, -1, 1)), 0, 0, 1);    // −2
    expect_vec(checker_color(m, own, Vec3(2.5f, 2.5f, 2.5f)), 1, 0, 0);  // 3
    m.checker_size = 0.0f;
    expect_vec(checker_color(m, own, Vec3(3, 1, 1)), 0, 0, 1);  // no checker
}

// SPEC §8.6 Beer–Lambert: a ray through a non-bending sphere of radius 1 travels 2 inside and
// is dimmed by exp(−2σ) per channel; absorption 0 dims nothing.
TEST(Features12, AbsorptionThroughSphere) {
    Scene s;
    Material glass{1.0f, 0.0f, 0.0f, 1.0f, 1.0f};
    glass.absorption = Vec3(1.0f, 0.0f, 0.5f);
    s.materials.push_back(glass);
    s.spheres.push_back(Sphere{Vec3(0.0f), 1.0f, Vec3(1.0f), 0u});
    s.epsilon = scene_epsilon(s.spheres, s.triangles);
    s.settings.depth = 2;
    s.settings.background = Vec3(1.0f);
    RayCounts counts{};
    const Vec3 c = trace_tree(make_view(s), s.settings, ray(Vec3(0, 0, -5), Vec3(0, 0, 1)), counts);
    expect_vec(c, std::exp(-2.0), 1.0, std::exp(-1.0), 1e-3);
    EXPECT_EQ(counts.refraction, 2u);
}

// SPEC §8.5: N_s = normalize((1−β−γ)n_A + βn_B + γn_C) at the hit, and the hit's barycentrics
// come from the triangle test; a textured triangle takes its color from the texture.
TEST(Features12, InterpolatedNormalAndTextureAtHit) {
    Scene s;
    s.materials.push_back(Material{1.0f, 0.0f, 0.0f, 1.0f, 0.0f});
    Triangle t{};
    t.a = Vec3(0, 0, 0);
    t.b = Vec3(1, 0, 0);
    t.c = Vec3(0, 1, 0);
    t.color = Vec3(0.3f);
    t.shading = 1;
    s.triangles.push_back(t);
    TriangleShading sh{};
    const float r = 1.0f / std::sqrt(2.0f);
    sh.na = Vec3(0, 0, 1);
    sh.nb = Vec3(r, 0, r);
    sh.nc = Vec3(0, 0, 1);
    sh.flags = k_shade_normals | k_shade_uv;
    sh.texture = 0;
    sh.ua = 0.25f, sh.va = 0.75f;  // A at texel (0, 0)'s centre
    sh.ub = 0.75f, sh.vb = 0.75f;  // B at texel (1, 0)'s centre
    sh.uc = 0.25f, sh.vc = 0.25f;  // C at texel (0, 1)'s centre
    s.triangle_shading.push_back(sh);
    s.textures.push_back(Texture{2, 2, 0, 0});
    s.texels = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)};
    s.epsilon = scene_epsilon(s.spheres, s.triangles);
    const SceneView v = make_view(s);
    const Ray rr = ray(Vec3(0.5f, 0.25f, 2.0f), Vec3(0, 0, -1));
    const Hit h = closest_hit(v, rr);
    ASSERT_TRUE(h.found());
    const SurfacePoint p = surface_at(v, rr, h);
    // β = 0.5, γ = 0.25: N_s ∝ 0.25·(0,0,1) + 0.5·(r,0,r) + 0.25·(0,0,1) = (0.5r, 0, 0.5 + 0.5r).
    const double nx = 0.5 / std::sqrt(2.0), nz = 0.5 + 0.5 / std::sqrt(2.0), l = std::hypot(nx, nz);
    expect_vec(p.shading_normal, nx / l, 0, nz / l, 1e-5);
    expect_vec(p.normal, 0, 0, 1);
    // uv = 0.25·(0.25, 0.75) + 0.5·(0.75, 0.75) + 0.25·(0.25, 0.25) = (0.5, 0.625): x = 0.5,
    // y = 0.25: texel row 0 between A and B (¾) and row 1 between C and D (¼).
    EXPECT_TRUE(p.textured);
    const Vec3 top(0.5f, 0.5f, 0.0f), bottom(0.5f, 0.5f, 1.0f);
    const Vec3 want = 0.75f * top + 0.25f * bottom;
    expect_vec(p.color, want.x, want.y, want.z, 1e-5);
}

// SPEC §8.2: a ray that hits nothing is the background, on every level; shadow rays are not.
TEST(Features12, BackgroundOnMisses) {
    Scene s;
    s.materials.push_back(Material{1.0f, 0.0f, 0.5f, 1.0f, 0.0f});  // half mirror, black
    s.spheres.push_back(Sphere{Vec3(0.0f), 1.0f, Vec3(0.0f), 0u});
    s.epsilon = scene_epsilon(s.spheres, s.triangles);
    s.settings.background = Vec3(0.2f, 0.4f, 0.6f);
    s.settings.depth = 1;
    RayCounts counts{};
    expect_vec(trace_tree(make_view(s), s.settings, ray(Vec3(0, 5, -5), Vec3(0, 0, 1)), counts), 0.2, 0.4, 0.6);
    // The mirror sends the ray back: 0.5 of the background.
    expect_vec(trace_tree(make_view(s), s.settings, ray(Vec3(0, 0, -5), Vec3(0, 0, 1)), counts), 0.1, 0.2, 0.3);
}

// Edge cases a legal file can reach (review): a checker whose x/f overflows to infinity, a
// texture coordinate far outside [0, 1], a shadow ray tangent to a glass sphere.
TEST(Features12, EdgeCasesStayDefined) {
    Material m{1.0f, 0.0f, 0.0f, 1.0f, 0.0f};
    m.checker_size = 1e-30f;
    m.checker = Vec3(1, 0, 0);
    // x/f = inf: fmod(inf, 2) is NaN, which counts as odd; y/f and z/f are even integers.
    expect_vec(checker_color(m, Vec3(0, 0, 1), Vec3(1e9f, 0.0f, 0.0f)), 1, 0, 0);
    const Vec3 texels[4] = {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)};
    const Texture t{2, 2, 0, 0};
    const Vec3 far = sample_texture(t, texels, 1e30f + 0.25f, 0.75f);  // 1e30 + 0.25 is 1e30: u ≡ 0
    const Vec3 near = sample_texture(t, texels, 0.0f, 0.75f);
    expect_vec(far, near.x, near.y, near.z);
    EXPECT_TRUE(std::isfinite(sample_texture(t, texels, 3.0e38f, -3.0e38f).x));
    // Tangent to a sphere: one crossing (τ, not τ²).
    EXPECT_EQ(sphere_crossings(Ray{Vec3(-5, 1, 0), 0.0f, Vec3(1, 0, 0), 10.0f}, Vec3(0.0f), 1.0f), 1);
    EXPECT_EQ(sphere_crossings(Ray{Vec3(-5, 0, 0), 0.0f, Vec3(1, 0, 0), 10.0f}, Vec3(0.0f), 1.0f), 2);
}
