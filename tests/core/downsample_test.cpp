// box_downsample against OpenCV's own area resize (its integer-factor path) and the block mean
// written directly.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "handsight/core/downsample.hpp"
#include "handsight/core/error.hpp"

using namespace handsight;

TEST(BoxDownsample, EqualsOpenCvAreaResizeAndTheBlockMean) {
  cv::RNG rng(7);
  for (const int factor : {2, 3, 4, 5}) {
    for (const int type : {CV_8UC3, CV_8UC1}) {
      cv::Mat src(97, 131, type);  // not a multiple of the factor: the partial blocks are dropped
      rng.fill(src, cv::RNG::UNIFORM, 0, 256);
      cv::Mat ours, cv_area;
      box_downsample(src, factor, ours);
      ASSERT_EQ(ours.size(), cv::Size(131 / factor, 97 / factor));
      ASSERT_EQ(ours.type(), type);
      const cv::Rect whole(0, 0, ours.cols * factor, ours.rows * factor);
      cv::resize(src(whole), cv_area, ours.size(), 0, 0, cv::INTER_AREA);
      cv::Mat diff;
      cv::absdiff(ours, cv_area, diff);
      double worst = 0;
      cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
      EXPECT_LE(worst, 1.0) << "factor " << factor;  // rounding of the mean only
      // The block mean, rounded half up, written directly.
      const int ch = src.channels();
      for (int y = 0; y < ours.rows; y += 5)
        for (int x = 0; x < ours.cols; x += 3)
          for (int c = 0; c < ch; ++c) {
            int sum = 0;
            for (int dy = 0; dy < factor; ++dy)
              for (int dx = 0; dx < factor; ++dx) sum += src.ptr<uint8_t>(y * factor + dy)[(x * factor + dx) * ch + c];
            const int area = factor * factor;
            ASSERT_EQ(ours.ptr<uint8_t>(y)[x * ch + c], (sum + area / 2) / area) << factor << " " << x << "," << y;
          }
    }
  }
}

TEST(BoxDownsample, EveryPixelOfFactorFourColourIsTheBlockMeanAtEveryWidth) {
  // Factor 4 on colour has its own vector path (4 output pixels a step, a scalar tail): every
  // output pixel at widths around its block size, on a view with a row stride of its own.
  cv::RNG rng(11);
  for (const int ow : {1, 2, 4, 5, 6, 7, 8, 9, 10, 13, 39, 160}) {
    cv::Mat big(4 * 3 + 5, 4 * ow + 9, CV_8UC3);
    rng.fill(big, cv::RNG::UNIFORM, 0, 256);
    const cv::Mat src = big(cv::Rect(2, 1, 4 * ow + 3, 4 * 3 + 2));
    cv::Mat ours;
    box_downsample(src, 4, ours);
    ASSERT_EQ(ours.size(), cv::Size(ow, 3));
    for (int y = 0; y < ours.rows; ++y)
      for (int x = 0; x < ours.cols; ++x)
        for (int c = 0; c < 3; ++c) {
          int sum = 0;
          for (int dy = 0; dy < 4; ++dy)
            for (int dx = 0; dx < 4; ++dx) sum += src.ptr<uint8_t>(4 * y + dy)[(4 * x + dx) * 3 + c];
          ASSERT_EQ(ours.ptr<uint8_t>(y)[x * 3 + c], (sum + 8) / 16) << "width " << ow << " at " << x << "," << y;
        }
  }
}

TEST(BoxDownsample, BadInputIsAnInputError) {
  cv::Mat out;
  EXPECT_THROW(box_downsample(cv::Mat(), 4, out), InputError);
  EXPECT_THROW(box_downsample(cv::Mat(8, 8, CV_16UC1, cv::Scalar(0)), 4, out), InputError);
  EXPECT_THROW(box_downsample(cv::Mat(8, 8, CV_8UC3, cv::Scalar(0)), 0, out), InputError);
  EXPECT_THROW(box_downsample(cv::Mat(3, 8, CV_8UC3, cv::Scalar(0)), 4, out), InputError);
  box_downsample(cv::Mat(8, 8, CV_8UC3, cv::Scalar(9, 8, 7)), 1, out);
  EXPECT_EQ(out.at<cv::Vec3b>(7, 7), cv::Vec3b(9, 8, 7));
}

TEST(NearestUpsample, EqualsOpenCvNearestResizeIntoAView) {
  cv::RNG rng(3);
  for (const int factor : {1, 2, 3, 4, 5, 16}) {
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(7, 3), cv::Size(75, 61)}) {
      cv::Mat src(size, CV_8U);
      rng.fill(src, cv::RNG::UNIFORM, 0, 256);
      cv::Mat oracle;
      cv::resize(src, oracle, size * factor, 0, 0, cv::INTER_NEAREST);
      // Into a view of a larger buffer (the glove's scan mask), whose rest stays untouched.
      cv::Mat buffer(size.height * factor + 6, size.width * factor + 9, CV_8U, cv::Scalar(77));
      cv::Mat view = buffer(cv::Rect(4, 3, size.width * factor, size.height * factor));
      const uint8_t* before = view.data;
      nearest_upsample(src, factor, view);
      EXPECT_EQ(view.data, before) << "the view was reallocated";
      EXPECT_EQ(cv::norm(view, oracle, cv::NORM_INF), 0.0) << factor << " " << size;
      EXPECT_EQ(cv::countNonZero(buffer != 77), cv::countNonZero(view != 77)) << "wrote outside the view";
    }
  }
  cv::Mat out;
  EXPECT_THROW(nearest_upsample(cv::Mat(), 4, out), InputError);
  EXPECT_THROW(nearest_upsample(cv::Mat(4, 4, CV_8UC3, cv::Scalar(0)), 4, out), InputError);
  EXPECT_THROW(nearest_upsample(cv::Mat(4, 4, CV_8U, cv::Scalar(0)), 17, out), InputError);
}
