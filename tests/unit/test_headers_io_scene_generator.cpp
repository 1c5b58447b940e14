// io/scene_generator.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/io/scene_generator.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, io_scene_generator) { SUCCEED(); }
