// Unit tests of reflection (§2.3.1) and refraction (§2.3.2) in include/gpurt/refraction.hpp.
// Refraction is checked against Snell's law written with angles (atan2/asin in double),
// not against the vector formula the header uses.
#include "gpurt/refraction.hpp"

#include "random_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace gpurt;

namespace {

constexpr double k_pi = 3.14159265358979323846;

double angle_between(const Vec3& a, const Vec3& b) {
    const double cx = double(a.y) * b.z - double(a.z) * b.y;
    const double cy = double(a.z) * b.x - double(a.x) * b.z;
    const double cz = double(a.x) * b.y - double(a.y) * b.x;
    const double s = std::sqrt(cx * cx + cy * cy + cz * cz);
    const double c = double(a.x) * b.x + double(a.y) * b.y + double(a.z) * b.z;
    return std::atan2(s, c);
}

/// A unit direction making angle `theta` with −n, in the plane spanned by n and `side`.
Vec3 incident(const Vec3& n, const Vec3& side, double theta) {
    return glm::normalize(static_cast<float>(std::sin(theta)) * side - static_cast<float>(std::cos(theta)) * n);
}

}  // namespace

TEST(Reflection, FacingNormalFacesTheRay) {
    const Vec3 N(0.0f, 1.0f, 0.0f);
    EXPECT_EQ(facing_normal(N, Vec3(0.0f, -1.0f, 0.0f)), N);
    EXPECT_EQ(facing_normal(N, Vec3(0.6f, 0.8f, 0.0f)), -N);
}

TEST(Reflection, MirrorDirection) {
    const Vec3 n(0.0f, 0.0f, 1.0f);
    const Vec3 d = glm::normalize(Vec3(1.0f, 2.0f, -3.0f));
    const Vec3 r = reflect_dir(d, n);
    EXPECT_FLOAT_EQ(r.x, d.x);
    EXPECT_FLOAT_EQ(r.y, d.y);
    EXPECT_FLOAT_EQ(r.z, -d.z);
    // Random frames: angle of reflection equals angle of incidence, coplanar, unit length.
    test::Rng rng(3);
    for (int i = 0; i < 2000; ++i) {
        const Vec3 nn = rng.unit_vector();
        Vec3 dd = rng.unit_vector();
        if (glm::dot(dd, nn) > 0.0f) dd = -dd;
        const Vec3 rr = reflect_dir(dd, nn);
        EXPECT_NEAR(angle_between(rr, nn), angle_between(-dd, nn), 2e-3 + 0.0) << i;
        EXPECT_NEAR(glm::length(rr), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(rr, glm::cross(dd, nn)), 0.0f, 1e-5f);
    }
}

TEST(Refraction, NormalIncidenceGoesStraight) {
    const Vec3 n(0.0f, 0.0f, 1.0f);
    Vec3 t;
    ASSERT_TRUE(refract_dir(-n, n, 1.0f / 1.5f, t));
    EXPECT_NEAR(t.x, 0.0f, 1e-7f);
    EXPECT_NEAR(t.y, 0.0f, 1e-7f);
    EXPECT_NEAR(t.z, -1.0f, 1e-6f);
}

TEST(Refraction, IndexOneLeavesDirectionUnchanged) {
    const Vec3 n(0.0f, 1.0f, 0.0f);
    const Vec3 d = glm::normalize(Vec3(0.3f, -0.5f, 0.8f));
    Vec3 t;
    ASSERT_TRUE(refract_dir(d, n, 1.0f, t));
    EXPECT_NEAR(t.x, d.x, 1e-6f);
    EXPECT_NEAR(t.y, d.y, 1e-6f);
    EXPECT_NEAR(t.z, d.z, 1e-6f);
}

TEST(Refraction, SnellsLawWithAnglesOnRandomFrames) {
    test::Rng rng(5);
    int refracted = 0, tir = 0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3 n = rng.unit_vector();
        Vec3 side = glm::cross(n, rng.unit_vector());
        if (glm::length(side) < 0.1f) continue;
        side = glm::normalize(side);
        const double theta1 = rng.unit() * (k_pi / 2.0 - 1e-3);
        const Vec3 d = incident(n, side, theta1);
        const double n1 = rng.chance(0.5) ? 1.0 : 1.0 + 1.5 * rng.unit();
        const double n2 = rng.chance(0.5) ? 1.0 : 1.0 + 1.5 * rng.unit();
        const float eta = static_cast<float>(n1 / n2);
        const double th1 = angle_between(-d, n);  // the angle actually represented in float
        const double sin2 = n1 / n2 * std::sin(th1);
        Vec3 t(7.0f);
        const bool ok = refract_dir(d, n, eta, t);
        if (std::fabs(sin2 - 1.0) < 1e-4) continue;  // at the critical angle either answer is right
        ASSERT_EQ(ok, sin2 < 1.0) << "i=" << i << " sinθ2=" << sin2;
        if (!ok) {
            ++tir;
            EXPECT_EQ(t, Vec3(7.0f)) << "TIR leaves t_out alone";
            continue;
        }
        ++refracted;
        const double theta2 = angle_between(t, -n);
        EXPECT_NEAR(theta2, std::asin(sin2), 1e-3) << "i=" << i;
        EXPECT_NEAR(n1 * std::sin(th1), n2 * std::sin(theta2), 2e-3 * std::max(n1, n2)) << "i=" << i;
        EXPECT_NEAR(glm::length(t), 1.0f, 1e-4f);
        // Coplanar with D and n, and it keeps going forward along the tangent and through the surface.
        const Vec3 plane_normal = glm::cross(d, n);
        if (glm::length(plane_normal) > 1e-3f) { EXPECT_NEAR(glm::dot(t, glm::normalize(plane_normal)), 0.0f, 1e-4f); }
        EXPECT_LE(glm::dot(t, n), 0.0f);
        EXPECT_GE(glm::dot(t, side), -1e-5f);
    }
    EXPECT_GT(refracted, 10000);
    EXPECT_GT(tir, 500);
}

TEST(Refraction, TotalInternalReflectionBeyondTheCriticalAngle) {
    // Glass (1.5) to air: critical angle asin(1/1.5) = 41.81°.
    const double crit = std::asin(1.0 / 1.5);
    EXPECT_NEAR(crit * 180.0 / k_pi, 41.81, 0.01);
    const Vec3 n(0.0f, 0.0f, 1.0f), side(1.0f, 0.0f, 0.0f);
    Vec3 t;
    EXPECT_TRUE(refract_dir(incident(n, side, crit - 0.01), n, 1.5f, t));
    // Just below: the refracted ray grazes the surface (θ2 near 90°).
    EXPECT_GT(angle_between(t, -n), 80.0 * k_pi / 180.0);
    EXPECT_FALSE(refract_dir(incident(n, side, crit + 0.01), n, 1.5f, t));
    EXPECT_FALSE(refract_dir(incident(n, side, 80.0 * k_pi / 180.0), n, 1.5f, t));
    // Entering the denser medium never reflects totally.
    for (double deg = 0.0; deg < 90.0; deg += 5.0) {
        EXPECT_TRUE(refract_dir(incident(n, side, deg * k_pi / 180.0), n, 1.0f / 1.5f, t)) << deg;
    }
}
