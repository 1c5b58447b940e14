// material.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/material.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, material) { EXPECT_EQ(sizeof(gpurt::Material), 20u); }
