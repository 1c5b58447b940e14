// triangle.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/triangle.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, triangle) { EXPECT_EQ(gpurt::make_watertight_ray(gpurt::Vec3(0, 0, 1)).kz, 2); }
