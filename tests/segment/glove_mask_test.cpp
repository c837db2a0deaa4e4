// GloveMask's white test (vector and scalar paths) against the definition written directly:
// on the 1/4-size frame (box_downsample, tested against OpenCV's area resize in tests/core), a
// pixel is white when max(B,G,R) >= min_value and (max - min) < max_saturation * max, the
// saturation taken in 1/256 steps (glove_mask.cpp's integer form); the regions are the 3x3
// closing of that (cv::morphologyEx), labelled as cv::connectedComponentsWithStats does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "handsight/core/downsample.hpp"
#include "handsight/segment/glove_mask.hpp"

using namespace handsight;

TEST(GloveMask, EveryPixelOfTheWhiteTestIsTheDefinitionAtEveryWidthAndSetting) {
  cv::RNG rng(5);
  for (const GloveMaskConfig cfg : {GloveMaskConfig{}, GloveMaskConfig{4, 0, 1.0}, GloveMaskConfig{4, 255, 0.05},
                                    GloveMaskConfig{4, 300, 0.3}, GloveMaskConfig{2, 60, 0.5}}) {
    for (const int w : {1, 5, 16, 17, 18, 33, 47, 160}) {
      SCOPED_TRACE(::testing::Message() << "width " << w << " min_value " << cfg.min_value << " saturation "
                                        << cfg.max_saturation);
      // Grey levels with small casts (near the saturation limit) and plain noise, side by side.
      cv::Mat small(9, w, CV_8UC3);
      for (int y = 0; y < small.rows; ++y)
        for (int x = 0; x < w; ++x) {
          const int v = rng.uniform(0, 256), spread = rng.uniform(0, 1 + v / 2);
          cv::Vec3b p(static_cast<uchar>(v), static_cast<uchar>(v), static_cast<uchar>(v));
          p[rng.uniform(0, 3)] = static_cast<uchar>(v - spread);
          small.at<cv::Vec3b>(y, x) =
              (y % 3 == 2) ? cv::Vec3b(rng.uniform(0, 256), rng.uniform(0, 256), rng.uniform(0, 256)) : p;
        }
      cv::Mat frame;
      cv::resize(small, frame, {}, cfg.factor, cfg.factor, cv::INTER_NEAREST);  // blocks of one colour
      GloveMask m(cfg);
      m.compute(frame);
      cv::Mat reduced;
      box_downsample(frame, cfg.factor, reduced);
      ASSERT_EQ(cv::norm(reduced, small, cv::NORM_INF), 0.0);
      const double s = std::round(cfg.max_saturation * 256) / 256;
      cv::Mat raw(small.size(), CV_8U);
      for (int y = 0; y < small.rows; ++y)
        for (int x = 0; x < w; ++x) {
          const cv::Vec3b p = small.at<cv::Vec3b>(y, x);
          const int mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]});
          raw.at<uchar>(y, x) = mx >= cfg.min_value && (mx - mn) < s * mx ? 255 : 0;
        }
      cv::Mat closed;
      cv::morphologyEx(raw, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
      ASSERT_EQ(m.white().size(), closed.size());
      EXPECT_EQ(cv::countNonZero(m.white() != closed), 0);
      // The regions: OpenCV's 8-connected labels, areas and boxes (in full-resolution pixels).
      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(m.white(), labels, stats, centroids, 8, CV_32S, cv::CCL_BBDT);
      ASSERT_EQ(m.regions(), n - 1);
      EXPECT_EQ(cv::countNonZero(m.labels() != labels), 0);
      for (int l = 1; l < n; ++l) {
        EXPECT_EQ(m.area(l), stats.at<int>(l, cv::CC_STAT_AREA)) << l;
        const int f = cfg.factor;
        EXPECT_EQ(m.bbox(l),
                  cv::Rect(stats.at<int>(l, cv::CC_STAT_LEFT) * f, stats.at<int>(l, cv::CC_STAT_TOP) * f,
                           stats.at<int>(l, cv::CC_STAT_WIDTH) * f, stats.at<int>(l, cv::CC_STAT_HEIGHT) * f))
            << l;
      }
    }
  }
}
