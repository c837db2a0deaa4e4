// Evaluation and bench of the desk app (seed 003 §5 Table 1, §4.2 timing).
#include "desk_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "desk_dcv_direct.hpp"
#include "handsight/apps/desk/desk.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/io/sources.hpp"

namespace handsight {

namespace {

// Seed 003 §5: the five test positions on a 1024 x 768 screen.
const cv::Point2d kTargets[5] = {{100, 100}, {924, 100}, {512, 384}, {100, 668}, {924, 668}};

StereoRig rig_of(Source& src, const std::string& what) {
  const SourceCalibration cal = src.info().calibration;
  cv::FileStorage fs = cal.open();
  return StereoRig::read(fs.root(), what);
}

DeskAppOptions desk_options(const RunOptions& opt) {
  Config c;
  for (const auto& [k, v] : opt.set)
    if (k != "picture_frame") c.set_override(k, v);
  return desk_app_schema().read(c);
}

std::string with_option(const std::string& spec, const std::string& kv) {
  return spec + (spec.find('?') == std::string::npos ? "?" : "&") + kv;
}

struct Interval {
  int64_t begin = 0, end = 0;  // [begin, end)
};

/// The screen as `calibrate screen` finds it on the stream's circles (never the simulator's truth).
geometry::ScreenCalibration calibrate_stream_screen(const std::string& base, const std::string& seed) {
  auto circles_src = open_source(with_option(with_option(base, "circles=1&frames=100"), seed));
  const StereoRig circles_rig = rig_of(*circles_src, "sim:desk?circles=1");
  auto circles = geometry::capture_screen_circles(*circles_src, circles_rig, {1024, 768}, {});
  return geometry::solve_screen_calibration(circles_rig, {1024, 768}, std::move(circles));
}

}  // namespace

nlohmann::json run_desk_eval(const RunOptions& opt) {
  cv::setNumThreads(1);
  const std::string base = opt.source.empty() ? "sim:desk" : opt.source;
  if (base.rfind("sim:desk", 0) != 0) throw InputError("eval desk: the source must be sim:desk (it needs the truth)");
  const std::string seed = "seed=" + std::to_string(opt.seed);
  // 1. The screen, calibrated by the circle path (not the simulator's truth).
  geometry::ScreenCalibration screen = calibrate_stream_screen(base, seed);
  if (!opt.out_dir.empty()) screen.save(opt.out_dir + "/screen.yml");

  // 2. The pointing hand, tracked frame by frame.
  const int64_t frames = opt.frames > 0 ? opt.frames : 1200;
  auto src = open_source(with_option(with_option(base, "frames=" + std::to_string(frames)), seed));
  DeskTracker tracker(rig_of(*src, base), screen, desk_options(opt));
  std::vector<std::vector<double>> ex(5), ey(5), ed(5);
  constexpr size_t kSamples = 100;
  std::vector<Interval> truth_touches, found_touches;
  bool truth_down = false, found_down = false;
  int64_t visible = 0, tracked = 0;
  const int64_t picture_frame = std::stoll(opt.get("picture_frame", "60"));
  std::unique_ptr<std::ofstream> samples;
  if (!opt.out_dir.empty()) samples = std::make_unique<std::ofstream>(opt.out_dir + "/desk_samples.jsonl");
  Frame f;
  int64_t i = 0;
  for (; src->read(f); ++i) {
    tracker.process(f.color, f.right, f.timestamp);
    if (i == picture_frame && !opt.out_dir.empty()) {
      cv::Mat pic;
      tracker.draw(f.color, f.right, pic);
      cv::imwrite(opt.out_dir + "/desk_annotated.png", pic);
    }
    const auto& tip = f.truth["fingertip"];
    const bool touch = tip.is_object() && tip["touch"].get<bool>();
    if (touch && !truth_down) truth_touches.push_back({i, i + 1});
    if (touch) truth_touches.back().end = i + 1;
    truth_down = touch;
    bool down = false;
    for (const auto& p : tracker.pointers()) down = down || (p.touching && !p.lost);
    if (down && !found_down) found_touches.push_back({i, i + 1});
    if (down) found_touches.back().end = i + 1;
    found_down = down;
    if (!tip.is_object() || !tip["visible_left"].get<bool>() || !tip["visible_right"].get<bool>()) continue;
    ++visible;
    const auto& ptrs = tracker.pointers();
    const DeskPointer* best = nullptr;
    for (const auto& p : ptrs)
      if (!p.lost && (!best || p.track < best->track)) best = &p;
    if (!best) continue;
    ++tracked;
    const cv::Point2d ts(tip["screen"][0].get<double>(), tip["screen"][1].get<double>());
    if (samples)
      *samples << nlohmann::json{{"frame", i},
                                 {"phase", tip["phase"]},
                                 {"truth_screen", {ts.x, ts.y}},
                                 {"screen", {best->screen.x, best->screen.y}},
                                 {"truth_left", tip["left"]},
                                 {"left", {best->image.x, best->image.y}},
                                 {"truth_distance_mm", tip["distance_mm"]},
                                 {"distance_mm", best->plane_distance_mm},
                                 {"pointers", ptrs.size()}}
                      .dump()
               << "\n";
    int k = 0;
    for (int j = 1; j < 5; ++j)
      if (cv::norm(ts - kTargets[j]) < cv::norm(ts - kTargets[k])) k = j;
    if (ex[k].size() >= kSamples) continue;
    ex[k].push_back(best->screen.x - ts.x);
    ey[k].push_back(best->screen.y - ts.y);
    ed[k].push_back(best->plane_distance_mm - tip["distance_mm"].get<double>());
  }
  nlohmann::json targets = nlohmann::json::array();
  double worst_screen = 0, worst_dist = 0;
  for (int k = 0; k < 5; ++k) {
    const double mx = mean(ex[k]), my = mean(ey[k]), md = mean(ed[k]);
    worst_screen = std::max({worst_screen, std::abs(mx), std::abs(my)});
    worst_dist = std::max(worst_dist, std::abs(md));
    targets.push_back({{"screen", {kTargets[k].x, kTargets[k].y}},
                       {"samples", ex[k].size()},
                       {"mean_err_x_px", mx},
                       {"mean_err_y_px", my},
                       {"std_x_px", stddev(ex[k])},
                       {"std_y_px", stddev(ey[k])},
                       {"mean_dist_err_mm", md},
                       {"std_dist_mm", stddev(ed[k])}});
  }
  // 3. Touches: a found touch is right when it overlaps a true one (one match each).
  std::vector<bool> truth_used(truth_touches.size(), false);
  int64_t tp = 0;
  std::vector<double> latency;
  for (const auto& ft : found_touches)
    for (size_t t = 0; t < truth_touches.size(); ++t) {
      if (truth_used[t] || ft.end <= truth_touches[t].begin || ft.begin >= truth_touches[t].end) continue;
      truth_used[t] = true;
      ++tp;
      latency.push_back(static_cast<double>(ft.begin - truth_touches[t].begin));
      break;
    }
  const double precision = found_touches.empty() ? 0 : double(tp) / double(found_touches.size());
  const double recall = truth_touches.empty() ? 0 : double(tp) / double(truth_touches.size());
  return {{"source", base},
          {"frames", i},
          {"frames_fingertip_visible", visible},
          {"frames_tracked", tracked},
          {"protocol", "samples binned to the nearest Table-1 target (sim:desk has no option to hold the tip there)"},
          {"targets", targets},
          {"worst_mean_screen_err_px", worst_screen},
          {"worst_mean_dist_err_mm", worst_dist},
          {"touches_true", truth_touches.size()},
          {"touches_found", found_touches.size()},
          {"touch_precision", precision},
          {"touch_recall", recall},
          {"press_latency_frames", latency.empty() ? 0.0 : median(latency)},
          {"calibration_residual_px", screen.residual_px},
          {"calibration_plane_rms_mm", screen.plane_rms_mm}};
}

nlohmann::json bench_desk(const RunOptions& opt) {
  cv::setNumThreads(1);
  const std::string base = opt.source.empty() ? "sim:desk" : opt.source;
  const std::string seed = "seed=" + std::to_string(opt.seed);
  const auto screen = calibrate_stream_screen(base, seed);
  const int64_t frames = opt.frames > 0 ? opt.frames : 120;
  auto src = open_source(with_option(with_option(base, "frames=" + std::to_string(frames)), seed));
  std::vector<Frame> pairs;
  Frame f;
  while (src->read(f)) pairs.push_back(f);
  DeskTracker tracker(rig_of(*src, base), screen, desk_options(opt));
  std::vector<double> ms;
  for (int rep = 0; rep < 2; ++rep)  // the first pass warms caches and allocations
    for (const auto& p : pairs) {
      const auto a = std::chrono::steady_clock::now();
      tracker.process(p.color, p.right, p.timestamp + rep * 1000.0);
      if (rep == 1)
        ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    }
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& s : stage_times(tracker.stages()))
    stages[s.name] = {{"median", s.median_ms}, {"p90", s.p90_ms}, {"calls", s.calls}};
  // A 2,000-code contour: the outline of a long finger-like blob.
  cv::Mat mask = cv::Mat::zeros(700, 1000, CV_8U);
  cv::ellipse(mask, {500, 350}, {430, 110}, 0, 0, 360, 255, cv::FILLED);
  std::vector<ChainContour> cs;
  trace_contours(mask, {}, cs);
  std::vector<uint8_t> codes;
  while (codes.size() < 2000) codes.insert(codes.end(), cs.at(0).codes.begin(), cs.at(0).codes.end());
  codes.resize(2000);
  std::vector<Dcv> scratch;
  const FingertipCriteria crit;
  int sink = 0;
  const auto fast = time_ms(20, 400, [&] { sink += find_fingertip(codes, crit, scratch); });
  const auto direct = time_ms(5, 100, [&] { sink += reference::fingertip_direct(codes, crit, scratch); });
  std::vector<Dcv> a, b;
  direction_cancellation_all(codes, crit.s, a);
  reference::dcv_direct(codes, crit.s, b);
  return {{"source", base},
          {"pairs", pairs.size()},
          {"image", {pairs.empty() ? 0 : pairs[0].color.cols, pairs.empty() ? 0 : pairs[0].color.rows}},
          {"ms_per_pair", {{"median", median(ms)}, {"p90", quantile(ms, 0.9)}}},
          {"stages", stages},
          {"fingertip_ms_2000", fast},
          {"fingertip_direct_ms_2000", direct},
          {"fingertip_same_vectors", a == b},
          {"checksum", sink}};
}

}  // namespace handsight
