// error.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/error.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, error) {
    const gpurt::InputError e("a.txt", 3, "bad", "x.cpp", 1);
    EXPECT_STREQ(e.what(), "a.txt:3: bad");
}
