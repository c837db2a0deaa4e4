// Glove pose library capture (seed 000 §3.4 "library entries ... capture button"): from any
// source, and the whole simulator library (every preset x the 5 glove rotations).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "handsight/eval/glove_capture.hpp"

#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/sim/glove.hpp"
#include "handsight/sim/hand.hpp"

namespace handsight {

Palette palette_from_sim_glove() {
  Palette p;
  for (const auto& g : sim::default_glove_palette()) {
    double h, s, v;
    bgr_to_hsv(g.bgr[0], g.bgr[1], g.bgr[2], h, s, v);
    PaletteColor c;
    c.name = g.name;
    c.hue_mean = h;
    c.hue_std = 6.0;
    c.sat_min = std::max(0.2, 0.45 * s);
    c.sat_max = 1.0;
    c.val_min = std::max(0.12, 0.3 * v);
    c.val_max = 1.0;
    p.colors.push_back(c);
  }
  p.hue_sigmas = 2.5;
  return p;
}

PoseLibraryEntry capture_library_entry(const Palette& palette, Source& source, const std::string& pose,
                                       cv::Vec3d rotation, int frames, int min_area, bool truth_centroids) {
  if (frames < 1) throw InputError("library capture: frames must be >= 1");
  const int n = static_cast<int>(palette.colors.size());
  ColorLut lut(palette);
  ColorBlobExtractor extractor(lut, ColorBlobsConfig{min_area});
  std::vector<ColorBlob> blobs;
  std::vector<ColorObservation> obs;
  PoseIdentifier id;
  const int pairs = PoseIdentifier::pair_count(n);
  std::vector<double> sin_sum(pairs, 0), cos_sum(pairs, 0);
  std::vector<int> pair_seen(pairs, 0), color_seen(n, 0);
  std::vector<cv::Point2d> centroid_sum(n, {0, 0});
  std::vector<double> area_sum(n, 0.0);
  std::vector<cv::Vec3d> covariance_sum(n, cv::Vec3d(0, 0, 0));
  cv::Point2d center_sum{0, 0};
  double scale_sum = 0;
  int truth_frames = 0, used = 0;
  Frame f;
  for (int k = 0; k < frames && source.read(f); ++k) {
    if (f.color.empty()) throw InputError("library capture: the source gives no colour frames");
    const auto& patches = f.truth.is_object() && f.truth.contains("hand")
                              ? f.truth["hand"].value("patches", nlohmann::json())
                              : nlohmann::json();
    if (truth_centroids && patches.is_array() && static_cast<int>(patches.size()) == n) {
      obs.assign(n, {});
      for (int c = 0; c < n; ++c) {
        const auto& pt = patches[c];
        obs[c].area = pt.value("pixels", int64_t{0});
        if (obs[c].area > 0 && pt["centroid"].is_array())
          obs[c].centroid = {pt["centroid"][0].get<double>(), pt["centroid"][1].get<double>()};
        else
          obs[c].area = 0;
      }
      // The patches' areas and shapes as the tracker's colour blobs will see them (a blob loses
      // the rim of its patch, 40 % of a small fingertip's but almost none of the palm's): each
      // colour's component on its true patch (centroid within 8 px at 640 px width). Where
      // none is, the patch's own pixel count stands and its shape is unknown (0).
      extractor.components(f.color, cv::Rect(0, 0, f.color.cols, f.color.rows), cv::Mat(), blobs);
      const double near = 8.0 * f.color.cols / 640.0;
      for (int c = 0; c < n; ++c) {
        if (obs[c].area <= 0) continue;
        const ColorBlob* best = nullptr;
        double best_d = near;
        for (const auto& b : blobs)
          if (b.color == c && cv::norm(b.centroid - obs[c].centroid) <= best_d)
            best = &b, best_d = cv::norm(b.centroid - obs[c].centroid);
        if (best) obs[c].area = best->area, obs[c].covariance = best->covariance;
      }
    } else {
      extractor.process(f.color, blobs);
      blobs.resize(n);
      GloveTracker::observations(blobs, obs);
    }
    compute_identifier(obs, min_area, id);
    if (id.colors_present() < 2) continue;
    ++used;
    for (int p = 0; p < pairs; ++p)
      if (id.has_pair(p)) sin_sum[p] += std::sin(id.angles[p]), cos_sum[p] += std::cos(id.angles[p]), ++pair_seen[p];
    for (int c = 0; c < n; ++c)
      if (id.color_present[c])
        centroid_sum[c] += id.centroids[c], area_sum[c] += static_cast<double>(id.areas[c]),
            covariance_sum[c] += id.covariances[c], ++color_seen[c];
    const auto& t = f.truth;
    if (t.is_object() && t.contains("hand") && t["hand"].contains("center")) {
      center_sum += cv::Point2d(t["hand"]["center"][0].get<double>(), t["hand"]["center"][1].get<double>());
      scale_sum += t["hand"].value("scale", 1.0);
      ++truth_frames;
    }
  }
  if (used == 0)
    throw InputError("library capture of '" + pose + "': the glove was not seen (fewer than 2 colours) in " +
                     std::to_string(frames) + " frame(s) of " + source.info().spec);
  PoseLibraryEntry e;
  e.pose = pose;
  e.rotation = rotation;
  e.samples = used;
  e.angles.assign(pairs, std::numeric_limits<double>::quiet_NaN());
  e.centroids.assign(n, {0, 0});
  e.color_present.assign(n, 0);
  e.areas.assign(n, 0.0);
  e.covariances.assign(n, cv::Vec3d(0, 0, 0));
  for (int c = 0; c < n; ++c)
    if (2 * color_seen[c] >= used) {
      e.color_present[c] = 1;
      e.centroids[c] = centroid_sum[c] * (1.0 / color_seen[c]);
      e.areas[c] = area_sum[c] / color_seen[c];
      e.covariances[c] = covariance_sum[c] * (1.0 / color_seen[c]);
    }
  for (int i = 0, p = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j, ++p)
      if (e.color_present[i] && e.color_present[j] && 2 * pair_seen[p] >= used)
        e.angles[p] = std::atan2(sin_sum[p], cos_sum[p]);
  e.update_mask();
  if (truth_frames > 0) {
    e.center = center_sum * (1.0 / truth_frames);
    e.scale = scale_sum / truth_frames;
  } else {
    cv::Point2d s{0, 0};
    int k = 0;
    for (int c = 0; c < n; ++c)
      if (e.color_present[c]) s += e.centroids[c], ++k;
    e.center = s * (1.0 / k);
    e.scale = 1.0;
  }
  return e;
}

std::string sim_glove_entry_source(const std::string& pose, cv::Vec3d rotation, uint64_t seed, int frames,
                                   const std::string& extra_options) {
  char rot[96];
  std::snprintf(rot, sizeof rot, "%g,%g,%g", rotation[0], rotation[1], rotation[2]);
  std::string s = "sim:glove?pose=" + pose + "&rotation=" + rot + "&seed=" + std::to_string(seed) +
                  "&frames=" + std::to_string(frames);
  if (!extra_options.empty()) s += "&" + extra_options;
  return s;
}

PoseLibrary build_sim_library(const Palette& palette, const SimLibraryOptions& opt) {
  PoseLibrary lib;
  for (const auto& c : palette.colors) lib.color_names.push_back(c.name);
  const auto poses = opt.poses.empty() ? sim::glove_default_poses() : opt.poses;
  const auto rotations = opt.rotations.empty() ? sim::glove_rotation_set() : opt.rotations;
  if (opt.samples < 1) throw InputError("library build: samples must be >= 1");
  Progress progress("library", static_cast<int64_t>(poses.size() * rotations.size() * opt.samples), opt.progress);
  // Each render is its own subject (hand proportions), numbered by its render seed (>= 1000
  // by default) unless the options fix one: sim:glove's default subject is 1 + seed % 9, so
  // without this the library would hold the very hands of the eval stream (subjects 1..9).
  const bool fixed_subject = ("&" + opt.extra_options).find("&subject=") != std::string::npos;
  struct Job {
    const std::string* pose;
    cv::Vec3d rotation;
    uint64_t seed;
  };
  std::vector<Job> jobs;
  uint64_t seed = opt.seed;
  for (int sample = 0; sample < opt.samples; ++sample)
    for (const auto& pose : poses)
      for (const auto& rot : rotations) jobs.push_back({&pose, rot, seed++});
  // Each render is independent: workers take the next job, the entries keep the jobs' order.
  std::vector<PoseLibraryEntry> entries(jobs.size());
  std::vector<std::string> errors(jobs.size());
  std::atomic<size_t> next{0};
  std::mutex progress_mutex;
  auto worker = [&] {
    for (size_t i; (i = next.fetch_add(1)) < jobs.size();) {
      const Job& j = jobs[i];
      std::string extra = opt.extra_options;
      if (!fixed_subject) extra = "subject=" + std::to_string(j.seed % 1000000) + (extra.empty() ? "" : "&" + extra);
      try {
        auto src = open_source(sim_glove_entry_source(*j.pose, j.rotation, j.seed, opt.frames_per_entry, extra));
        entries[i] =
            capture_library_entry(palette, *src, *j.pose, j.rotation, opt.frames_per_entry, 50, opt.truth_centroids);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      progress.tick();
    }
  };
  const int workers = std::clamp<int>(opt.jobs, 1, static_cast<int>(std::max<size_t>(1, jobs.size())));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  progress.finish();
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!errors[i].empty()) throw InputError(errors[i]);
    lib.add(std::move(entries[i]));
  }
  return lib;
}

}  // namespace handsight
