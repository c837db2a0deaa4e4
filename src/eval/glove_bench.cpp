// `handsight bench glove` (seed 000): the whole per-frame path (blobs + identifier + match +
// placement) against the seed's appendix-A algorithm and the plain OpenCV chain, on the same
// rendered frames in the same run, one thread; and the library query at 100,000 entries.
#include "glove_bench.hpp"

#include <random>

#include "glove_appendix_a.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/pipeline.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/source.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/eval/entries.hpp"
#include "handsight/eval/rendered_frames.hpp"
#include "opencv_glove_chain.hpp"

namespace handsight {

namespace {

/// The bench's frames as a file-like source (never drops), in the order the bench times them.
class FramesSource final : public Source {
 public:
  FramesSource(const std::vector<cv::Mat>& frames, std::vector<int> order)
      : frames_(frames), order_(std::move(order)) {}
  bool read(Frame& out) override {
    if (next_ >= order_.size()) return false;
    out = Frame{};
    out.kind = FrameKind::Color;
    out.index = static_cast<int64_t>(next_);
    out.timestamp = static_cast<double>(next_) / 30.0;
    out.color = frames_[order_[next_++]];
    return true;
  }
  SourceInfo info() const override {
    SourceInfo i;
    i.spec = "bench frames";
    i.kind = "memory";
    i.size = frames_.empty() ? cv::Size() : frames_[0].size();
    i.fps = 30;
    i.frame_count = static_cast<int64_t>(order_.size());
    return i;
  }

 private:
  const std::vector<cv::Mat>& frames_;
  std::vector<int> order_;
  size_t next_ = 0;
};

}  // namespace

nlohmann::json bench_glove(const RunOptions& opt) {
  // One thread, as the issue asks: OpenCV's own parallel_for would otherwise run the OpenCV
  // chain and parts of ours on both cores.
  const OpenCvOneThread one_thread;
  const int n_frames = opt.frames > 0 ? static_cast<int>(opt.frames) : 200;
  const std::string source = opt.source.empty()
                                 ? "sim:glove?frames=" + std::to_string(n_frames) + "&seed=" + std::to_string(opt.seed)
                                 : opt.source;
  // 1. Render first, so rendering never lands inside a timing.
  const std::vector<cv::Mat> frames = render_color_frames(source, n_frames, opt.progress);
  const cv::Size size = frames[0].size();

  Config config;
  for (const auto& [k, v] : opt.set) config.set_override(k, v);
  GloveTracker tracker = make_glove_tracker(config);
  GloveResult r;

  // 2. Ours: the whole per-frame path, each frame once per round, rounds until >= 600 samples.
  std::vector<double> ours;
  {
    // Learn the background on the frames first (the app does it on its first frames).
    for (int i = 0; i < tracker.options().background_frames && i < static_cast<int>(frames.size()); ++i)
      tracker.process(frames[i], r);
    const int rounds = std::max(1, 600 / static_cast<int>(frames.size()));
    for (int round = 0; round < rounds; ++round)
      for (const auto& f : frames) {
        const auto a = std::chrono::steady_clock::now();
        tracker.process(f, r);
        ours.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
      }
  }
  auto summary = [](const std::vector<double>& v) {
    return nlohmann::json{{"median", median(v)}, {"p90", quantile(v, 0.9)}};
  };
  // 2b. The same frames in the same order through `handsight run glove`'s path: the glove app
  // (events built every frame) in the pipeline (capture, process and output threads), no
  // picture asked for, as `handsight run glove` without --video. Its own clock per frame.
  nlohmann::json run_ms;
  {
    std::vector<int> order;
    const int learn = std::min<int>(tracker.options().background_frames, static_cast<int>(frames.size()));
    for (int i = 0; i < learn; ++i) order.push_back(i);
    const int timed = static_cast<int>(ours.size());
    for (int i = 0; i < timed; ++i) order.push_back(i % static_cast<int>(frames.size()));
    FramesSource src(frames, order);
    AppContext ctx;
    ctx.config = config;
    const auto app = glove_app_spec().create(ctx);
    SinkSet sinks;
    PipelineOptions popt;
    popt.progress = false;
    popt.pictures = false;
    const PipelineStats st = run_pipeline(src, *app, sinks, popt);
    if (!st.error.empty()) throw Error("bench glove: the run path failed: " + st.error);
    run_ms = {{"median", st.process_ms_median}, {"p90", st.process_ms_p90}, {"frames", st.frames_processed}};
  }
  // Per stage, from the stages' own clocks over the same timed rounds.
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& st : stage_times(tracker.stages()))
    stages.push_back({{"name", st.name}, {"calls", st.calls}, {"median_ms", st.median_ms}, {"p90_ms", st.p90_ms}});

  // 3. The seed's appendix A (slow: a subset of the same frames).
  std::vector<double> ref;
  {
    reference::AppendixAGlove seed(tracker.palette());
    const int n = std::min<int>(static_cast<int>(frames.size()), std::stoi(opt.get("reference_frames", "20")));
    for (int i = 0; i < n; ++i) {
      const auto a = std::chrono::steady_clock::now();
      auto blobs = seed.process(frames[i]);
      ref.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
      if (blobs.empty()) throw Error("bench glove: the reference returned nothing");
    }
  }
  // 4. cvtColor + inRange per colour + connectedComponentsWithStats.
  std::vector<double> chain;
  {
    reference::OpenCvGloveChain cv_chain(tracker.palette(), tracker.options().min_area);
    std::vector<ColorBlob> blobs;
    for (int round = 0; round < 2; ++round)
      for (const auto& f : frames) {
        const auto a = std::chrono::steady_clock::now();
        cv_chain.process(f, blobs);
        chain.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
      }
  }
  // 5. Library query at 100,000 entries: the real library's entries jittered (tremor-sized
  // centroid noise), queried with the identifiers of the rendered frames.
  nlohmann::json query;
  {
    const int target = std::stoi(opt.get("library_entries", "100000"));
    const PoseLibrary& base = tracker.library();
    PoseLibrary big;
    big.color_names = base.color_names;
    std::mt19937 rng(opt.seed);
    std::normal_distribution<double> jitter(0, 4.0);
    std::vector<ColorObservation> obs(base.num_colors());
    PoseIdentifier id;
    while (static_cast<int>(big.entries.size()) < target) {
      const auto& e = base.entries[big.entries.size() % base.entries.size()];
      for (int c = 0; c < base.num_colors(); ++c)
        obs[c] = {e.centroids[c] + cv::Point2d(jitter(rng), jitter(rng)), e.color_present[c] ? 500 : 0};
      compute_identifier(obs, 50, id);
      big.entries.push_back(PoseLibraryEntry::from_identifier(id, e.pose, e.rotation, &e.center, e.scale));
    }
    PoseIndex index;
    index.build(big);
    std::vector<PoseIdentifier> queries;
    for (size_t i = 0; i < frames.size(); i += 2) {
      tracker.process(frames[i], r);
      if (r.identifier.pairs_present > 0) queries.push_back(r.identifier);
    }
    if (queries.empty()) throw Error("bench glove: no frame gave an identifier to query with");
    std::vector<double> q_ms, brute_ms;
    PoseMatch runner_up;
    for (int round = 0; round < 3; ++round)
      for (const auto& q : queries) {
        const auto a = std::chrono::steady_clock::now();
        const PoseMatch m = index.match(q, &runner_up);
        q_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
        if (!m.valid()) throw Error("bench glove: the index returned no match");
      }
    for (size_t i = 0; i < queries.size() && i < 5; ++i) {
      const auto a = std::chrono::steady_clock::now();
      match_brute_force(big, queries[i]);
      brute_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    }
    query = {{"entries", big.entries.size()},
             {"pairs", big.num_pairs()},
             {"median", median(q_ms)},
             {"p90", quantile(q_ms, 0.9)},
             {"brute_force_median", median(brute_ms)}};
  }
  return {{"frames", frames.size()},
          {"size", {size.width, size.height}},
          {"source", source},
          {"threads", 1},
          {"library_entries", tracker.library().entries.size()},
          {"ms_per_frame", summary(ours)},
          {"run_ms_per_frame", run_ms},
          {"run_over_bench", median(ours) > 0 ? run_ms["median"].get<double>() / median(ours) : 0.0},
          {"stages", stages},
          {"reference_ms_per_frame", summary(ref)},
          {"reference_frames", ref.size()},
          {"opencv_chain_ms_per_frame", summary(chain)},
          {"speedup_vs_reference", median(ref) / median(ours)},
          {"speedup_vs_opencv_chain", median(chain) / median(ours)},
          {"library_query_ms", query}};
}

}  // namespace handsight
