// shading.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/shading.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, shading) { EXPECT_EQ((gpurt::RayCounts{1, 1, 1, 1}).total(), 4u); }
