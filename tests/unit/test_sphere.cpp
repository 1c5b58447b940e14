// Unit tests of the sphere test of thesis §2.2.2 (include/gpurt/sphere.hpp): every case of
// SPEC §2, each with t computed by hand.
#include "gpurt/sphere.hpp"

#include "random_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace gpurt;

namespace {

Ray ray(Vec3 o, Vec3 d, float t_min = 0.0f, float t_max = infinity_f()) {
    return Ray{o, t_min, glm::normalize(d), t_max};
}

constexpr float k_sentinel = -12345.0f;

}  // namespace

TEST(Sphere, OriginOutsideHitsNearRoot) {
    // V = (0,0,10), t_c = 10, t_h² = 4 − 100 + 100 = 4: t = t_c − t_h = 8.
    float t = k_sentinel;
    ASSERT_TRUE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}), Vec3(0.0f), 2.0f, t));
    EXPECT_FLOAT_EQ(t, 8.0f);
}

TEST(Sphere, OriginOutsideObliqueMatchesQuadratic) {
    // Off-axis: the ray from (1,0,-10) along +z meets x² + z² = 4 at z = −√3, so t = 10 − √3.
    float t = k_sentinel;
    ASSERT_TRUE(intersect_sphere(ray({1, 0, -10}, {0, 0, 1}), Vec3(0.0f), 2.0f, t));
    EXPECT_NEAR(t, 10.0 - std::sqrt(3.0), 1e-5);
}

TEST(Sphere, OriginInsideHitsFarRoot) {
    float t = k_sentinel;
    ASSERT_TRUE(intersect_sphere(ray({0, 0, 0}, {0, 0, 1}), Vec3(0.0f), 2.0f, t));
    EXPECT_FLOAT_EQ(t, 2.0f);  // t_c = 0, t_h = 2: t_c + t_h
    // Off-centre inside: from (0, 0.5, 0) along +x, x² = 4 − 0.25.
    ASSERT_TRUE(intersect_sphere(ray({0, 0.5f, 0}, {1, 0, 0}), Vec3(0.0f), 2.0f, t));
    EXPECT_NEAR(t, std::sqrt(3.75), 1e-6);
    // Inside, looking away from the centre: t_c < 0 but t_c + t_h > 0.
    ASSERT_TRUE(intersect_sphere(ray({0, 0, 1}, {0, 0, 1}), Vec3(0.0f), 2.0f, t));
    EXPECT_FLOAT_EQ(t, 1.0f);
}

TEST(Sphere, TangentRayHitsOnce) {
    // V = (−2, 0, 10): t_h² = 4 − 104 + 100 = 0 exactly, so t = t_c = 10.
    float t = k_sentinel;
    ASSERT_TRUE(intersect_sphere(ray({2, 0, -10}, {0, 0, 1}), Vec3(0.0f), 2.0f, t));
    EXPECT_FLOAT_EQ(t, 10.0f);
}

TEST(Sphere, RayMissingTheSphere) {
    float t = k_sentinel;
    EXPECT_FALSE(intersect_sphere(ray({3, 0, -10}, {0, 0, 1}), Vec3(0.0f), 2.0f, t));
    EXPECT_FALSE(intersect_sphere(ray({2.001f, 0, -10}, {0, 0, 1}), Vec3(0.0f), 2.0f, t));
    EXPECT_EQ(t, k_sentinel) << "a miss leaves t_out alone";
}

TEST(Sphere, SphereBehindTheRayIsAMiss) {
    float t = k_sentinel;
    EXPECT_FALSE(intersect_sphere(ray({0, 0, 0}, {0, 0, 1}), Vec3(0, 0, -20), 2.0f, t));
    EXPECT_FALSE(intersect_sphere(ray({0, 0, 0}, {0, 0, 1}), Vec3(0, 0.5f, -3), 2.0f, t));
    EXPECT_EQ(t, k_sentinel);
}

TEST(Sphere, TMinWindowSkipsNearRoot) {
    float t = k_sentinel;
    // Roots 8 and 12; with t_min = 9 the far one is the hit.
    ASSERT_TRUE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 9.0f), Vec3(0.0f), 2.0f, t));
    EXPECT_FLOAT_EQ(t, 12.0f);
    // t_min beyond both roots: miss. Interval is open: t_min = 12 excludes the far root.
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 13.0f), Vec3(0.0f), 2.0f, t));
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 12.0f), Vec3(0.0f), 2.0f, t));
    // t_min = 8 (the near root itself) is excluded, so the far root is found.
    ASSERT_TRUE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 8.0f), Vec3(0.0f), 2.0f, t));
    EXPECT_FLOAT_EQ(t, 12.0f);
}

TEST(Sphere, TMaxWindow) {
    float t = k_sentinel;
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 0.0f, 7.0f), Vec3(0.0f), 2.0f, t));
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 0.0f, 8.0f), Vec3(0.0f), 2.0f, t));  // open
    EXPECT_EQ(t, k_sentinel);
    ASSERT_TRUE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 0.0f, 8.5f), Vec3(0.0f), 2.0f, t));
    EXPECT_FLOAT_EQ(t, 8.0f);
    // Near root below t_min, far root above t_max: miss.
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, 9.0f, 11.0f), Vec3(0.0f), 2.0f, t));
}

TEST(Sphere, NaNInputIsAMiss) {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    float t = k_sentinel;
    EXPECT_FALSE(intersect_sphere(Ray{Vec3(nan, 0, -10), 0.0f, Vec3(0, 0, 1), infinity_f()}, Vec3(0.0f), 2.0f, t));
    EXPECT_FALSE(intersect_sphere(Ray{Vec3(0, 0, -10), 0.0f, Vec3(0, nan, 1), infinity_f()}, Vec3(0.0f), 2.0f, t));
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}), Vec3(0.0f, nan, 0.0f), 2.0f, t));
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}), Vec3(0.0f), nan, t));
    EXPECT_FALSE(intersect_sphere(ray({0, 0, -10}, {0, 0, 1}, nan), Vec3(0.0f), 2.0f, t));
    EXPECT_EQ(t, k_sentinel);
}

TEST(Sphere, NormalIsOutwardUnit) {
    const Sphere s{Vec3(1.0f, 2.0f, 3.0f), 2.0f, Vec3(1.0f), 0u};
    EXPECT_EQ(sphere_normal(s, Vec3(3.0f, 2.0f, 3.0f)), Vec3(1.0f, 0.0f, 0.0f));
    EXPECT_EQ(sphere_normal(s, Vec3(1.0f, 2.0f, 1.0f)), Vec3(0.0f, 0.0f, -1.0f));
}

TEST(Sphere, RandomRaysMatchDoublePrecisionQuadratic) {
    // |O + tD − S|² = r² solved in double with the textbook quadratic, a different formula
    // from the thesis's geometric one.
    test::Rng rng(7);
    int hits = 0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3 c = rng.in_box(-5.0f, 5.0f);
        const float r = rng.uniform(0.1f, 3.0f);
        const Vec3 o = rng.in_box(-8.0f, 8.0f);
        // Half the rays aim near the sphere so that there are many hits.
        const Vec3 aim = (i % 2) ? c + r * 1.2f * rng.unit_vector() : o + rng.unit_vector();
        if (glm::length(aim - o) < 1e-3f) continue;
        const Vec3 d = glm::normalize(aim - o);
        const Ray ry{o, 0.0f, d, infinity_f()};
        double oc[3], dd[3];
        for (int k = 0; k < 3; ++k) {
            oc[k] = double(o[k]) - double(c[k]);
            dd[k] = double(d[k]);
        }
        const double b = oc[0] * dd[0] + oc[1] * dd[1] + oc[2] * dd[2];
        const double cc = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - double(r) * r;
        const double disc = b * b - cc;
        double expect = -1.0;
        if (disc >= 0.0) {
            const double t0 = -b - std::sqrt(disc), t1 = -b + std::sqrt(disc);
            expect = t0 > 0.0 ? t0 : (t1 > 0.0 ? t1 : -1.0);
        }
        float t = k_sentinel;
        const bool hit = intersect_sphere(ry, c, r, t);
        // Skip the knife-edge cases (grazing, or origin on the surface) where float rounding
        // may legitimately decide either way.
        if (std::fabs(disc) < 1e-3 || std::fabs(cc) < 1e-3) continue;
        ASSERT_EQ(hit, expect > 0.0) << "ray " << i;
        if (hit) {
            ++hits;
            EXPECT_NEAR(t, expect, 1e-4 * std::max(1.0, expect)) << "ray " << i;
        }
    }
    EXPECT_GT(hits, 3000);
}
