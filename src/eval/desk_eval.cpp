// Evaluation and bench of the desk app (seed 003 §5 Table 1, §4.2 timing).
#include "desk_eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include <fmt/format.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "desk_dcv_direct.hpp"
#include "handsight/apps/desk/desk.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/options.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/eval/desk.hpp"
#include "handsight/io/sources.hpp"
#include "stereo_bench.hpp"

namespace handsight {

namespace {

// Seed 003 §5: the five test positions on a 1024 x 768 screen.
const cv::Point2d kTargets[5] = {{100, 100}, {924, 100}, {512, 384}, {100, 668}, {924, 668}};

DeskAppOptions desk_options(const RunOptions& opt) {
  Config c;
  for (const auto& [k, v] : opt.set)
    if (k != "picture_frame" && k != "content") c.set_override(k, v);  // the eval's own keys
  check_known_keys(c, desk_app_schema().rows(), "desk");  // a misspelt key is an error, as in `run`
  return desk_app_schema().read(c);
}

std::string with_option(const std::string& spec, const std::string& kv) {
  return spec + (spec.find('?') == std::string::npos ? "?" : "&") + kv;
}

struct Interval {
  int64_t begin = 0, end = 0;  // [begin, end)
};

}  // namespace

geometry::ScreenCalibration calibrate_sim_desk_screen(const std::string& stream_spec, uint64_t seed,
                                                      const std::string& out_path) {
  geometry::ScreenCaptureOptions co;
  auto src = open_source(
      with_option(stream_spec, "circles=1&hand=0&frames=" + std::to_string((co.circles + 1) * co.circle_frames) +
                                   "&seed=" + std::to_string(seed)));
  const SourceSpec spec = SourceSpec::parse(src->info().spec);
  const cv::Size ss(static_cast<int>(spec.option_number("screen_width", 1024)),
                    static_cast<int>(spec.option_number("screen_height", 768)));
  const StereoRig rig = StereoRig::read(src->info().calibration, "sim:desk?circles=1");
  auto circles = geometry::capture_screen_circles(*src, rig, ss, co);
  auto cal = geometry::solve_screen_calibration(rig, ss, std::move(circles));
  if (!out_path.empty()) cal.save(out_path, &rig);
  return cal;
}

namespace {

/// Table 1 (seed 003 §5): the hand visits the five targets in order and rests its tip on each
/// for kHoldFrames; after kSettleFrames (the filter converging) 100 samples per target.
constexpr int kHoldFrames = 120, kSettleFrames = 10;
constexpr size_t kSamples = 100;

const DeskPointer* first_pointer(const DeskTracker& t) {
  const DeskPointer* best = nullptr;
  for (const auto& p : t.pointers())
    if (!p.lost && (!best || p.track < best->track)) best = &p;
  return best;
}

nlohmann::json table1(const std::string& base, const std::string& seed, const std::string& content,
                      const geometry::ScreenCalibration& screen, const DeskAppOptions& dopt, std::ostream* samples,
                      const std::string& out_dir) {
  std::string targets;
  for (const auto& t : kTargets) targets += (targets.empty() ? "" : ";") + fmt::format("{:.0f},{:.0f}", t.x, t.y);
  // 5 segments of glide + descend + hold + lift (2.61 s + hold) at 30 fps, and a margin.
  const int64_t frames = 5 * (79 + kHoldFrames) + 10;
  auto src = open_source(with_option(base, fmt::format("targets={}&hold_frames={}&content={}&frames={}&{}", targets,
                                                       kHoldFrames, content, frames, seed)));
  DeskTracker tracker(StereoRig::read(src->info().calibration, base), screen, dopt);
  std::vector<std::vector<double>> ex(5), ey(5), ed(5);
  std::vector<std::vector<cv::Point3d>> raw(5);  // the triangulated (unfiltered) tip while it rests
  std::vector<int> missed(5, 0);
  Frame f;
  int hold = -1, last_target = -1;
  for (int64_t i = 0; src->read(f); ++i) {
    tracker.process(f.color, f.right, f.timestamp);
    const auto& tip = f.truth["fingertip"];
    if (!tip.is_object() || tip["phase"] != "touch") {
      hold = -1;
      continue;
    }
    const int k = tip["target"].get<int>();
    hold = k == last_target && hold >= 0 ? hold + 1 : 0;
    last_target = k;
    if (hold == kSettleFrames + kSamples / 2 && !out_dir.empty()) {  // one picture per target, mid-hold
      cv::Mat pic;
      tracker.draw(f.color, f.right, pic);
      cv::imwrite(fmt::format("{}/desk_table1_{}.png", out_dir, k + 1), pic);
    }
    if (k < 0 || k >= 5 || hold < kSettleFrames || ex[static_cast<size_t>(k)].size() >= kSamples) continue;
    const DeskPointer* p = first_pointer(tracker);
    if (!p) {
      ++missed[static_cast<size_t>(k)];
      continue;
    }
    const cv::Point2d ts(tip["screen"][0].get<double>(), tip["screen"][1].get<double>());
    const double td = tip["distance_mm"].get<double>();
    for (const auto& tr : tracker.tracks())
      if (tr.id == p->track && tr.measured) raw[static_cast<size_t>(k)].push_back(tr.measured_world);
    ex[static_cast<size_t>(k)].push_back(p->screen.x - ts.x);
    ey[static_cast<size_t>(k)].push_back(p->screen.y - ts.y);
    ed[static_cast<size_t>(k)].push_back(p->plane_distance_mm - td);
    if (samples)
      *samples << nlohmann::json{{"protocol", "table1"},
                                 {"frame", i},
                                 {"target", k},
                                 {"truth_screen", {ts.x, ts.y}},
                                 {"screen", {p->screen.x, p->screen.y}},
                                 {"truth_distance_mm", td},
                                 {"distance_mm", p->plane_distance_mm}}
                      .dump()
               << "\n";
  }
  // Seed 003 §4.3: R "approximated using variance in static gesture": per axis, the variance of
  // the raw 3-D tip about its mean while it rests on a target, averaged over the targets.
  cv::Vec3d var(0, 0, 0);
  int used = 0;
  for (const auto& r : raw) {
    if (r.size() < 10) continue;
    cv::Vec3d m(0, 0, 0), v(0, 0, 0);
    for (const auto& P : r) m += cv::Vec3d(P.x, P.y, P.z);
    m /= static_cast<double>(r.size());
    for (const auto& P : r) {
      const cv::Vec3d d = cv::Vec3d(P.x, P.y, P.z) - m;
      v += d.mul(d);
    }
    var += v / static_cast<double>(r.size() - 1);
    ++used;
  }
  if (used > 0) var /= used;
  nlohmann::json out = {{"static_hold_var_mm2", {var[0], var[1], var[2]}}, {"targets", nlohmann::json::array()}};
  for (size_t k = 0; k < 5; ++k)
    out["targets"].push_back({{"screen", {kTargets[k].x, kTargets[k].y}},
                              {"samples", ex[k].size()},
                              {"missed", missed[k]},
                              {"mean_err_x_px", mean(ex[k])},
                              {"mean_err_y_px", mean(ey[k])},
                              {"std_x_px", stddev(ex[k])},
                              {"std_y_px", stddev(ey[k])},
                              {"mean_dist_err_mm", mean(ed[k])},
                              {"std_dist_mm", stddev(ed[k])}});
  return out;
}

}  // namespace

nlohmann::json run_desk_eval(const RunOptions& opt) {
  cv::setNumThreads(1);
  const std::string base = opt.source.empty() ? "sim:desk" : opt.source;
  if (base.rfind("sim:desk", 0) != 0) throw InputError("eval desk: the source must be sim:desk (it needs the truth)");
  const std::string seed = "seed=" + std::to_string(opt.seed);
  const std::string content = opt.get("content", "windows");
  if (content != "windows" && content != "plain")
    throw InputError("eval desk: --set content=" + content + " must be plain or windows");
  const DeskAppOptions dopt = desk_options(opt);
  // 1. The screen, calibrated by the circle path (not the simulator's truth).
  geometry::ScreenCalibration screen =
      calibrate_sim_desk_screen(base, opt.seed, opt.out_dir.empty() ? "" : opt.out_dir + "/screen.yml");
  std::unique_ptr<std::ofstream> samples;
  if (!opt.out_dir.empty()) samples = std::make_unique<std::ofstream>(opt.out_dir + "/desk_samples.jsonl");

  // 2. Table 1: the five targets, 100 samples each while the tip rests on them.
  const nlohmann::json t1 = table1(base, seed, content, screen, dopt, samples.get(), opt.out_dir);
  const nlohmann::json& targets = t1["targets"];
  double worst_screen = 0, worst_dist = 0;
  for (const auto& t : targets) {
    worst_screen = std::max(
        {worst_screen, std::abs(t["mean_err_x_px"].get<double>()), std::abs(t["mean_err_y_px"].get<double>())});
    worst_dist = std::max(worst_dist, std::abs(t["mean_dist_err_mm"].get<double>()));
  }

  // 3. Touches over the tapping sequence (random targets on the screen, glide, tap, lift).
  const int64_t frames = opt.frames > 0 ? opt.frames : 1200;
  auto src = open_source(with_option(base, fmt::format("content={}&frames={}&{}", content, frames, seed)));
  DeskTracker tracker(StereoRig::read(src->info().calibration, base), screen, dopt);
  std::vector<Interval> truth_touches, found_touches;
  bool truth_down = false, found_down = false;
  int64_t visible = 0, tracked = 0;
  const int64_t picture_frame = std::stoll(opt.get("picture_frame", "60"));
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
    const DeskPointer* best = first_pointer(tracker);
    if (!best) continue;
    ++tracked;
    if (samples)
      *samples << nlohmann::json{{"protocol", "taps"},
                                 {"frame", i},
                                 {"phase", tip["phase"]},
                                 {"truth_screen", tip["screen"]},
                                 {"screen", {best->screen.x, best->screen.y}},
                                 {"truth_left", tip["left"]},
                                 {"left", {best->image.x, best->image.y}},
                                 {"truth_distance_mm", tip["distance_mm"]},
                                 {"distance_mm", best->plane_distance_mm},
                                 {"pointers", tracker.pointers().size()}}
                      .dump()
               << "\n";
  }
  // 3. Touches: a found touch is right when it overlaps a true one (one match each).
  std::vector<bool> truth_used(truth_touches.size(), false);
  int64_t tp = 0;
  std::vector<double> latency;
  nlohmann::json false_touches = nlohmann::json::array(), missed_touches = nlohmann::json::array();
  for (const auto& ft : found_touches) {
    bool matched = false;
    for (size_t t = 0; t < truth_touches.size() && !matched; ++t) {
      if (truth_used[t] || ft.end <= truth_touches[t].begin || ft.begin >= truth_touches[t].end) continue;
      truth_used[t] = matched = true;
      ++tp;
      latency.push_back(static_cast<double>(ft.begin - truth_touches[t].begin));
    }
    if (!matched) false_touches.push_back({ft.begin, ft.end});
  }
  for (size_t t = 0; t < truth_touches.size(); ++t)
    if (!truth_used[t]) missed_touches.push_back({truth_touches[t].begin, truth_touches[t].end});
  const double precision = found_touches.empty() ? 0 : double(tp) / double(found_touches.size());
  const double recall = truth_touches.empty() ? 0 : double(tp) / double(truth_touches.size());
  return {{"source", base},
          {"seed", opt.seed},
          {"content", content},
          {"frames", i},
          {"frames_fingertip_visible", visible},
          {"frames_tracked", tracked},
          {"protocol",
           fmt::format("Table 1: sim:desk targets=the five, hold_frames={}, tip resting 3.5 mm above the screen; "
                       "samples {}..{} of each hold; error = estimate - truth tip. Touches: {} frames of random "
                       "targets (glide, tap, lift); a found touch counts once when it overlaps a true one",
                       kHoldFrames, kSettleFrames, kSettleFrames + kSamples - 1, frames)},
          {"targets", targets},
          {"static_hold_var_mm2", t1["static_hold_var_mm2"]},
          {"worst_mean_screen_err_px", worst_screen},
          {"worst_mean_dist_err_mm", worst_dist},
          {"touches_true", truth_touches.size()},
          {"touches_found", found_touches.size()},
          {"false_touches_frames", false_touches},
          {"missed_touches_frames", missed_touches},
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
  const auto screen = calibrate_sim_desk_screen(base, opt.seed);
  const int64_t frames = opt.frames > 0 ? opt.frames : 120;
  auto src = open_source(with_option(with_option(base, "frames=" + std::to_string(frames)), seed));
  std::vector<Frame> pairs;
  Frame f;
  while (src->read(f)) pairs.push_back(f);
  DeskTracker tracker(StereoRig::read(src->info().calibration, base), screen, desk_options(opt));
  const std::vector<double> ms = time_stereo_pairs(tracker, pairs);
  const nlohmann::json stages = stage_times_json(tracker.stages());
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
