// The imaging chain against closed forms: identity when neutral, the stated noise sigma,
// exposure in linear light, vignetting fall-off, light conserved by motion blur, drift sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include <opencv2/imgproc.hpp>

#include "handsight/sim/engine/imaging.hpp"

using namespace handsight;
using namespace handsight::sim;

TEST(Imaging, NeutralChainIsIdentityAndNoiseHasTheStatedSigma) {
  cv::Mat img(200, 200, CV_8UC3, cv::Scalar(128, 64, 200));
  cv::randu(img, 0, 256);
  const cv::Mat orig = img.clone();
  Imager im(7);
  im.apply(img, ImagingParams{}, 123);
  EXPECT_EQ(cv::norm(img, orig, cv::NORM_INF), 0.0);
  cv::Mat grey(300, 300, CV_8UC3, cv::Scalar::all(128));
  ImagingParams p;
  p.noise_sigma = 3.0;
  p.gain = 1.5;
  im.apply(grey, p, 99);
  cv::Scalar mean, sd;
  cv::meanStdDev(grey.reshape(1), mean, sd);
  const double want = 3.0 * 1.5 * std::sqrt(0.3 + 0.7);
  EXPECT_NEAR(mean[0], 128.0, 0.2);
  EXPECT_NEAR(sd[0], want, 0.1 * want);
  // Exposure doubles linear light: 128 -> 255 * (2 * (128/255)^2.2)^(1/2.2).
  cv::Mat e(10, 10, CV_8UC3, cv::Scalar::all(128));
  ImagingParams q;
  q.exposure = 2.0;
  im.apply(e, q, 1);
  EXPECT_NEAR(e.at<cv::Vec3b>(0, 0)[0], 255.0 * std::pow(2.0 * std::pow(128 / 255.0, 2.2), 1 / 2.2), 0.51);
}

TEST(Imaging, VignettingDarkensTheCornersByTheStatedFraction) {
  cv::Mat img(121, 161, CV_8UC3, cv::Scalar::all(128));
  ImagingParams p;
  p.vignetting = 0.25;
  Imager(3).apply(img, p, 5);
  EXPECT_EQ(img.at<cv::Vec3b>(60, 80)[1], 128);  // centre untouched
  const double corner = 255.0 * std::pow(0.75 * std::pow(128 / 255.0, 2.2), 1 / 2.2);
  EXPECT_NEAR(img.at<cv::Vec3b>(0, 0)[1], corner, 1.01);
  EXPECT_NEAR(img.at<cv::Vec3b>(120, 160)[2], corner, 1.01);
  EXPECT_GT(img.at<cv::Vec3b>(60, 0)[0], img.at<cv::Vec3b>(0, 0)[0]);  // edge midpoints in between
}

TEST(Imaging, MotionBlurSpreadsTheObjectAndConservesItsLight) {
  cv::Mat still(100, 200, CV_8UC3, cv::Scalar::all(0)), color = still.clone(), mask(100, 200, CV_8UC1, cv::Scalar(0));
  color(cv::Rect(80, 40, 20, 20)).setTo(cv::Scalar::all(200));
  mask(cv::Rect(80, 40, 20, 20)).setTo(255);
  const double before = cv::sum(color)[0];
  motion_blur(color, still, mask, {1, 0}, 10);
  EXPECT_NEAR(cv::sum(color)[0], before, 0.02 * before);
  // Spread along x only, by about the blur length.
  cv::Mat grey;
  cv::cvtColor(color, grey, cv::COLOR_BGR2GRAY);
  const cv::Rect box = cv::boundingRect(grey > 0);
  EXPECT_NEAR(box.width, 20 + 10, 2);
  EXPECT_EQ(box.height, 20);
  EXPECT_EQ(grey.at<uint8_t>(50, 90), 200);  // the middle stays fully covered
}

TEST(Imaging, MotionBlurUnderOneAndAHalfPixelsIsANoOp) {
  cv::Mat still(50, 50, CV_8UC3, cv::Scalar::all(0)), color = still.clone(), mask(50, 50, CV_8UC1, cv::Scalar(0));
  color(cv::Rect(20, 20, 10, 10)).setTo(cv::Scalar::all(200));
  mask(cv::Rect(20, 20, 10, 10)).setTo(255);
  const cv::Mat before = color.clone();
  motion_blur(color, still, mask, {1, 1}, 1.4);
  EXPECT_EQ(cv::norm(color, before, cv::NORM_INF), 0.0);
}

TEST(Imaging, DriftScalesWithItsAmountAndStaysSmooth) {
  ImagingParams base;
  base.gain = 2.0;
  EXPECT_EQ(drifted(base, 5, 3.0, 0).exposure, 1.0);
  double max_exp = 0, max_step = 0, prev = 1.0;
  for (int i = 0; i < 3000; ++i) {  // 100 s at 30 fps
    const ImagingParams p = drifted(base, 5, i / 30.0, 0.25);
    max_exp = std::max(max_exp, std::abs(p.exposure - 1));
    EXPECT_LE(std::abs(p.white_balance[0] - 1), 0.25 * 0.09 + 1e-12);
    EXPECT_LE(std::abs(p.gain / 2.0 - 1), 0.25 * 0.375 + 1e-12);
    if (i) max_step = std::max(max_step, std::abs(p.exposure - prev));
    prev = p.exposure;
  }
  EXPECT_LE(max_exp, 0.25 * 0.29 + 1e-12);
  EXPECT_GT(max_exp, 0.25 * 0.15);  // it does swing
  EXPECT_LT(max_step, 0.01);        // and smoothly, frame to frame
  // The hand scenes' webcam: neutral without drift and noise.
  const ImagingParams still = drifting_imaging(3, 7.0, false, false);
  EXPECT_EQ(still.exposure, 1.0);
  EXPECT_EQ(still.noise_sigma, 0.0);
  EXPECT_EQ(still.gain, 1.0);
}

TEST(Imaging, DriftTwoSwingsTheLightsColourByThousandsOfKelvinAndStepsExposureByWholeEv) {
  // sim:glove?drift=2: over two minutes the light's colour temperature spans > 4000 K and the
  // exposure holds at -1, 0 and +1 EV, switching abruptly (a lighting step mid-stream); level 1
  // is drift=true exactly.
  for (const uint64_t seed : {1u, 2u, 30u}) {
    SCOPED_TRACE(seed);
    double kmin = 1e9, kmax = 0;
    int steps = 0, prev = drift2_ev(seed, 0);
    std::set<int> evs;
    for (int i = 0; i < 120 * 30; ++i) {
      const double t = i / 30.0;
      const double k = drift2_kelvin(seed, t);
      kmin = std::min(kmin, k), kmax = std::max(kmax, k);
      const int ev = drift2_ev(seed, t);
      evs.insert(ev);
      steps += ev != prev;
      prev = ev;
      const ImagingParams one = drifting_imaging(seed, t, true, true), lvl1 = drifting_imaging(seed, t, 1, true);
      ASSERT_EQ(one.exposure, lvl1.exposure);
      const ImagingParams two = drifting_imaging(seed, t, 2, true);
      EXPECT_NEAR(two.exposure / one.exposure, std::exp2(ev), 1e-9);
      // Warmer light than the camera's 6500 K: redder picture.
      EXPECT_EQ(two.white_balance[2] > one.white_balance[2], k < 6500);
    }
    EXPECT_GT(kmax - kmin, 4000);
    EXPECT_GE(kmin, 3900);
    EXPECT_LE(kmax, 9600);
    EXPECT_EQ(evs, (std::set<int>{-1, 0, 1}));
    EXPECT_GE(steps, 6);
    EXPECT_EQ(drift2_ev(seed, 0.0), 0);  // starts at the camera's own exposure
  }
}
