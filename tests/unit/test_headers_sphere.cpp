// sphere.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/sphere.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, sphere) {
    float t = 0.0f;
    EXPECT_TRUE(gpurt::intersect_sphere(gpurt::Ray{gpurt::Vec3(0.0f), 0.0f, gpurt::Vec3(0, 0, 1), 10.0f},
                                        gpurt::Vec3(0, 0, 5), 1.0f, t));
}
