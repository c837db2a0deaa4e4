// Google Benchmark: a mocap hand refinement's masked patch correlation (41x41 BGR patch,
// 73 px strip: 33 placements), MaskedRowMatcher beside OpenCV's masked and unmasked
// cv::matchTemplate(TM_CCOEFF_NORMED) on the same inputs.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "handsight/geometry/patch_match.hpp"

namespace {
struct Inputs {
  cv::Mat strip, patch, mask;
  Inputs() {
    strip.create(41, 73, CV_8UC3);
    cv::RNG rng(5);
    rng.fill(strip, cv::RNG::UNIFORM, 0, 256);
    cv::GaussianBlur(strip, strip, cv::Size(3, 3), 0);
    patch = strip(cv::Rect(16, 0, 41, 41)).clone();
    mask = cv::Mat::zeros(41, 41, CV_8UC1);
    cv::ellipse(mask, cv::Point(20, 20), cv::Size(14, 19), 0, 0, 360, cv::Scalar(255), -1);
  }
};
}  // namespace

static void BM_PatchMatchMaskedOurs(benchmark::State& st) {
  Inputs in;
  handsight::geometry::MaskedRowMatcher m;
  cv::Mat out;
  for (auto _ : st) {
    m.match(in.strip, in.patch, in.mask, out);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_PatchMatchMaskedOurs)->Unit(benchmark::kMicrosecond);

static void BM_PatchMatchMaskedOpenCV(benchmark::State& st) {
  Inputs in;
  cv::Mat out;
  for (auto _ : st) {
    cv::matchTemplate(in.strip, in.patch, out, cv::TM_CCOEFF_NORMED, in.mask);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_PatchMatchMaskedOpenCV)->Unit(benchmark::kMicrosecond);

static void BM_PatchMatchUnmaskedOpenCV(benchmark::State& st) {
  Inputs in;
  cv::Mat out;
  for (auto _ : st) {
    cv::matchTemplate(in.strip, in.patch, out, cv::TM_CCOEFF_NORMED);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_PatchMatchUnmaskedOpenCV)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
