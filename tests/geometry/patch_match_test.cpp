// MaskedRowMatcher against OpenCV's own masked TM_CCOEFF_NORMED (the oracle).
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/geometry/patch_match.hpp"

using handsight::geometry::MaskedRowMatcher;

namespace {

cv::Mat noise(cv::Size size, int type, uint64_t seed) {
  cv::Mat m(size, type);
  cv::RNG rng(seed);
  rng.fill(m, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(m, m, cv::Size(3, 3), 0);  // some spatial correlation, like a photograph
  return m;
}

void expect_like_opencv(int type, cv::Size patch_size, int strip_cols, uint64_t seed) {
  const cv::Mat strip = noise(cv::Size(strip_cols, patch_size.height), type, seed);
  const int at = (strip_cols - patch_size.width) / 3;
  cv::Mat patch = strip(cv::Rect(at, 0, patch_size.width, patch_size.height)).clone();
  // A different backdrop in the unmasked part: only the mask may decide the match.
  cv::Mat mask(patch_size, CV_8UC1, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(patch_size.width / 2, patch_size.height / 2),
              cv::Size(patch_size.width / 3, patch_size.height / 2 - 1), 0, 0, 360, cv::Scalar(255), -1);
  const cv::Mat other = noise(patch_size, type, seed + 99);
  other.copyTo(patch, ~mask);
  cv::Mat ours, theirs;
  MaskedRowMatcher m;
  m.match(strip, patch, mask, ours);
  cv::matchTemplate(strip, patch, theirs, cv::TM_CCOEFF_NORMED, mask);
  ASSERT_EQ(ours.size(), theirs.size());
  for (int x = 0; x < ours.cols; ++x) EXPECT_NEAR(ours.at<float>(0, x), theirs.at<float>(0, x), 2e-4) << "at " << x;
  cv::Point best;
  cv::minMaxLoc(ours, nullptr, nullptr, nullptr, &best);
  EXPECT_EQ(best.x, at);
  EXPECT_NEAR(ours.at<float>(0, at), 1.0, 1e-4);
}

}  // namespace

TEST(MaskedRowMatcher, MatchesOpenCVsMaskedCorrelationOnColour) { expect_like_opencv(CV_8UC3, {41, 41}, 73, 1); }

TEST(MaskedRowMatcher, MatchesOpenCVsMaskedCorrelationOnGrey) { expect_like_opencv(CV_8UC1, {15, 15}, 60, 2); }

TEST(MaskedRowMatcher, MatchesOpenCVsMaskedCorrelationOnAnOddPatch) { expect_like_opencv(CV_8UC3, {23, 17}, 40, 3); }

TEST(MaskedRowMatcher, AFlatStripScoresZeroNotNaN) {
  const cv::Mat strip(9, 30, CV_8UC3, cv::Scalar(40, 90, 200));
  const cv::Mat patch = noise({9, 9}, CV_8UC3, 4);
  const cv::Mat mask(9, 9, CV_8UC1, cv::Scalar(255));
  cv::Mat out;
  MaskedRowMatcher().match(strip, patch, mask, out);
  ASSERT_EQ(out.cols, 22);
  for (int x = 0; x < out.cols; ++x) EXPECT_EQ(out.at<float>(0, x), 0.f);
}

TEST(MaskedRowMatcher, AnEmptyMaskScoresZero) {
  const cv::Mat strip = noise({30, 9}, CV_8UC3, 5), patch = noise({9, 9}, CV_8UC3, 6);
  cv::Mat out;
  MaskedRowMatcher().match(strip, patch, cv::Mat(9, 9, CV_8UC1, cv::Scalar(0)), out);
  EXPECT_EQ(cv::countNonZero(out), 0);
}

TEST(MaskedRowMatcher, RefusesMismatchedInputs) {
  MaskedRowMatcher m;
  cv::Mat out;
  const cv::Mat patch = noise({9, 9}, CV_8UC3, 7), mask(9, 9, CV_8UC1, cv::Scalar(255));
  EXPECT_THROW(m.match(noise({30, 8}, CV_8UC3, 8), patch, mask, out), handsight::InputError);  // height
  EXPECT_THROW(m.match(noise({5, 9}, CV_8UC3, 9), patch, mask, out), handsight::InputError);   // narrower
  EXPECT_THROW(m.match(noise({30, 9}, CV_8UC1, 10), patch, mask, out), handsight::InputError);  // type
  EXPECT_THROW(m.match(noise({30, 9}, CV_8UC3, 11), patch, cv::Mat(8, 9, CV_8UC1), out), handsight::InputError);
}
