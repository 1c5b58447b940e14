// io/png.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/io/png.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, io_png) {
    const std::string png = gpurt::encode_png(gpurt::Image(2, 2));
    ASSERT_GE(png.size(), 8u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
}
