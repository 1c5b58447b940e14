// refraction.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/refraction.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, refraction) {
    EXPECT_EQ(gpurt::reflect_dir(gpurt::Vec3(0, 0, -1), gpurt::Vec3(0, 0, 1)), gpurt::Vec3(0, 0, 1));
}
