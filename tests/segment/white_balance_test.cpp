// Online white balance (segment/white_balance): convergence on a known cast, the dead band,
// the bound, the LUT pass against the per-pixel formula, too few pixels, reset.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "handsight/segment/white_balance.hpp"

using namespace handsight;

namespace {

/// Cloth pixels of grey level `level` (with +-20 of shading and noise) under a per-channel cast,
/// as the camera would show them after `wb`'s current gains.
std::vector<cv::Vec3b> cloth(const WhiteBalance& wb, const cv::Vec3d& cast, std::mt19937& rng, int n = 400) {
  std::uniform_real_distribution<double> shade(-20, 20);
  std::normal_distribution<double> noise(0, 2);
  std::vector<cv::Vec3b> px;
  for (int i = 0; i < n; ++i) {
    const double g = 170 + shade(rng);
    cv::Vec3b p;
    for (int c = 0; c < 3; ++c) p[c] = cv::saturate_cast<uchar>((g * cast[c] + noise(rng)) * wb.gains()[c]);
    px.push_back(p);
  }
  return px;
}

}  // namespace

TEST(WhiteBalance, AWarmCastBeyondTheDeadBandIsUndoneToItsEdge) {
  // A warm light (red x1.25, blue x0.8): after some frames the corrected cloth is grey again
  // but for the dead band, which the palette spans: each channel's residual |log| <= dead band.
  WhiteBalance wb({0.3, 0.03, 0.9, 20});
  std::mt19937 rng(7);
  const cv::Vec3d cast(0.8, 1.0, 1.25);
  for (int f = 0; f < 40; ++f) {
    auto px = cloth(wb, cast, rng);
    ASSERT_TRUE(wb.observe(px));
  }
  ASSERT_TRUE(wb.active());
  // The cast is measured against the raw cloth's grey level, the mean of its three channels.
  const double grey = (cast[0] + cast[1] + cast[2]) / 3.0;
  for (int c = 0; c < 3; ++c) {
    const double residual = std::log(cast[c] * wb.gains()[c] / grey);
    EXPECT_LE(std::abs(residual), 0.03 + 0.005) << "channel " << c;
  }
  EXPECT_GT(wb.gains()[0], 1.15);  // blue raised
  EXPECT_LT(wb.gains()[2], 0.87);  // red lowered
}

TEST(WhiteBalance, ACastWithinTheDeadBandLeavesThePictureUntouched) {
  WhiteBalance wb({0.3, 0.03, 0.9, 20});
  std::mt19937 rng(3);
  for (int f = 0; f < 40; ++f) {
    auto px = cloth(wb, {0.985, 1.0, 1.015}, rng);
    wb.observe(px);
  }
  EXPECT_FALSE(wb.active());
  EXPECT_EQ(wb.gains(), cv::Vec3d(1, 1, 1));
  cv::Mat img(8, 8, CV_8UC3, cv::Scalar(10, 120, 250)), out;
  const cv::Mat& r = wb.apply(img, out);
  EXPECT_EQ(r.data, img.data);  // the frame itself, no copy
}

TEST(WhiteBalance, GainsAreBoundedAndTheLutPassIsThePerPixelFormula) {
  WhiteBalance wb({1.0, 0.0, 0.5, 20});
  std::vector<cv::Vec3b> blue_only(100, cv::Vec3b(200, 20, 20));
  ASSERT_TRUE(wb.observe(blue_only));
  for (int c = 0; c < 3; ++c) EXPECT_LE(std::abs(std::log(wb.gains()[c])), 0.5 + 1e-12);
  cv::Mat img(13, 17, CV_8UC3), out;
  cv::randu(img, 0, 256);
  const cv::Mat& r = wb.apply(img, out);
  ASSERT_EQ(r.size(), img.size());
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      for (int c = 0; c < 3; ++c)
        ASSERT_EQ(r.at<cv::Vec3b>(y, x)[c], cv::saturate_cast<uchar>(img.at<cv::Vec3b>(y, x)[c] * wb.gains()[c]));
  // In place, and into a view of a larger buffer (its other pixels untouched), the same pixels.
  cv::Mat in_place = img.clone();
  wb.apply_in_place(in_place);
  EXPECT_EQ(cv::norm(in_place, r, cv::NORM_INF), 0);
  cv::Mat big(30, 40, CV_8UC3, cv::Scalar(7, 8, 9));
  cv::Mat view = big(cv::Rect(5, 6, img.cols, img.rows));
  const cv::Mat& rv = wb.apply(img, view);
  EXPECT_EQ(rv.data, view.data);
  EXPECT_EQ(cv::norm(view, r, cv::NORM_INF), 0);
  EXPECT_EQ(big.at<cv::Vec3b>(0, 0), cv::Vec3b(7, 8, 9));
  EXPECT_EQ(big.at<cv::Vec3b>(29, 39), cv::Vec3b(7, 8, 9));
}

TEST(WhiteBalance, TooFewPixelsChangeNothingAndResetForgets) {
  WhiteBalance wb({1.0, 0.0, 0.9, 20});
  std::vector<cv::Vec3b> few(19, cv::Vec3b(100, 150, 200));
  EXPECT_FALSE(wb.observe(few));
  EXPECT_FALSE(wb.active());
  std::vector<cv::Vec3b> many(40, cv::Vec3b(100, 150, 200));
  EXPECT_TRUE(wb.observe(many));
  EXPECT_TRUE(wb.active());
  wb.reset();
  EXPECT_FALSE(wb.active());
  EXPECT_EQ(wb.cast(), cv::Vec3d(0, 0, 0));
}
