// Reservoir: bounded memory, every value kept below capacity, a uniform sample above it.
#include <gtest/gtest.h>

#include "handsight/core/stats.hpp"

namespace handsight {
namespace {

TEST(Reservoir, KeepsEveryValueBelowCapacity) {
  Reservoir r(100);
  for (int i = 0; i < 60; ++i) r.add(i);
  ASSERT_EQ(r.values().size(), 60u);
  EXPECT_DOUBLE_EQ(median(r.values()), 29.5);
  EXPECT_DOUBLE_EQ(r.max(), 59);
}

TEST(Reservoir, StaysBoundedAndUniformOnALongStream) {
  Reservoir r(1000);
  const int n = 200000;
  for (int i = 0; i < n; ++i) r.add(i);
  EXPECT_EQ(r.values().size(), 1000u);
  EXPECT_EQ(r.seen(), n);
  EXPECT_DOUBLE_EQ(r.max(), n - 1);
  // A uniform sample of 0..n-1: the median near n/2 and the p90 near 0.9 n (a few % of n).
  EXPECT_NEAR(median(r.values()), n / 2.0, 0.05 * n);
  EXPECT_NEAR(quantile(r.values(), 0.9), 0.9 * n, 0.05 * n);
}

}  // namespace
}  // namespace handsight
