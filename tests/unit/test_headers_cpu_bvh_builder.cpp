// cpu/bvh_builder.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/cpu/bvh_builder.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, cpu_bvh_builder) { EXPECT_EQ(gpurt::build_bvh(gpurt::SceneView{}).view().prim_count, 0u); }
