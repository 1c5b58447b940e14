// config.hpp must compile on its own: it is the first include of this translation unit (g++).
#include "gpurt/config.hpp"

#include <gtest/gtest.h>

TEST(HeaderAlone, config) {
#if !defined(GPURT_HD) || !defined(GPURT_INLINE) || GPURT_DEVICE_CODE != 0
#error "config.hpp macros"
#endif
    EXPECT_STREQ(GPURT_VERSION_STRING, "0.1.0") << "keep this test in step with the version";
}
