// Embree oracle of the format 1.3 primitives (issue 15, item 4): each kind tessellated finely
// (bench/primitives_workload.hpp's tessellation at 512 segments around, vertices on the
// surface) and handed to Embree 3 as triangles; gpurt's analytic closest hit of the same random
// rays, through its BVH, against Embree's. Bound on the difference: a chord of n segments lies
// within the sagitta s = r (1 − cos(π/n)) of the curved surface, so where the ray meets the
// surface at angle θ from its normal, |t_gpurt − t_embree| ≤ 2 s / cos θ (+ float rounding); rays
// within 0.1 of grazing (cos θ < 0.1), where the silhouettes legitimately differ by up to the
// sagitta, are only counted and bounded (at most 1 % of the rays hit in one and not the other).
// Measured when written: no hit/miss disagreement in 5 × 20,000 rays.
#include "gpurt/cpu/bvh_builder.hpp"
#include "gpurt/intersect.hpp"
#include "gpurt/scene.hpp"

#include "embree_scene.hpp"
#include "primitives_workload.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace gpurt;

namespace {

void check_kind(ShapeDesc d, float sagitta, std::uint32_t seed) {
    Scene s;
    Material m{};
    m.refraction = 1.0f;
    s.materials.push_back(m);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int i = 0; i < 20; ++i) {  // 20 copies in random placements
        d.position = Vec3(4 * u(rng), 4 * u(rng), 4 * u(rng));
        d.rotation_deg = Vec3(180 * u(rng), 180 * u(rng), 180 * u(rng));
        d.scale = Vec3(1.0f + 0.25f * u(rng));  // uniform: the sagitta bound scales with it
        ASSERT_EQ(add_shape(s, d), nullptr);
    }
    s.epsilon = scene_epsilon(s);
    std::vector<Triangle> tris;
    for (const Shape& sh : s.shapes) bench::tessellate_shape(sh, 512, tris);
    build_scene_bvh(s);
    const SceneView v = make_view(s);
    RTCDevice dev = test::new_embree_device("threads=1");
    ASSERT_NE(dev, nullptr);
    {
        test::EmbreeScene es(dev, RTC_SCENE_FLAG_ROBUST, RTC_BUILD_QUALITY_HIGH);
        es.attach_triangles(tris);
        es.commit();
        int grazing = 0, disagree = 0, compared = 0;
        const int rays = 20000;
        for (int i = 0; i < rays; ++i) {
            const Vec3 o(8 * u(rng), 8 * u(rng), 8 * u(rng));
            const Vec3 target(4 * u(rng), 4 * u(rng), 4 * u(rng));
            if (glm::length(target - o) < 1e-3f) continue;
            const Ray r{o, 0.0f, glm::normalize(target - o), infinity_f()};
            const Hit a = closest_hit(v, r);
            const Hit e = es.closest(r);
            if (a.found() != e.found()) {
                ++disagree;
                continue;
            }
            if (!a.found()) continue;
            const SurfacePoint p = surface_at(v, r, a);
            const float c = std::fabs(glm::dot(p.normal, r.dir));
            if (c < 0.1f) {
                ++grazing;
                continue;
            }
            ++compared;
            // plus float rounding at the scene's scale (coordinates up to ~8: ulps of ~1e-6)
            EXPECT_LE(std::fabs(a.t - e.t), 2.0f * 1.25f * sagitta / c + 1e-5f * (a.t + glm::length(o)))
                << "kind " << d.kind << " ray " << i << " cos " << c;
        }
        std::printf("[embree-prim] kind %u: %d compared, %d grazing, %d hit/miss disagreements of %d rays\n", d.kind,
                    compared, grazing, disagree, rays);
        EXPECT_LE(disagree, rays / 100);
        EXPECT_GT(compared, rays / 20);
    }
    rtcReleaseDevice(dev);
}

float sag(float r) { return r * (1.0f - std::cos(3.14159265f / 512.0f)); }

}  // namespace

TEST(EmbreePrimitives, Box) {
    ShapeDesc d;
    d.kind = k_shape_kind_box;
    d.v[0] = Vec3(-0.5f, -0.3f, -0.4f);
    d.v[1] = Vec3(0.5f, 0.3f, 0.4f);
    check_kind(d, 0.0f, 1);
}

TEST(EmbreePrimitives, Cylinder) {
    ShapeDesc d;
    d.kind = k_shape_kind_cylinder;
    d.n[0] = 0.5f;
    d.n[2] = 1.0f;
    d.on_off = 1;
    check_kind(d, sag(0.5f), 2);
}

TEST(EmbreePrimitives, OpenCone) {
    ShapeDesc d;
    d.kind = k_shape_kind_cone;
    d.n[0] = 0.6f;
    d.n[1] = 0.2f;
    d.n[2] = 1.0f;
    d.on_off = 0;
    check_kind(d, sag(0.6f), 3);
}

TEST(EmbreePrimitives, Disc) {
    ShapeDesc d;
    d.kind = k_shape_kind_disc;
    d.n[0] = 0.6f;
    d.n[1] = 0.2f;
    check_kind(d, sag(0.6f), 4);
}

TEST(EmbreePrimitives, Torus) {
    ShapeDesc d;
    d.kind = k_shape_kind_torus;
    d.n[0] = 0.6f;
    d.n[1] = 0.2f;
    // the tube at 256 steps around it, the ring at 512: the larger sagitta of the two
    check_kind(
        d, (0.6f + 0.2f) * (1.0f - std::cos(3.14159265f / 512.0f)) + 0.2f * (1.0f - std::cos(3.14159265f / 256.0f)), 5);
}
