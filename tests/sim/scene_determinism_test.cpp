// Same seed => byte-identical frames and truth, whatever the order frames are rendered in and
// whichever object renders them; different seeds differ.
#include <gtest/gtest.h>

#include "handsight/core/source.hpp"
#include "handsight/io/sources.hpp"
#include "sim_test_util.hpp"

using namespace handsight;
using simtest::open_scene;

namespace {
Frame render(sim::Scene& s, int64_t i) {
  Frame f;
  s.render(i, f);
  return f;
}
void expect_same(const Frame& a, const Frame& b) {
  ASSERT_EQ(a.color.size(), b.color.size());
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
  EXPECT_EQ(a.truth.dump(), b.truth.dump());
}
}  // namespace

class SceneDeterminism : public ::testing::TestWithParam<std::string> {};

TEST_P(SceneDeterminism, Frame17IsByteIdentical) {
  const std::string spec = "sim:" + GetParam() + "?seed=42&jpeg=80";
  auto a = open_scene(spec), b = open_scene(spec);
  const Frame a17 = render(*a, 17);
  const Frame again = render(*a, 17);
  expect_same(a17, again);
  // Another object, after rendering other frames first (random access).
  render(*b, 3);
  render(*b, 160);
  expect_same(a17, render(*b, 17));
  // Through two sources: the 18th frame read from each.
  auto src = open_source(spec), src2 = open_source(spec);
  Frame f, g;
  for (int i = 0; i < 18; ++i) ASSERT_TRUE(src->read(f));
  for (int i = 0; i < 18; ++i) ASSERT_TRUE(src2->read(g));
  EXPECT_EQ(f.index, 17);
  expect_same(a17, f);
  expect_same(f, g);
  // Another seed gives another picture.
  auto c = open_scene("sim:" + GetParam() + "?seed=43&jpeg=80");
  EXPECT_GT(cv::norm(render(*c, 17).color, a17.color, cv::NORM_L1), 1e5);
  // Consecutive frames differ (noise, motion).
  EXPECT_GT(cv::norm(render(*a, 18).color, a17.color, cv::NORM_L1), 1e4);
}

INSTANTIATE_TEST_SUITE_P(HandScenes, SceneDeterminism, ::testing::Values("glove", "skin"));
