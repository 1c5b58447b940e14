// io/scene_writer.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/io/scene_writer.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, io_scene_writer) { SUCCEED(); }
