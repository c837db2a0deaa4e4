// Disparity: parameters round trip, sub-pixel accuracy on a synthetic shifted texture,
// 3-D reprojection vs OpenCV's, and the Aloe target (default beats plain StereoSGBM).
#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/eval/entries.hpp"
#include "handsight/geometry/disparity.hpp"

using namespace handsight;
using namespace handsight::geometry;

namespace {
/// A textured left image and its right view with every pixel shifted by `d` px.
void shifted_pair(double d, cv::Mat& left, cv::Mat& right) {
  cv::Mat noise(240, 320, CV_8UC1);
  cv::RNG rng(42);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, left, cv::Size(0, 0), 1.2);
  cv::normalize(left, left, 0, 255, cv::NORM_MINMAX);
  const cv::Matx23d shift(1, 0, -d, 0, 1, 0);  // right(x) = left(x + d)
  cv::warpAffine(left, right, shift, left.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  cv::cvtColor(left, left, cv::COLOR_GRAY2BGR);
  cv::cvtColor(right, right, cv::COLOR_GRAY2BGR);
}
}  // namespace

TEST(Disparity, ParamsRoundTripAndValidation) {
  DisparityParams p;
  p.set_all({{"num_disparities", "64"},
             {"block_size", "7"},
             {"sgbm_mode", "hh"},
             {"uniqueness", "12"},
             {"p1", "100"},
             {"p2", "400"}});
  cv::FileStorage w(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  p.write(w);
  const std::string text = w.releaseAndGetString();
  cv::FileStorage r(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  const DisparityParams q = DisparityParams::read(r.root(), "test");
  EXPECT_EQ(q.num_disparities, 64);
  EXPECT_EQ(q.block_size, 7);
  EXPECT_EQ(q.sgbm_mode, "hh");
  EXPECT_EQ(q.uniqueness, 12);
  EXPECT_EQ(q.p1, 100);
  EXPECT_EQ(q.p2, 400);
  EXPECT_THROW(p.set("no_such_key", "1"), InputError);
  EXPECT_THROW(p.set("block_size", "seven"), InputError);
  DisparityParams bad;
  bad.num_disparities = 50;
  EXPECT_THROW(bad.validate(), InputError);
  bad = {};
  bad.block_size = 4;
  EXPECT_THROW(bad.validate(), InputError);
  cv::FileStorage empty("%YAML:1.0\n---\nother: 1\n", cv::FileStorage::READ | cv::FileStorage::MEMORY);
  EXPECT_THROW(DisparityParams::read(empty.root(), "x.yaml"), InputError);
}

TEST(Disparity, SubPixelOnShiftedTexture) {
  for (const char* algo : {"sgbm", "bm"}) {
    const double d = 12.25;
    cv::Mat l, r, disp;
    shifted_pair(d, l, r);
    DisparityParams p;
    p.algorithm = algo;
    p.num_disparities = 32;
    p.block_size = std::string(algo) == "bm" ? 11 : 5;
    DisparityMatcher m(p);
    m.compute(l, r, disp);
    ASSERT_EQ(disp.type(), CV_32FC1);
    double sum = 0, worst = 0;
    int n = 0;
    for (int y = 20; y < 220; ++y)
      for (int x = 40; x < 300; ++x) {
        const float v = disp.at<float>(y, x);
        if (v < 0) continue;
        sum += std::fabs(v - d);
        worst = std::max(worst, std::fabs(double(v) - d));
        ++n;
      }
    EXPECT_GT(n, 0.9 * 200 * 260) << algo;
    EXPECT_LT(sum / n, 0.2) << algo << ": mean |error| (sub-pixel)";
    EXPECT_LT(worst, 1.0) << algo;
  }
}

TEST(Disparity, LeftBorderIsFilledWhenPadding) {
  cv::Mat l, r, a, b;
  shifted_pair(8, l, r);
  DisparityParams p;
  p.num_disparities = 48;
  DisparityMatcher padded(p);
  padded.compute(l, r, a);
  p.pad_left = false;
  DisparityMatcher plain(p);
  plain.compute(l, r, b);
  EXPECT_GT(cv::countNonZero(a.colRange(10, 48) >= 0), 0.8 * 38 * 240);
  EXPECT_EQ(cv::countNonZero(b.colRange(10, 48) >= 0), 0);
}

TEST(Disparity, ReprojectionMatchesOpenCV) {
  const cv::Matx44d Q(1, 0, 0, -320, 0, 1, 0, -240, 0, 0, 0, 550, 0, 0, 1.0 / 60, 0);
  cv::Mat disp(48, 64, CV_32FC1);
  cv::RNG rng(1);
  rng.fill(disp, cv::RNG::UNIFORM, 1.0, 60.0);
  disp.at<float>(5, 5) = -1;
  cv::Mat ours, ocv;
  reproject_to_3d(disp, Q, ours);
  cv::reprojectImageTo3D(disp, ocv, cv::Mat(Q), false, CV_32F);
  for (int y = 0; y < disp.rows; ++y)
    for (int x = 0; x < disp.cols; ++x) {
      if (y == 5 && x == 5) {
        EXPECT_TRUE(std::isnan(ours.at<cv::Vec3f>(y, x)[2]));
        continue;
      }
      EXPECT_LT(cv::norm(ours.at<cv::Vec3f>(y, x) - ocv.at<cv::Vec3f>(y, x)), 1e-3);
    }
}

TEST(Disparity, ScoreCountsBadPixelsAndDensity) {
  cv::Mat truth(1, 5, CV_32F, cv::Scalar(10)), disp(1, 5, CV_32F);
  truth.at<float>(4) = 0;  // unknown
  float v[5] = {10.5f, 11.5f, 13.f, -1.f, 99.f};
  for (int i = 0; i < 5; ++i) disp.at<float>(i) = v[i];
  const DisparityScore s = score_disparity(disp, truth);
  EXPECT_DOUBLE_EQ(s.density, 3.0 / 4.0);
  EXPECT_DOUBLE_EQ(s.bad1, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(s.bad2, 1.0 / 3.0);
}

TEST(Disparity, AloeDefaultBeatsPlainSGBM) {
  if (!std::filesystem::exists(opencv_sample_data_dir() + "/aloeGT.png")) GTEST_SKIP() << "opencv-doc not installed";
  RunOptions o;
  o.progress = false;
  o.set["reps"] = "1";
  const RunEntry* entry = nullptr;
  for (const auto& e : eval_entries())
    if (e.name == "disparity") entry = &e;
  ASSERT_NE(entry, nullptr);
  const nlohmann::json j = entry->run(o);
  for (const char* k : {"default", "stereobm", "stereosgbm", "stereosgbm_range"})
    std::printf("[aloe] %-17s bad1 %.4f bad2 %.4f density %.4f\n", k, j[k]["bad1"].get<double>(),
                j[k]["bad2"].get<double>(), j[k]["density"].get<double>());
  EXPECT_LT(j["default"]["bad2"].get<double>(), j["stereosgbm"]["bad2"].get<double>());
  EXPECT_GE(j["default"]["density"].get<double>(), j["stereosgbm"]["density"].get<double>());
  EXPECT_LT(j["default"]["bad2"].get<double>(), j["stereosgbm_range"]["bad2"].get<double>());
  EXPECT_GE(j["default"]["density"].get<double>(), j["stereosgbm_range"]["density"].get<double>());
}
