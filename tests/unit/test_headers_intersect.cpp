// intersect.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/intersect.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, intersect) {
    gpurt::SceneView v{};
    EXPECT_FALSE(gpurt::closest_hit(v, gpurt::Ray{gpurt::Vec3(0.0f), 0.0f, gpurt::Vec3(0, 0, 1), 1.0f}).found());
}
