// cpu/render.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/cpu/render.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, cpu_render) { EXPECT_EQ(gpurt::CpuRenderOptions{}.threads, 0); }
