// Seed 004's kernels one by one (one thread): LCFC over a hand's edge pixels, the seed's
// two-stage cross-correlation of one wave against 7,000 profiles, the nearest-depth band, and
// the whole recogniser on sim:depth frames.
//   build/bench_gestures_kernels --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/eval/rendered_frames.hpp"
#include "handsight/recognise/lcfc.hpp"
#include "handsight/recognise/xcorr.hpp"

using namespace handsight;

namespace {

const OpenCvOneThread one_thread;

const std::vector<Frame>& frames() {
  static const std::vector<Frame> f = [] {
    std::vector<Frame> v;
    auto src = open_source("sim:depth?frames=16");
    Frame fr;
    while (src->read(fr)) {
      Frame c = fr;
      c.depth = fr.depth.clone(), c.color = fr.color.clone();
      v.push_back(c);
    }
    return v;
  }();
  return f;
}

void BM_Lcfc2000(benchmark::State& st) {
  cv::RNG rng(1);
  std::vector<cv::Vec3d> xs;
  for (int i = 0; i < 2000; ++i) xs.emplace_back(rng.uniform(0., 1.), rng.uniform(0., 1.), rng.uniform(0., 1.));
  lcfc::Clusterer c({0.4, 0.12, 2.0, 256});
  for (auto _ : st) {
    c.reset();
    for (const auto& x : xs) c.add(x);
    benchmark::DoNotOptimize(c.clusters().size());
  }
}
BENCHMARK(BM_Lcfc2000)->Unit(benchmark::kMillisecond);

void BM_Query7000(benchmark::State& st) {
  GestureModel m;
  cv::RNG rng(2);
  std::vector<profiles::Feature> first;
  for (int i = 0; i < 7000; ++i) {
    std::vector<profiles::Feature> f;
    for (int k = 0; k < 6; ++k) f.push_back({rng.uniform(0.01, 0.2), rng.uniform(0.05, 1.0)});
    if (i == 0) first = f;
    m.add_profile("j", "g", f, 2.0);
  }
  std::vector<float> w;
  profiles::synthesize(first, {}, w);
  for (auto _ : st) {
    double s = 0;
    benchmark::DoNotOptimize(m.query(w, &s));
  }
}
BENCHMARK(BM_Query7000)->Unit(benchmark::kMillisecond);

void BM_Segment(benchmark::State& st) {
  frames();  // rendered before timing
  HandSegmenter seg;
  HandSegment out;
  size_t i = 0;
  for (auto _ : st) {
    const Frame& f = frames()[i++ % frames().size()];
    seg.segment(f.depth, f.color, out);
    benchmark::DoNotOptimize(out.found);
  }
}
BENCHMARK(BM_Segment)->Unit(benchmark::kMillisecond);

void BM_RecogniserNoModel(benchmark::State& st) {
  frames();
  GestureRecogniser rec;
  size_t i = 0;
  for (auto _ : st) {
    const Frame& f = frames()[i++ % frames().size()];
    benchmark::DoNotOptimize(rec.process(f.depth, f.color, nullptr).joints.size());
  }
}
BENCHMARK(BM_RecogniserNoModel)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
