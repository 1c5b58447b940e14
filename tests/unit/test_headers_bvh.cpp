// bvh.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/bvh.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, bvh) { EXPECT_EQ(gpurt::BvhView{}.node_count, 0u); }
