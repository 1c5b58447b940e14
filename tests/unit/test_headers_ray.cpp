// ray.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/ray.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, ray) { EXPECT_FALSE(gpurt::no_hit(1.0f).found()); }
