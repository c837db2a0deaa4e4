// The glove tracker's per-frame path stage by stage on sim:glove frames (640x480, one thread),
// so `bench glove`'s single ms_per_frame can be taken apart:
//   build/bench_glove_tracker --benchmark_repetitions=5
// Stages: the 1/4-resolution white-cloth mask; the colour LUT over the whole frame; the
// one-pass labeller over the whole class image; the whole tracker (select=glove, the default,
// and select=largest, the seed's rule); the matcher alone on the frames' identifiers.
#include <benchmark/benchmark.h>

#include "handsight/eval/rendered_frames.hpp"

#include <algorithm>

#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/source.hpp"
#include "handsight/segment/glove_mask.hpp"

using namespace handsight;

namespace {

const OpenCvOneThread one_thread;  // every benchmark here is one-thread, OpenCV calls too

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = render_color_frames("sim:glove?frames=64&seed=5");
  return f;
}

GloveTracker tracker(const std::string& select) {
  Config c;
  c.set_override("select", select);
  GloveTracker t = make_glove_tracker(c);
  GloveResult r;
  for (int i = 0; i < t.options().background_frames + 2; ++i) t.process(frames()[size_t(i) % frames().size()], r);
  return t;
}

double p90(const std::vector<double>& v) {
  std::vector<double> s = v;
  std::sort(s.begin(), s.end());
  return s[std::min(s.size() - 1, size_t(0.9 * double(s.size())))];
}

void BM_GloveMask(benchmark::State& st) {
  (void)frames();  // render outside the timed loop
  GloveMask m;
  size_t i = 0;
  for (auto _ : st) {
    m.compute(frames()[i++ % frames().size()]);
    benchmark::DoNotOptimize(m.regions());
  }
}

void BM_LutWholeFrame(benchmark::State& st) {
  static const GloveTracker t = tracker("glove");
  cv::Mat classes;
  size_t i = 0;
  for (auto _ : st) {
    static const ColorLut l(t.palette());
    l.classify_image(frames()[i++ % frames().size()], classes);
    benchmark::DoNotOptimize(classes.data);
  }
}

void BM_LabelWholeFrame(benchmark::State& st) {
  static const GloveTracker t = tracker("glove");
  static const ColorLut l(t.palette());
  std::vector<cv::Mat> classes(frames().size());
  for (size_t k = 0; k < frames().size(); ++k) l.classify_image(frames()[k], classes[k]);
  ColorBlobExtractor ex(l);
  std::vector<ColorBlob> comps;
  size_t i = 0;
  for (auto _ : st) {
    ex.label_all(classes[i++ % classes.size()], comps);
    benchmark::DoNotOptimize(comps.data());
  }
}

void BM_Tracker(benchmark::State& st, const char* select) {
  GloveTracker t = tracker(select);
  GloveResult r;
  size_t i = 0;
  for (auto _ : st) {
    t.process(frames()[i++ % frames().size()], r);
    benchmark::DoNotOptimize(r.match.entry);
  }
}

void BM_MatchOnly(benchmark::State& st) {
  GloveTracker t = tracker("glove");
  std::vector<PoseIdentifier> ids;
  GloveResult r;
  for (const auto& f : frames()) {
    t.process(f, r);
    if (r.identifier.colors_present() >= 2) ids.push_back(r.identifier);
  }
  size_t i = 0;
  for (auto _ : st) {
    t.match_identifier(ids[i++ % ids.size()], r);
    benchmark::DoNotOptimize(r.match.entry);
  }
}

}  // namespace

BENCHMARK(BM_GloveMask)->Unit(benchmark::kMillisecond)->ComputeStatistics("p90", p90);
BENCHMARK(BM_LutWholeFrame)->Unit(benchmark::kMillisecond)->ComputeStatistics("p90", p90);
BENCHMARK(BM_LabelWholeFrame)->Unit(benchmark::kMillisecond)->ComputeStatistics("p90", p90);
BENCHMARK_CAPTURE(BM_Tracker, glove, "glove")->Unit(benchmark::kMillisecond)->ComputeStatistics("p90", p90);
BENCHMARK_CAPTURE(BM_Tracker, largest, "largest")->Unit(benchmark::kMillisecond)->ComputeStatistics("p90", p90);
BENCHMARK(BM_MatchOnly)->Unit(benchmark::kMillisecond)->ComputeStatistics("p90", p90);

BENCHMARK_MAIN();
