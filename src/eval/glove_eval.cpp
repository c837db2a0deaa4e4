// `handsight eval glove`: ours vs the seed's matcher on the same frames (seed 000 §4.1 tested
// by eye on a 3-D model; here against exact simulator truth).
#include "glove_eval.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "glove_seed_matcher.hpp"
#include "glove_truth.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/options.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/source.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/io/sources.hpp"

namespace fs = std::filesystem;

namespace handsight {

namespace {

/// Appends `key=value` to a sim source string unless the key is already given.
std::string with_default(std::string src, const std::string& key, const std::string& value) {
  const SourceSpec spec = SourceSpec::parse(src);
  if (spec.options.count(key)) return src;
  src += (src.find('?') == std::string::npos ? "?" : "&") + key + "=" + value;
  return src;
}

std::vector<reference::SeedColor> seed_colors(const std::vector<ColorBlob>& blobs) {
  std::vector<reference::SeedColor> c(blobs.size());
  for (size_t i = 0; i < blobs.size(); ++i) c[i] = {blobs[i].centroid, blobs[i].area};
  return c;
}

}  // namespace

namespace {

/// One stream. `pos_err_out` (optional) gets every scored frame's position error (px).
nlohmann::json run_glove_stream(const RunOptions& opt, std::vector<double>* pos_err_out) {
  const int64_t frames = opt.frames > 0 ? opt.frames : 1000;
  std::string source = opt.source.empty() ? "sim:glove" : opt.source;
  const bool sim = source.rfind("sim:glove", 0) == 0;
  // The stream's own keys: `--set drift=2` / `clutter=0` choose the simulator's lighting and
  // clutter (the source string's own value wins); every other key is the tracker's.
  const auto stream_key = [](const std::string& k) { return k == "drift" || k == "clutter"; };
  if (!sim)
    for (const auto& [k, v] : opt.set)
      if (stream_key(k)) throw InputError("eval glove: --set " + k + " applies to sim:glove streams only");
  if (sim) {
    // The conditions: lighting / white-balance drift and glove-coloured clutter (the
    // scene's defaults, made explicit), a stream seed unlike the library's (1000+).
    source = with_default(source, "drift", opt.get("drift", "1"));
    source = with_default(source, "clutter", opt.get("clutter", "1"));
    source = with_default(source, "seed", std::to_string(opt.seed));
    source = with_default(source, "frames", std::to_string(frames));
  }
  Config config;
  for (const auto& [k, v] : opt.set)
    if (!stream_key(k)) config.set_override(k, v);
  check_known_keys(config, glove_app_schema().rows(), "glove");  // a misspelt key is an error, as in `run`
  GloveTracker tracker = make_glove_tracker(config);
  const PoseLibrary& lib = tracker.library();

  // The seed's library: the same entries, as appendix A would have published them.
  std::vector<reference::SeedLibraryEntry> seed_lib;
  for (const auto& e : lib.entries) {
    std::vector<reference::SeedColor> c(e.centroids.size());
    for (size_t i = 0; i < c.size(); ++i) c[i] = {e.centroids[i], e.color_present[i] ? 1000 : 0};
    seed_lib.push_back({e.pose, reference::seed_identifier(c), e.centroids, e.color_present, e.center});
  }

  auto src = open_source(source);
  if (!opt.out_dir.empty()) fs::create_directories(opt.out_dir);
  Progress progress("eval glove", frames, opt.progress);
  GloveResult r;
  Frame f;
  PoseIndex truth_index;
  truth_index.build(lib);
  std::vector<ColorObservation> truth_obs;
  PoseIdentifier truth_id;
  int64_t truth_correct = 0, truth_full_correct = 0, truth_full_rot = 0, blob_right = 0, blob_wrong = 0,
          blob_missing = 0, blob_extra = 0;
  GloveResult truth_result;
  int64_t n = 0, scored = 0, correct = 0, correct_rot = 0, seed_correct = 0, no_glove = 0, pictures = 0;
  std::vector<double> pos_err, seed_pos_err, ms;
  std::map<std::string, std::map<std::string, int>> confusion;
  std::map<std::string, int> per_pose_total, per_pose_correct, rotation_confusion;
  // drift=2 streams: top-1 per exposure step and per colour-temperature band of the light.
  std::map<std::string, std::pair<int, int>> by_light;  // key -> (scored, correct)
  while (n < frames && src->read(f)) {
    ++n;
    const auto t0 = std::chrono::steady_clock::now();
    tracker.process(f.color, r);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    progress.tick();
    const auto& t = f.truth;
    if (!glove_frame_scored(t)) continue;
    ++scored;
    const std::string truth_pose = t["pose"].get<std::string>();
    const cv::Point2d truth_center(t["hand"]["center"][0].get<double>(), t["hand"]["center"][1].get<double>());
    ++per_pose_total[truth_pose];
    // Ours.
    std::string ours = "(none)";
    if (r.match.valid()) {
      const auto& e = lib.entries[r.match.entry];
      ours = e.pose;
      if (ours == truth_pose) {
        ++correct;
        ++per_pose_correct[truth_pose];
        const bool rot_ok = same_glove_rotation(t, r.rotation);
        correct_rot += rot_ok;
        if (!rot_ok && t.contains("rotation")) {
          char key[96];
          std::snprintf(key, sizeof key, "%g,%g,%g -> %g,%g,%g", t["rotation"][0].get<double>(),
                        t["rotation"][1].get<double>(), t["rotation"][2].get<double>(), r.rotation[0], r.rotation[1],
                        r.rotation[2]);
          ++rotation_confusion[key];
        }
      }
      if (r.placement.valid) pos_err.push_back(cv::norm(r.placement.center - truth_center));
    } else {
      ++no_glove;
    }
    if (t.contains("lighting") && t["lighting"].contains("kelvin")) {
      const double k = t["lighting"]["kelvin"].get<double>();
      const int ev = t["lighting"].value("ev_step", 0);
      const bool ok = ours == truth_pose;
      const char* band = k < 5000 ? "kelvin < 5000" : k < 8000 ? "kelvin 5000-8000" : "kelvin >= 8000";
      for (const std::string& key : {"ev " + std::to_string(ev), std::string(band)}) {
        ++by_light[key].first;
        by_light[key].second += ok;
      }
    }
    if (ours != truth_pose) {
      ++confusion[truth_pose][ours];
      if (!opt.out_dir.empty() && pictures < 12 && f.index % 20 == 19) {  // spread over the run
        cv::Mat pic;
        draw_glove_annotation(f.color, r, tracker, pic);
        cv::imwrite(
            (fs::path(opt.out_dir) / ("failure_" + std::to_string(f.index) + "_" + truth_pose + "_as_" + ours + ".png"))
                .string(),
            pic);
        ++pictures;
      }
    }
    // Diagnostic only (never fed back): our matcher on the truth patch centroids, i.e. with
    // perfect blobs — separates detection errors from matching errors.
    if (t["hand"].contains("patches") && t["hand"]["patches"].size() == r.blobs.size()) {
      const auto& P = t["hand"]["patches"];
      truth_obs.assign(P.size(), {});
      for (size_t c = 0; c < P.size(); ++c) {
        truth_obs[c].area = P[c].value("pixels", int64_t{0});
        if (truth_obs[c].area > 0 && P[c]["centroid"].is_array())
          truth_obs[c].centroid = {P[c]["centroid"][0].get<double>(), P[c]["centroid"][1].get<double>()};
        if (truth_obs[c].area > 0 && P[c].contains("covariance") && P[c]["covariance"].is_array() &&
            P[c]["covariance"].size() == 3)
          for (int k = 0; k < 3; ++k) truth_obs[c].covariance[k] = P[c]["covariance"][k].get<double>();
      }
      // The library's rule on rendered pixels, at this frame size (the rule counts pixels at 640 px width).
      const double scale = f.color.cols / 640.0;
      const int truth_min_area = std::max(4, static_cast<int>(std::lround(kSeedMinArea * scale * scale)));
      compute_identifier(truth_obs, truth_min_area, truth_id);
      // Detection quality: per colour, is our blob on the true patch (centroid within 8 px at
      // 640 px width), somewhere else (wrong component), or missing.
      for (size_t c = 0; c < P.size(); ++c) {
        const bool ours_present = r.identifier.color_present[c], truth_present = truth_obs[c].area >= truth_min_area;
        if (truth_present && ours_present)
          (cv::norm(r.blobs[c].centroid - truth_obs[c].centroid) <= 8.0 * scale ? blob_right : blob_wrong)++;
        else if (truth_present)
          ++blob_missing;
        else if (ours_present)
          ++blob_extra;
      }
      if (truth_id.colors_present() >= 2) {
        const PoseMatch m = truth_index.match(truth_id);
        truth_correct += m.valid() && lib.entries[m.entry].pose == truth_pose;
        tracker.match_identifier(truth_id, truth_result);  // the whole matcher (with re-rank)
        const bool full_ok = truth_result.match.valid() && lib.entries[truth_result.match.entry].pose == truth_pose;
        truth_full_correct += full_ok;
        truth_full_rot += full_ok && same_glove_rotation(t, truth_result.rotation);
      }
    }
    // The seed's: appendix A's string from the same blobs, appendix B's scan.
    const auto colors = seed_colors(r.blobs);
    const auto current = reference::seed_identifier(colors, kSeedMinArea);  // the seed's own rule
    double d = 0;
    const int k = reference::seed_match(seed_lib, current, &d);
    if (k >= 0) {
      seed_correct += seed_lib[k].pose == truth_pose;
      cv::Point2d c;
      if (reference::seed_place_hand(seed_lib[k], colors, c)) seed_pos_err.push_back(cv::norm(c - truth_center));
    }
  }
  progress.finish();
  if (scored == 0) throw InputError("eval glove: no frame of '" + source + "' carried glove truth to score");

  nlohmann::json conf = nlohmann::json::array();
  std::vector<std::tuple<int, std::string, std::string>> flat;
  for (const auto& [a, m] : confusion)
    for (const auto& [b, c] : m) flat.emplace_back(c, a, b);
  std::sort(flat.rbegin(), flat.rend());
  for (size_t i = 0; i < flat.size() && i < 15; ++i)
    conf.push_back({{"truth", std::get<1>(flat[i])}, {"got", std::get<2>(flat[i])}, {"frames", std::get<0>(flat[i])}});
  nlohmann::json per_pose = nlohmann::json::object();
  for (const auto& [p, total] : per_pose_total) per_pose[p] = static_cast<double>(per_pose_correct[p]) / total;

  nlohmann::json light = nlohmann::json::object();
  for (const auto& [key, sc] : by_light)
    light[key] = {{"frames", sc.first}, {"top1_accuracy", static_cast<double>(sc.second) / sc.first}};
  nlohmann::json out = {
      {"source", source},
      {"library", {{"entries", lib.entries.size()}, {"poses", lib.pose_counts().size()}}},
      {"frames", n},
      {"frames_scored", scored},
      {"top1_accuracy", static_cast<double>(correct) / scored},
      {"rotation_accuracy", static_cast<double>(correct_rot) / scored},
      {"position_error_px", median(pos_err)},
      {"position_error_px_p90", quantile(pos_err, 0.9)},
      {"frames_without_glove", no_glove},
      {"seed_top1_accuracy", static_cast<double>(seed_correct) / scored},
      {"seed_position_error_px", median(seed_pos_err)},
      {"truth_centroids_top1_accuracy", static_cast<double>(truth_correct) / scored},
      {"truth_centroids_full_matcher_top1_accuracy", static_cast<double>(truth_full_correct) / scored},
      {"truth_centroids_full_matcher_rotation_accuracy", static_cast<double>(truth_full_rot) / scored},
      {"rotation_given_pose", correct ? static_cast<double>(correct_rot) / correct : 0.0},
      {"blobs", {{"on_patch", blob_right}, {"elsewhere", blob_wrong}, {"missed", blob_missing}, {"extra", blob_extra}}},
      {"per_pose_top1", per_pose},
      {"rotation_confusions", rotation_confusion},
      {"confusions", conf},
      {"ms_per_frame_median", median(ms)},
      {"layout_refine",
       {{"rematches_per_frame", static_cast<double>(tracker.layout_rematches()) / std::max<int64_t>(1, n)},
        {"frames_refined", tracker.layout_refinements()}}},
      {"failure_pictures", pictures}};
  if (!light.empty()) out["top1_by_light"] = light;
  if (pos_err_out) *pos_err_out = std::move(pos_err);
  return out;
}

/// --seeds: each stream seed on its own sim:glove stream (the same --source otherwise), `jobs`
/// at once, then the figures per seed and pooled over all scored frames.
nlohmann::json run_glove_seeds(const RunOptions& opt) {
  const std::vector<uint64_t> seeds = parse_seed_list(opt.seeds);
  const std::string base = opt.source.empty() ? "sim:glove" : opt.source;
  if (base.rfind("sim:glove", 0) != 0)
    throw InputError("eval glove --seeds: the source must be a sim:glove stream, not '" + base + "'");
  if (SourceSpec::parse(base).options.count("seed"))
    throw InputError("eval glove --seeds: '" + base + "' names its own seed=; give the seeds with --seeds only");
  struct Stream {
    nlohmann::json result;
    std::vector<double> pos_err;
    std::string error;
  };
  std::vector<Stream> streams(seeds.size());
  std::atomic<size_t> next{0};
  std::mutex progress_mutex;
  Progress progress("eval glove seeds", static_cast<int64_t>(seeds.size()), opt.progress);
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < seeds.size();) {
      RunOptions one = opt;
      one.seeds.clear();
      one.progress = false;
      one.seed = seeds[i];
      if (!opt.out_dir.empty()) one.out_dir = (fs::path(opt.out_dir) / ("seed_" + std::to_string(seeds[i]))).string();
      try {
        streams[i].result = run_glove_stream(one, &streams[i].pos_err);
      } catch (const std::exception& e) {
        streams[i].error = e.what();
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress.tick();
    }
  };
  const int jobs = std::clamp(opt.jobs, 1, static_cast<int>(seeds.size()));
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  progress.finish();
  for (size_t i = 0; i < seeds.size(); ++i)
    if (!streams[i].error.empty())
      throw InputError("eval glove --seeds: seed " + std::to_string(seeds[i]) + ": " + streams[i].error);

  nlohmann::json per_seed = nlohmann::json::array();
  std::vector<double> top1, rot, pooled_pos;
  double correct = 0, correct_rot = 0;
  int64_t scored = 0;
  for (size_t i = 0; i < seeds.size(); ++i) {
    const auto& r = streams[i].result;
    const double t = r["top1_accuracy"].get<double>(), ra = r["rotation_accuracy"].get<double>();
    const int64_t n = r["frames_scored"].get<int64_t>();
    per_seed.push_back(
        {{"seed", seeds[i]},
         {"top1_accuracy", t},
         {"position_error_px", r["position_error_px"]},
         {"rotation_accuracy", ra},
         {"frames_scored", n},
         {"blobs", r["blobs"]},
         {"truth_centroids_top1_accuracy", r["truth_centroids_top1_accuracy"]},
         {"seed_top1_accuracy", r["seed_top1_accuracy"]},
         {"truth_centroids_full_matcher_top1_accuracy", r["truth_centroids_full_matcher_top1_accuracy"]},
         {"truth_centroids_full_matcher_rotation_accuracy", r["truth_centroids_full_matcher_rotation_accuracy"]},
         {"rotation_given_pose", r["rotation_given_pose"]},
         {"rotation_confusions", r["rotation_confusions"]}});
    if (r.contains("top1_by_light")) per_seed.back()["top1_by_light"] = r["top1_by_light"];
    top1.push_back(t);
    rot.push_back(ra);
    correct += t * static_cast<double>(n);
    correct_rot += ra * static_cast<double>(n);
    scored += n;
    pooled_pos.insert(pooled_pos.end(), streams[i].pos_err.begin(), streams[i].pos_err.end());
  }
  auto mean = [](const std::vector<double>& v) {
    double sum = 0;
    for (double x : v) sum += x;
    return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
  };
  const auto worst = std::min_element(top1.begin(), top1.end());
  return {{"source", base},
          {"seeds", seeds},
          {"per_seed", per_seed},
          {"top1_mean", mean(top1)},
          {"top1_min", *worst},
          {"top1_min_seed", seeds[static_cast<size_t>(worst - top1.begin())]},
          {"top1_pooled", scored ? correct / static_cast<double>(scored) : 0.0},
          {"position_error_px_median", median(pooled_pos)},
          {"rotation_accuracy_mean", mean(rot)},
          {"rotation_accuracy_pooled", scored ? correct_rot / static_cast<double>(scored) : 0.0},
          {"frames_scored", scored}};
}

}  // namespace

nlohmann::json run_glove_eval(const RunOptions& opt) {
  return opt.seeds.empty() ? run_glove_stream(opt, nullptr) : run_glove_seeds(opt);
}

}  // namespace handsight
