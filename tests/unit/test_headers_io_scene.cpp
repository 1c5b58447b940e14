// io/scene.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/io/scene.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, io_scene) { EXPECT_EQ(gpurt::make_view(gpurt::Scene{}).sphere_count, 0u); }
