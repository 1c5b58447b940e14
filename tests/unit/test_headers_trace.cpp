// trace.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/trace.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, trace) { EXPECT_EQ(gpurt::to_byte(1.0f), 255); }
