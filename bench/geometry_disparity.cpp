// Google Benchmark kernels for the geometry module: the default disparity matcher on a
// 640x480 synthetic textured pair, rectification remap, and rig triangulation.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "handsight/geometry/calibration.hpp"
#include "handsight/geometry/disparity.hpp"
#include "handsight/geometry/triangulation.hpp"

using namespace handsight;
using namespace handsight::geometry;

namespace {
void textured_pair(cv::Mat& l, cv::Mat& r) {
  cv::Mat noise(480, 640, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(noise, l, cv::Size(0, 0), 1.2);
  cv::warpAffine(l, r, cv::Matx23d(1, 0, -20, 0, 1, 0), l.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  cv::cvtColor(l, l, cv::COLOR_GRAY2BGR);
  cv::cvtColor(r, r, cv::COLOR_GRAY2BGR);
}
StereoRig demo_rig() {
  StereoRig rig;
  rig.left = rig.right = CameraModel::from_hfov({640, 480}, 60);
  rig.left.dist = rig.right.dist = {-0.1, 0.05, 0, 0, 0};
  return rig;
}
}  // namespace

static void BM_DisparityDefault(benchmark::State& st) {
  cv::Mat l, r, d;
  textured_pair(l, r);
  DisparityParams p;
  p.algorithm = st.range(0) ? "sgbm" : "bm";
  p.num_disparities = 64;
  p.block_size = st.range(0) ? 5 : 11;
  DisparityMatcher m(p);
  for (auto _ : st) {
    m.compute(l, r, d);
    benchmark::DoNotOptimize(d.data);
  }
  st.SetLabel(p.algorithm + " 640x480, 64 disparities");
}
BENCHMARK(BM_DisparityDefault)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

static void BM_RectifyPair(benchmark::State& st) {
  const Rectification rect = rectify(demo_rig(), 0);
  cv::Mat l, r, lo, ro;
  textured_pair(l, r);
  for (auto _ : st) {
    rectify_pair(rect, l, r, lo, ro);
    benchmark::DoNotOptimize(lo.data);
  }
}
BENCHMARK(BM_RectifyPair)->Unit(benchmark::kMillisecond);

static void BM_TriangulateMidpoint(benchmark::State& st) {
  RigTriangulator tri(demo_rig());
  const cv::Point2d l(300.5, 220.25), r(280.75, 220.5);
  for (auto _ : st) benchmark::DoNotOptimize(tri.midpoint(l, r));
}
BENCHMARK(BM_TriangulateMidpoint);

BENCHMARK_MAIN();
