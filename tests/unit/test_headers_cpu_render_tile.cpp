// cpu/render_tile.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/cpu/render_tile.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, cpu_render_tile) { EXPECT_EQ((gpurt::TileRect{0, 0, 2, 3}.bytes()), 18u); }
