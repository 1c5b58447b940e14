// camera.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/camera.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, camera) {
    gpurt::Camera c{};
    c.dir = gpurt::Vec3(0, 0, 1);
    c.zoom = 1.0f;
    EXPECT_EQ(gpurt::camera_ray(c, 0.0f, 0.0f).dir, gpurt::Vec3(0, 0, 1));
}
