// Unit tests of include/gpurt/math.hpp and ray.hpp: the scalar and vector helpers.
#include "gpurt/math.hpp"
#include "gpurt/ray.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace gpurt;

TEST(Math, InfinityIsPositiveInfinity) {
    EXPECT_TRUE(std::isinf(infinity_f()));
    EXPECT_GT(infinity_f(), 0.0f);
    EXPECT_EQ(infinity_f(), std::numeric_limits<float>::infinity());
}

TEST(Math, MinMaxClamp) {
    EXPECT_EQ(min_f(1.0f, 2.0f), 1.0f);
    EXPECT_EQ(min_f(2.0f, -1.0f), -1.0f);
    EXPECT_EQ(max_f(1.0f, 2.0f), 2.0f);
    EXPECT_EQ(max_f(-3.0f, -4.0f), -3.0f);
    EXPECT_EQ(clamp_f(0.5f, 0.0f, 1.0f), 0.5f);
    EXPECT_EQ(clamp_f(-0.5f, 0.0f, 1.0f), 0.0f);
    EXPECT_EQ(clamp_f(7.0f, 0.0f, 1.0f), 1.0f);
    EXPECT_EQ(clamp_f(infinity_f(), 0.0f, 1.0f), 1.0f);
    EXPECT_EQ(clamp_f(-infinity_f(), 0.0f, 1.0f), 0.0f);
}

TEST(Math, ComponentwiseMinMax) {
    const Vec3 a(1.0f, -2.0f, 3.0f), b(0.0f, 5.0f, 3.5f);
    EXPECT_EQ(min_v(a, b), Vec3(0.0f, -2.0f, 3.0f));
    EXPECT_EQ(max_v(a, b), Vec3(1.0f, 5.0f, 3.5f));
    EXPECT_EQ(min_v(a, Vec3(infinity_f())), a);
    EXPECT_EQ(max_v(a, Vec3(-infinity_f())), a);
}

TEST(Math, ComponentByRuntimeIndex) {
    const Vec3 v(4.0f, 5.0f, 6.0f);
    EXPECT_EQ(component(v, 0), 4.0f);
    EXPECT_EQ(component(v, 1), 5.0f);
    EXPECT_EQ(component(v, 2), 6.0f);
}

TEST(Math, MaxAbsAxisUsesMagnitudeAndBreaksTiesLow) {
    EXPECT_EQ(max_abs_axis(Vec3(1.0f, 0.0f, 0.0f)), 0);
    EXPECT_EQ(max_abs_axis(Vec3(0.1f, -3.0f, 2.0f)), 1);
    EXPECT_EQ(max_abs_axis(Vec3(0.1f, 2.0f, -3.0f)), 2);
    EXPECT_EQ(max_abs_axis(Vec3(-5.0f, 2.0f, 4.0f)), 0);
    EXPECT_EQ(max_abs_axis(Vec3(1.0f, 1.0f, 1.0f)), 0);
    EXPECT_EQ(max_abs_axis(Vec3(0.0f, -2.0f, 2.0f)), 1);
    EXPECT_EQ(max_abs_axis(Vec3(0.0f, 0.0f, 0.0f)), 0);
}

TEST(Math, PowAndSqrtAgreeWithLibm) {
    for (float x : {0.0f, 0.25f, 0.5f, 0.9f, 1.0f, 2.0f}) {
        for (float y : {0.0f, 1.0f, 2.5f, 10.0f, 100.0f}) {
            EXPECT_FLOAT_EQ(pow_f(x, y), static_cast<float>(std::pow(double(x), double(y)))) << x << "^" << y;
        }
        EXPECT_FLOAT_EQ(sqrt_f(x), static_cast<float>(std::sqrt(double(x))));
    }
    EXPECT_EQ(pow_f(0.0f, 0.0f), 1.0f);  // shininess 0 with R·L = 0: the specular term is k_s
    EXPECT_TRUE(std::isnan(sqrt_f(-1.0f)));
}

TEST(Ray, PointAtAndHitRecord) {
    const Ray r{Vec3(1.0f, 2.0f, 3.0f), 0.0f, Vec3(0.0f, 0.0f, -1.0f), infinity_f()};
    EXPECT_EQ(point_at(r, 2.0f), Vec3(1.0f, 2.0f, 1.0f));
    const Hit none = no_hit(5.0f);
    EXPECT_FALSE(none.found());
    EXPECT_EQ(none.t, 5.0f);
    EXPECT_EQ(none.prim, k_no_hit);
    EXPECT_TRUE((Hit{1.0f, 0u}).found());
}
