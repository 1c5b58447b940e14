// aabb.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/aabb.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, aabb) {
    gpurt::Aabb b{gpurt::Vec3(0.0f), gpurt::Vec3(1.0f)};
    EXPECT_EQ(b.hi.x, 1.0f);
}
