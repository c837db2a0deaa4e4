// Glove colour blobs on one 640x480 frame, one thread: the fast path (LUT + one-pass run
// labelling, reference/../src/blobs/color_blobs.cpp) vs the seed's appendix-A algorithm vs the
// plain OpenCV chain (cvtColor + inRange per colour + connectedComponentsWithStats); plus the LUT
// quantisation choice (8/7/6 bits per channel) and LUT build time.
//   build-X/bench_glove_segment --benchmark_repetitions=5
// Frames: reference/glove_test_frames (textured background, white glove, 8 patches, glove-coloured
// clutter, off-palette objects, sensor noise sigma 3) - the same frames for every variant.
#include <benchmark/benchmark.h>

#include "handsight/eval/rendered_frames.hpp"

#include <algorithm>

#include "glove_appendix_a.hpp"
#include "glove_test_frames.hpp"
#include "handsight/blobs/color_blobs.hpp"
#include "handsight/core/frame.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/core/source.hpp"
#include "handsight/segment/background.hpp"
#include "opencv_glove_chain.hpp"

using namespace handsight;
using namespace handsight::reference;

namespace {

const OpenCvOneThread one_thread;  // every benchmark here is one-thread, OpenCV calls too

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = [] {
    std::vector<cv::Mat> v;
    for (uint64_t s = 1; s <= 8; ++s) {
      GloveTestFrameOptions opt;
      opt.noise = true;
      v.push_back(draw_glove_test_frame(s, opt).bgr);
    }
    return v;
  }();
  return f;
}

const Palette& palette() {
  static const Palette p = glove_test_palette();
  return p;
}

const ColorLut& lut(int bits) {
  static const ColorLut l8(palette(), 8), l7(palette(), 7), l6(palette(), 6);
  return bits == 8 ? l8 : bits == 7 ? l7 : l6;
}

// sim:glove frames (mural background, clutter, drift) with config/glove/sim_palette.yaml.
const std::vector<cv::Mat>& sim_frames() {
  static const std::vector<cv::Mat> f = render_color_frames("sim:glove?frames=8&seed=3");
  return f;
}
const Palette& sim_palette() {
  static const Palette p = Palette::load(resolve_data_path("config/glove/sim_palette.yaml"));
  return p;
}

void BM_FastPathSim(benchmark::State& st) {
  (void)sim_frames();  // render outside the timed loop
  static const ColorLut l(sim_palette());
  ColorBlobExtractor ex(l);
  std::vector<ColorBlob> blobs;
  size_t i = 0;
  for (auto _ : st) {
    ex.process(sim_frames()[i++ % sim_frames().size()], blobs);
    benchmark::DoNotOptimize(blobs.data());
  }
  st.counters["runs"] = double(ex.last_run_count());
}

// With the background model's mask (learned over the 8 frames, then frozen): mural clutter is
// masked before the runs are cut.
void BM_FastPathSimMasked(benchmark::State& st) {
  (void)sim_frames();  // render outside the timed loop
  static const ColorLut l(sim_palette());
  BackgroundConfig cfg;
  cfg.learn_frames = int(sim_frames().size());
  cfg.static_ratio = 0.35;
  BackgroundModel bg(l, cfg);
  for (const cv::Mat& f : sim_frames()) bg.update(f);
  bg.update(sim_frames()[0]);
  const cv::Mat mask = bg.mask().clone();
  ColorBlobExtractor ex(l);
  std::vector<ColorBlob> blobs;
  size_t i = 0;
  for (auto _ : st) {
    ex.process(sim_frames()[i++ % sim_frames().size()], blobs, mask);
    benchmark::DoNotOptimize(blobs.data());
  }
  st.counters["runs"] = double(ex.last_run_count());
}

void BM_OpenCvChainSim(benchmark::State& st) {
  (void)sim_frames();  // render outside the timed loop
  OpenCvGloveChain chain(sim_palette());
  std::vector<ColorBlob> blobs;
  size_t i = 0;
  for (auto _ : st) {
    chain.process(sim_frames()[i++ % sim_frames().size()], blobs);
    benchmark::DoNotOptimize(blobs.data());
  }
}

void BM_AppendixAReferenceSim(benchmark::State& st) {
  (void)sim_frames();  // render outside the timed loop
  const AppendixAGlove seed(sim_palette());
  size_t i = 0;
  for (auto _ : st) {
    auto blobs = seed.process(sim_frames()[i++ % sim_frames().size()]);
    benchmark::DoNotOptimize(blobs.data());
  }
}

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

double p90(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[std::min(s.size() - 1, size_t(0.9 * double(s.size())))];
}

void BM_FastPath(benchmark::State& st) {
  ColorBlobExtractor ex(lut(int(st.range(0))));
  std::vector<ColorBlob> blobs;
  size_t i = 0;
  for (auto _ : st) {
    ex.process(frames()[i++ % frames().size()], blobs);
    benchmark::DoNotOptimize(blobs.data());
  }
  st.counters["runs"] = double(ex.last_run_count());
  st.counters["lut_KiB"] = double(lut(int(st.range(0))).size_bytes()) / 1024;
}

void BM_FastPathMasked(benchmark::State& st) {
  ColorBlobExtractor ex(lut(8));
  std::vector<ColorBlob> blobs;
  const cv::Mat mask(frames()[0].size(), CV_8U, cv::Scalar(255));
  size_t i = 0;
  for (auto _ : st) {
    ex.process(frames()[i++ % frames().size()], blobs, mask);
    benchmark::DoNotOptimize(blobs.data());
  }
}

void BM_OpenCvChain(benchmark::State& st) {
  OpenCvGloveChain chain(palette());
  std::vector<ColorBlob> blobs;
  size_t i = 0;
  for (auto _ : st) {
    chain.process(frames()[i++ % frames().size()], blobs);
    benchmark::DoNotOptimize(blobs.data());
  }
}

void BM_AppendixAReference(benchmark::State& st) {
  const AppendixAGlove seed(palette());
  size_t i = 0;
  for (auto _ : st) {
    auto blobs = seed.process(frames()[i++ % frames().size()]);
    benchmark::DoNotOptimize(blobs.data());
  }
}

void BM_LutBuild(benchmark::State& st) {
  ColorLut l;
  for (auto _ : st) {
    l.build(palette(), int(st.range(0)));
    benchmark::DoNotOptimize(l.data());
  }
  st.counters["KiB"] = double(l.size_bytes()) / 1024;
}

}  // namespace

BENCHMARK(BM_FastPath)
    ->Arg(8)
    ->Arg(7)
    ->Arg(6)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_FastPathMasked)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_OpenCvChain)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_AppendixAReference)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(8)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_FastPathSim)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_FastPathSimMasked)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_OpenCvChainSim)
    ->Unit(benchmark::kMillisecond)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_AppendixAReferenceSim)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(8)
    ->ComputeStatistics("p90", p90)
    ->ComputeStatistics("min", min_of);
BENCHMARK(BM_LutBuild)->Arg(8)->Arg(7)->Arg(6)->Unit(benchmark::kMillisecond)->Iterations(3);

BENCHMARK_MAIN();
