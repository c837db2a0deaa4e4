// Chain codes and the direction-cancellation vector (seed 003 §4.2): the paper's symmetric
// example contour, the O(n) sliding pass against the direct formula, and a finger's apex.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "desk_dcv_direct.hpp"
#include "handsight/blobs/chain_code.hpp"

using namespace handsight;

namespace {

TEST(ChainCode, StepsFollowTheSeedsFigure5a) {
  EXPECT_EQ(chain_step(0), cv::Point(0, 1));   // south (image y grows downwards)
  EXPECT_EQ(chain_step(1), cv::Point(1, 1));   // south-east
  EXPECT_EQ(chain_step(4), cv::Point(0, -1));  // north
  for (int c = 0; c < 8; ++c) {
    EXPECT_EQ(chain_code_of(chain_step(c).x, chain_step(c).y), c);
    EXPECT_EQ(chain_step(c) + chain_step((c + 4) % 8), cv::Point(0, 0));  // opposite directions
  }
  EXPECT_EQ(chain_code_of(0, 0), -1);
  EXPECT_EQ(chain_code_of(2, 0), -1);
}

TEST(ChainCode, Figure5bSymmetricContourCancels) {
  // Seed 003 Figure 5(b): from the rightmost red position and from the topmost green one.
  const std::vector<uint8_t> red = {0, 7, 7, 6, 6, 5, 5, 4, 4, 3, 3, 2, 2, 1, 1, 0};
  const std::vector<uint8_t> green = {2, 1, 1, 0, 0, 7, 7, 6, 6, 5, 5, 4, 4, 3, 3, 2};
  EXPECT_EQ(direction_cancellation(red.data(), red.size()), (Dcv{0, 0, 0, 0}));
  EXPECT_EQ(direction_cancellation(green.data(), green.size()), (Dcv{0, 0, 0, 0}));
  // The codes really are a closed tour.
  cv::Point p(0, 0);
  for (uint8_t c : red) p += chain_step(c);
  EXPECT_EQ(p, cv::Point(0, 0));
  // Half the tour does not cancel: the vector measures the asymmetry of a span.
  EXPECT_NE(direction_cancellation(red.data(), 8), (Dcv{0, 0, 0, 0}));
}

TEST(ChainCode, SlidingPassEqualsDirectFormulaOnRandomContours) {
  std::mt19937 rng(7);
  std::vector<Dcv> fast, direct;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 900), s = static_cast<int>(rng() % 60);
    std::vector<uint8_t> codes(static_cast<size_t>(n));
    for (auto& c : codes) c = static_cast<uint8_t>(rng() % 8);
    direction_cancellation_all(codes, s, fast);
    reference::dcv_direct(codes, s, direct);
    ASSERT_EQ(fast, direct) << "n " << n << " s " << s;
    FingertipCriteria crit{s, 12, 30};
    EXPECT_EQ(find_fingertip(codes, crit, fast), reference::fingertip_direct(codes, crit, direct));
  }
  direction_cancellation_all({}, 40, fast);
  EXPECT_TRUE(fast.empty());
}

TEST(ChainCode, TracedContourIsAClosedChainAndTheFingerApexWins) {
  // A finger (capsule) entering a searched region from its bottom edge, and a fist-like blob.
  cv::Mat mask = cv::Mat::zeros(300, 300, CV_8U), edge = cv::Mat::zeros(300, 300, CV_8U);
  edge.row(299).setTo(255);
  cv::rectangle(mask, {140, 120}, {160, 299}, 255, cv::FILLED);
  cv::circle(mask, {150, 120}, 10, 255, cv::FILLED);
  cv::circle(mask, {40, 40}, 20, 255, cv::FILLED);  // touches nothing
  std::vector<ChainContour> cs;
  trace_contours(mask, {200}, cs, edge);
  ASSERT_EQ(cs.size(), 2u);
  const ChainContour& finger = cs[0];
  EXPECT_TRUE(finger.touches_roi_edge);
  EXPECT_FALSE(cs[1].touches_roi_edge);
  EXPECT_NEAR(static_cast<double>(finger.area), cv::countNonZero(mask) - cs[1].area, 0.05 * finger.area);
  for (size_t k = 0; k < finger.points.size(); ++k)
    ASSERT_EQ(finger.points[k] + chain_step(finger.codes[k]), finger.points[(k + 1) % finger.points.size()]);
  std::vector<uint8_t> skip(finger.points.size());
  for (size_t k = 0; k < skip.size(); ++k) skip[k] = edge.at<uchar>(finger.points[k]) ? 1 : 0;
  std::vector<Dcv> scratch;
  int norm = -1;
  const int i = find_fingertip(finger.codes, FingertipCriteria{}, scratch, &skip, &norm);
  ASSERT_GE(i, 0);
  EXPECT_LE(norm, 30);
  const cv::Point tip = finger.points[static_cast<size_t>(i)];
  EXPECT_NEAR(tip.x, 150, 2.5);
  EXPECT_NEAR(tip.y, 110, 2.5);
  // A straight bar has no apex window that cancels within the criteria when s is long.
  EXPECT_EQ(find_fingertip(std::vector<uint8_t>(500, 2), FingertipCriteria{}, scratch), -1);
}

}  // namespace
