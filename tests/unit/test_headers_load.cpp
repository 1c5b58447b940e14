// load.hpp compiles on its own.
#include "gpurt/load.hpp"

#include <gtest/gtest.h>

namespace {
struct alignas(16) Words {
    float v[8];
};
}  // namespace

TEST(Headers, LoadStandsAlone) {
    Words w{};
    for (int i = 0; i < 8; ++i) w.v[i] = static_cast<float>(i) + 0.5f;
    const Words c = gpurt::load_readonly(&w);
    for (int i = 0; i < 8; ++i) EXPECT_EQ(c.v[i], w.v[i]);
}
