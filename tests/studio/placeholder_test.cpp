#include <gtest/gtest.h>
TEST(StudioPlaceholder, Builds) { SUCCEED(); }
