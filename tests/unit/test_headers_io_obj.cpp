// io/obj.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/io/obj.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, io_obj) { EXPECT_EQ(sizeof(gpurt::ObjLoadOptions) > 0, true); }
