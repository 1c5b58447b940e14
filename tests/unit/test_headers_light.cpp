// light.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/light.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, light) { EXPECT_EQ(sizeof(gpurt::PointLight), 24u); }
