// Evaluation and bench of the mocap app (seed 001): 3-D error, labels, IK error on sim:mocap
// against its truth; labels against the full-frame detector on a real video; speed.
#include "mocap_eval.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include <fmt/format.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "handsight/apps/mocap/mocap.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/options.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/io/sources.hpp"
#include "mocap_seed.hpp"
#include "stereo_bench.hpp"

namespace handsight {

namespace {

MocapAppOptions mocap_options(const RunOptions& opt) {
  Config c;
  for (const auto& [k, v] : opt.set)
    if (k != "distances" && k != "picture_frame") c.set_override(k, v);
  check_known_keys(c, mocap_app_schema().rows(), "mocap");  // a misspelt key is an error, as in `run`
  return mocap_app_schema().read(c);
}

std::string with_option(const std::string& spec, const std::string& kv) {
  return spec + (spec.find('?') == std::string::npos ? "?" : "&") + kv;
}

cv::Point3d xyz(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }
cv::Point2d xy(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>()}; }

/// {median, p95, n}; null figures when nothing was measured (an empty run is not a 0 mm error).
nlohmann::json med_p95(const std::vector<double>& v) {
  if (v.empty()) return {{"median", nullptr}, {"p95", nullptr}, {"n", 0}};
  return {{"median", median(v)}, {"p95", quantile(v, 0.95)}, {"n", v.size()}};
}
nlohmann::json ratio_or_null(int64_t num, int64_t den) {
  return den > 0 ? nlohmann::json(double(num) / double(den)) : nlohmann::json(nullptr);
}

/// The truth of effector e (head, left, right) in a sim:mocap frame; null when absent.
const nlohmann::json* truth_of(const nlohmann::json& t, int e) {
  if (e == kMocapHead) return t.contains("head") ? &t["head"] : nullptr;
  for (const auto& h : t["hands"])
    if (h["side"] == (e == kMocapLeft ? "left" : "right")) return &h;
  return nullptr;
}

struct SimScores {
  std::vector<double> head, hand, ratio, ik;
  int64_t frames = 0, label_frames = 0, label_correct = 0;
  std::array<int64_t, 3> effector_scored{0, 0, 0}, effector_correct{0, 0, 0};
};

/// One sim:mocap run at one distance into `sc`. Labels: a frame counts when all three are
/// visible in the left view and no two truth points share a region; it is right when each
/// effector's labelled region is the one holding its truth point (the region nearest it).
void score_sim_run(const std::string& spec, const MocapAppOptions& o, SimScores& sc, const std::string& picture) {
  auto src = open_source(spec);
  MocapTracker tracker(StereoRig::read(src->info().calibration, spec), o);
  Frame f;
  int64_t i = 0;
  for (; src->read(f); ++i) {
    tracker.process(f.color, f.right, f.timestamp);
    if (!picture.empty() && i == 45) {
      cv::Mat pic;
      tracker.draw(f.color, f.right, pic);
      cv::imwrite(picture, pic);
    }
    const auto& t = f.truth;
    const auto& regions = tracker.regions(0);
    const auto& labels = tracker.labels();
    // Labels.
    std::array<int, 3> truth_region{-1, -1, -1};
    bool all_visible = true;
    for (int e = 0; e < 3; ++e) {
      // In the left view: the truth point projects inside the image. (Not the occlusion test: a
      // palm centre behind its own curled fingers is still inside its hand's region.)
      const nlohmann::json* te = truth_of(t, e);
      const cv::Point2d p = te ? xy((*te)["left"]) : cv::Point2d(-1, -1);
      if (!te || p.x < 0 || p.y < 0 || p.x >= f.color.cols || p.y >= f.color.rows) {
        all_visible = false;
        continue;
      }
      double bd = 1e300;
      for (size_t r = 0; r < regions.size(); ++r) {
        const cv::Rect& b = regions[r].box;
        if (!b.contains(cv::Point(cvRound(p.x), cvRound(p.y)))) continue;
        const double d = cv::norm(regions[r].centre - p);
        if (d < bd) bd = d, truth_region[static_cast<size_t>(e)] = static_cast<int>(r);
      }
      ++sc.effector_scored[static_cast<size_t>(e)];
      if (truth_region[static_cast<size_t>(e)] >= 0 &&
          labels.region[static_cast<size_t>(e)] == truth_region[static_cast<size_t>(e)])
        ++sc.effector_correct[static_cast<size_t>(e)];
    }
    const bool distinct =
        truth_region[0] != truth_region[1] && truth_region[0] != truth_region[2] && truth_region[1] != truth_region[2];
    if (all_visible && distinct && truth_region[0] >= 0 && truth_region[1] >= 0 && truth_region[2] >= 0) {
      ++sc.label_frames;
      sc.label_correct += labels.region == truth_region;
    }
    // 3-D: every measured effector against its truth point (mid-face surface, palm centre).
    const auto& eff = tracker.effectors();
    for (int e = 0; e < 3; ++e) {
      const nlohmann::json* te = truth_of(t, e);
      const auto& s = eff[static_cast<size_t>(e)];
      if (!te || !s.valid || !(*te)["visible_left"].get<bool>() || !(*te)["visible_right"].get<bool>()) continue;
      const cv::Point3d X = xyz((*te)["world"]);
      const double err = cv::norm(s.world - X);
      (e == kMocapHead ? sc.head : sc.hand).push_back(err);
      sc.ratio.push_back(std::abs(cv::norm(s.world) - cv::norm(X)) / cv::norm(X));
    }
    if (const auto& pose = tracker.pose()) {
      sc.ik.push_back(pose->hand_error_mm[0]);
      sc.ik.push_back(pose->hand_error_mm[1]);
    }
  }
  sc.frames += i;
}

nlohmann::json eval_sim(const RunOptions& opt) {
  cv::setNumThreads(1);
  const std::string base = opt.source.empty() ? "sim:mocap?calibration=1" : opt.source;
  const MocapAppOptions o = mocap_options(opt);
  const int64_t frames = opt.frames > 0 ? opt.frames : 240;
  std::vector<double> distances;
  {
    std::string list = opt.get("distances", base.find("distance=") == std::string::npos ? "1150,1500,2000,2500" : "");
    for (size_t at = 0; !list.empty();) {
      const size_t comma = list.find(',', at);
      distances.push_back(std::stod(list.substr(at, comma - at)));
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    if (distances.empty()) distances.push_back(-1);  // the source's own
  }
  SimScores near;  // runs at <= 2 m
  nlohmann::json by = nlohmann::json::array();
  int64_t all_frames = 0;
  for (double d : distances) {
    std::string spec =
        with_option(with_option(base, fmt::format("frames={}", frames)), fmt::format("seed={}", opt.seed));
    if (d > 0) spec = with_option(spec, fmt::format("distance={:.0f}", d));
    SimScores sc;
    const std::string pic = opt.out_dir.empty() ? "" : fmt::format("{}/mocap_{:.0f}.png", opt.out_dir, d);
    score_sim_run(spec, o, sc, pic);
    all_frames += sc.frames;
    by.push_back({{"distance_mm", d},
                  {"frames", sc.frames},
                  {"head_error_mm", med_p95(sc.head)},
                  {"hand_error_mm", med_p95(sc.hand)},
                  {"label_accuracy", ratio_or_null(sc.label_correct, sc.label_frames)},
                  {"label_frames", sc.label_frames},
                  {"distance_error_ratio", sc.ratio.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(sc.ratio))},
                  {"ik_error_mm", med_p95(sc.ik)}});
    if (d <= 2000) {
      near.head.insert(near.head.end(), sc.head.begin(), sc.head.end());
      near.hand.insert(near.hand.end(), sc.hand.begin(), sc.hand.end());
      near.ratio.insert(near.ratio.end(), sc.ratio.begin(), sc.ratio.end());
      near.ik.insert(near.ik.end(), sc.ik.begin(), sc.ik.end());
      near.label_frames += sc.label_frames, near.label_correct += sc.label_correct;
      for (int e = 0; e < 3; ++e)
        near.effector_scored[static_cast<size_t>(e)] += sc.effector_scored[static_cast<size_t>(e)],
            near.effector_correct[static_cast<size_t>(e)] += sc.effector_correct[static_cast<size_t>(e)];
    }
  }
  nlohmann::json per = nlohmann::json::object();
  for (int e = 0; e < 3; ++e)
    per[mocap_effector_name(e)] =
        ratio_or_null(near.effector_correct[static_cast<size_t>(e)], near.effector_scored[static_cast<size_t>(e)]);
  return {{"source", base},
          {"seed", opt.seed},
          {"frames", all_frames},
          {"scope",
           "head_error_mm, hand_error_mm, label_accuracy, distance_error_ratio, ik_error_mm: the runs at <= 2 m"},
          {"head_error_mm", med_p95(near.head)},
          {"hand_error_mm", med_p95(near.hand)},
          {"label_accuracy", ratio_or_null(near.label_correct, near.label_frames)},
          {"label_frames", near.label_frames},
          {"label_accuracy_per_effector", per},
          {"distance_error_ratio", near.ratio.empty() ? nlohmann::json(nullptr) : nlohmann::json(median(near.ratio))},
          {"ik_error_mm", med_p95(near.ik)},
          {"by_distance", by}};
}

/// Mono video: does the region-limited detector with persistence keep up with the full-frame one?
nlohmann::json eval_video(const RunOptions& opt) {
  cv::setNumThreads(1);
  const MocapAppOptions o = mocap_options(opt);
  auto src = open_source(opt.source);
  MocapLabeller labeller(o);
  cv::CascadeClassifier full;
  if (!full.load(mocap_cascade_path(o.labels.cascade))) throw InputError("eval mocap: cannot read the face cascade");
  Frame f;
  int64_t frames = 0, with_face = 0, labelled = 0;
  cv::Mat gray;
  std::vector<cv::Rect> faces;
  for (; src->read(f) && (opt.frames <= 0 || frames < opt.frames); ++frames) {
    labeller.process(f.color);
    cv::cvtColor(f.color, gray, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(gray, gray);
    faces.clear();
    full.detectMultiScale(gray, faces, o.labels.scale_factor, o.labels.min_neighbors, 0,
                          cv::Size(o.labels.min_face_px, o.labels.min_face_px));
    if (faces.empty()) continue;
    ++with_face;
    const cv::Rect face = *std::max_element(faces.begin(), faces.end(),
                                            [](const cv::Rect& a, const cv::Rect& b) { return a.area() < b.area(); });
    const cv::Point centre = (face.tl() + face.br()) / 2;
    const int h = labeller.labels().region[kMocapHead];
    if (h >= 0 && labeller.regions()[static_cast<size_t>(h)].box.contains(centre)) ++labelled;
  }
  return {{"source", opt.source},
          {"frames", frames},
          {"frames_with_face", with_face},
          {"head_labelled_frames", labelled},
          {"head_label_ratio", with_face ? double(labelled) / double(with_face) : 0.0}};
}

}  // namespace

nlohmann::json run_mocap_eval(const RunOptions& opt) {
  if (opt.source.empty() || opt.source.rfind("sim:mocap", 0) == 0) return eval_sim(opt);
  if (opt.source.rfind("sim:", 0) == 0)
    throw InputError("eval mocap: the simulator source must be sim:mocap (it needs its truth), got '" + opt.source +
                     "'");
  return eval_video(opt);
}

nlohmann::json bench_mocap(const RunOptions& opt) {
  cv::setNumThreads(1);
  const std::string base = opt.source.empty() ? "sim:mocap" : opt.source;
  const int64_t frames = opt.frames > 0 ? opt.frames : 90;
  const std::string spec =
      with_option(with_option(base, fmt::format("frames={}", frames)), fmt::format("seed={}", opt.seed));
  auto src = open_source(spec);
  std::vector<Frame> pairs;
  Frame f;
  while (src->read(f)) pairs.push_back(f);
  if (pairs.empty()) throw InputError("bench mocap: '" + spec + "' gave no frames");
  const MocapAppOptions o = mocap_options(opt);
  MocapTracker tracker(StereoRig::read(src->info().calibration, spec), o);
  const std::vector<double> ms = time_stereo_pairs(tracker, pairs);
  const nlohmann::json stages = stage_times_json(tracker.stages());
  // The seed's way on the same pairs: both views segmented, Haar on the whole left frame.
  const auto& sk = o.skin;
  reference::SeedMocap seed(mocap_cascade_path(o.labels.cascade), cv::Scalar(sk.h_min, sk.s_min, sk.v_min),
                            cv::Scalar(sk.h_max, sk.s_max, sk.v_max), sk.median);
  reference::SeedMocapResult r;
  std::vector<double> seed_ms;
  for (int rep = 0; rep < 2; ++rep)
    for (const auto& p : pairs) {
      const auto a = std::chrono::steady_clock::now();
      seed.process(p.color, p.right, r);
      if (rep == 1)
        seed_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    }
  return {
      {"source", base},        {"seed", opt.seed},
      {"pairs", pairs.size()}, {"image", {pairs[0].color.cols, pairs[0].color.rows}},
      {"threads", 1},          {"ms_per_pair", {{"median", median(ms)}, {"p90", quantile(ms, 0.9)}}},
      {"stages", stages},      {"seed_ms_per_pair", {{"median", median(seed_ms)}, {"p90", quantile(seed_ms, 0.9)}}}};
}

}  // namespace handsight
