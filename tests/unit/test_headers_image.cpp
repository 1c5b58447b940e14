// image.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/image.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, image) { EXPECT_EQ(gpurt::Image(2, 3).rgb.size(), 18u); }
