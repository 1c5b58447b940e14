// scene_view.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/scene_view.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, scene_view) { EXPECT_GE(gpurt::k_max_depth, 16); }
