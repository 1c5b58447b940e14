// math.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/math.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, math) { EXPECT_EQ(gpurt::max_f(1.0f, 2.0f), 2.0f); }
