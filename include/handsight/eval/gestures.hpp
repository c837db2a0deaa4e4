#pragma once
// Training and scoring for the gestures app (seed 004): `handsight gestures train`,
// `handsight eval gestures` (the seed's NTU protocol on sim:depth, or a labelled folder) and
// `handsight bench gestures`.
#include <string>

#include <nlohmann/json.hpp>

#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/eval/app_eval.hpp"
#include "handsight/eval/entries.hpp"

namespace handsight {

/// One labelled sample of a folder DIR/<label>/<image> (+ optional <stem>_depth.png).
struct LabelledImage {
  std::string label, color_path, depth_path;
};
/// Every image of DIR/<label>/ in sorted order. Throws InputError when DIR holds none.
std::vector<LabelledImage> list_labelled_folder(const std::string& dir);

struct GestureTrainOptions {
  std::string dataset;  ///< DIR/<label>/* (or)
  std::string source;   ///< a simulator source with gesture truth (sim:depth)
  int64_t frames = -1;  ///< source frames (-1 = all)
  GestureOptions options;
  bool progress = true;
};
/// Builds the database (profiles per labelled joint, duplicates removed; shape descriptors).
/// Returns counts for the report.
nlohmann::json train_gestures(const GestureTrainOptions& o, GestureModel& model);

/// The joint type of an image point from sim:depth truth (nearest keypoint of the gesturing
/// hand; fingertips of stretched fingers are the finger's name, of folded ones "fist").
std::string joint_type_from_truth(const nlohmann::json& hand, const cv::Point2d& p, double max_px);

nlohmann::json run_gestures_eval(const RunOptions& o);
/// `handsight demo`: the app on its scene into `dir`, with the NTU protocol's figures and the
/// bench's as report notes.
AppRunResult run_gestures_demo(const AppSpec& spec, int64_t frames, const std::string& dir, bool progress);
nlohmann::json bench_gestures(const RunOptions& o);

}  // namespace handsight
