// cpu/tile_scheduler.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/cpu/tile_scheduler.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, cpu_tile_scheduler) { EXPECT_EQ(gpurt::TileGrid(10, 10, 4, 4).count(), 9); }
