// The glove's match, refine and hold stages and the matcher they share (seed 000 §3.3.3,
// appendix B, plus re-ranking, layout verification and hysteresis): identifier -> best library
// entry, runner-up and hand placement.
#include <algorithm>
#include <cmath>

#include "handsight/geometry/camera_model.hpp"
#include "handsight/geometry/rotation.hpp"
#include "stages.hpp"

namespace handsight::glove {

void HoldStage::process(const GloveMatcher& matcher, GloveResult& r) {
  if (!r.visible) {
    if (++unseen_frames_ > opt_.hold_frames) held_entry_ = -1, challenger_pose_.clear(), challenger_run_ = 0;
    return;
  }
  unseen_frames_ = 0;
  if (opt_.hold_frames <= 0) return;
  // The user holds a pose for a while: keep the previous pose unless another wins by
  // hold_margin (re-rank score) in hold_frames consecutive frames.
  if (!r.match.valid()) return;
  const auto& top_ = matcher.shortlist();
  const auto& rerank_scores_ = matcher.rerank_scores();
  const std::string& best_pose = library_.entries[r.match.entry].pose;
  if (held_entry_ < 0 || library_.entries[held_entry_].pose == best_pose) {
    held_entry_ = r.match.entry;
    challenger_pose_.clear(), challenger_run_ = 0;
    return;
  }
  const std::string& held_pose = library_.entries[held_entry_].pose;
  // The held pose's best candidate this frame.
  PoseMatch held{};
  for (size_t i = 0; i < top_.size(); ++i) {
    const double score = i < rerank_scores_.size() && opt_.rerank > 1 ? rerank_scores_[i] : top_[i].distance;
    if (library_.entries[top_[i].entry].pose == held_pose && score < held.distance) held = {top_[i].entry, score};
  }
  const bool wins = !held.valid() || held.distance - r.match.distance > opt_.hold_margin;
  if (wins) {
    challenger_run_ = challenger_pose_ == best_pose ? challenger_run_ + 1 : 1;
    challenger_pose_ = best_pose;
    if (challenger_run_ >= opt_.hold_frames) {
      held_entry_ = r.match.entry;
      challenger_pose_.clear(), challenger_run_ = 0;
      return;
    }
  } else {
    challenger_pose_.clear(), challenger_run_ = 0;
  }
  if (!held.valid()) return;  // nothing of the held pose to report this frame: report the best
  r.runner_up = r.match;
  r.match = held;
  held_entry_ = held.entry;
  r.placement = place_hand(library_.entries[held.entry], r.identifier, opt_.robust_placement);
}

GloveMatcher::GloveMatcher(const PoseLibrary& library, const GloveTrackerOptions& opt) : library_(library), opt_(opt) {
  index_.build(library_);
  proportions_ = hand_proportions(library_);
  entry_terms_.resize(library_.entries.size());
  for (size_t i = 0; i < library_.entries.size(); ++i) patch_terms(library_.entries[i], entry_terms_[i]);
  for (const auto& e : library_.entries) {
    size_t k = 0;
    while (k < rotations_.size() && cv::norm(rotations_[k] - e.rotation) > 1e-6) ++k;
    if (k == rotations_.size())
      rotations_.push_back(e.rotation), rotation_matrices_.push_back(rotation_xyz_deg(e.rotation));
  }
  library_K_ = CameraModel::from_hfov({640, 480}, opt_.camera_hfov).K;
  set_frame_size({640, 480});
}

void GloveMatcher::set_frame_size(cv::Size size) { frame_K_ = CameraModel::from_hfov(size, opt_.camera_hfov).K; }

void GloveMatcher::estimate_rotation(GloveResult& r) const {
  r.rotation = r.rotation_estimate = {0, 0, 0};
  if (!r.match.valid()) return;
  const PoseLibraryEntry& e = library_.entries[r.match.entry];
  if (!opt_.rotation_from_view || !r.placement.valid) {
    r.rotation = r.rotation_estimate = e.rotation;
    return;
  }
  // Seen from a camera turned to look straight at it, a hand at rotation M on the ray R e_z
  // has rotation R^T M. The entry and this hand look alike up to the fit's in-plane turn
  // theta: R_q^T M_q = Rz(theta) R_e^T M_e, so M_q = R_q Rz(theta) R_e^T M_e.
  const cv::Matx33d R_q = ray_rotation(frame_K_, r.placement.center), R_e = ray_rotation(library_K_, e.center);
  const cv::Matx33d M = R_q * rotation_xyz_deg(0, 0, r.placement.angle_deg) * R_e.t() * rotation_xyz_deg(e.rotation);
  r.rotation_estimate = xyz_deg_of(M);
  size_t best = 0;
  double best_angle = 1e9;
  for (size_t k = 0; k < rotation_matrices_.size(); ++k) {
    const double a = rotation_angle_deg(rotation_matrices_[k], M);
    if (a < best_angle) best_angle = a, best = k;
  }
  r.rotation = rotations_[best];
}

void GloveMatcher::identify_and_match(const std::vector<ColorBlob>& blobs, std::vector<ColorObservation>& obs,
                                      GloveResult& r) {
  GloveTracker::observations(blobs, obs);
  compute_identifier(obs, opt_.min_area, r.identifier);
  r.at_edge = false;
  for (size_t c = 0; c < blobs.size(); ++c)
    if (r.identifier.color_present[c] && blobs[c].touches_edge) r.at_edge = true;
  r.visible = r.identifier.colors_present() >= opt_.min_colors;
  r.match = {};
  r.runner_up = {};
  r.placement = {};
  if (r.visible) match(r.identifier, r);
}

void MatchStage::process(const std::vector<ColorBlob>& blobs, GloveResult& r) {
  matcher_.identify_and_match(blobs, obs_, r);
}

void GloveMatcher::match(const PoseIdentifier& id, GloveResult& r) {
  r.match = {};
  r.runner_up = {};
  r.placement = {};
  if (id.colors_present() < 2) return;
  // The shortlist: the seed's distance (appendix B), each colour allowed to be left out once
  // (its pairs ignored on both sides, + outlier_penalty) when more than min_colors are seen.
  // rerank >= the library size re-ranks every entry: on imperfect blobs the right entry's
  // angle distance can rank far down (one wrong patch) while its layout still fits best.
  const int k_best = static_cast<int>(std::clamp<int64_t>(opt_.rerank, 1, std::max<int64_t>(1, index_.size())));
  const bool leave_one_out = opt_.outlier_penalty >= 0 && id.colors_present() > opt_.min_colors;
  index_.match_k_leave_one_out(id, k_best, leave_one_out ? opt_.outlier_penalty : -1.0, top_);
  if (opt_.rerank <= 1) {
    // No re-rank: the runner-up (best entry of another pose) comes from the plain scan.
    r.match = index_.match(id, &r.runner_up);
    if (leave_one_out && !top_.empty()) r.match = top_.front();
  } else if (!top_.empty()) {
    r.match = top_.front();
  }
  if (opt_.rerank > 1 && r.match.valid()) {
    // Angles alone ignore distances: re-rank the shortlist by the whole centroid layout —
    // score = angle distance + w * Procrustes residual (best with at most one colour left
    // out, + drop cost) + missing-colour penalty * (colours on one side only / colours seen)
    // + w_area * the variance of the patches' log area ratios (their proportions).
    const int seen = id.colors_present();
    patch_terms(id, query_terms_);
    rerank_scores_.resize(top_.size());
    size_t best = 0;
    for (size_t i = 0; i < top_.size(); ++i) {
      const auto& e = library_.entries[top_[i].entry];
      const LayoutScore ls = layout_residual(e, id);
      double res = ls.residual;
      if (opt_.rerank_drop >= 0 && ls.common > 3)
        res = std::min(res, layout_residual_best_drop(e, id) + opt_.rerank_drop);
      rerank_scores_[i] = opt_.rerank_angle_weight * top_[i].distance + opt_.rerank_weight * res +
                          opt_.rerank_missing * ls.missing / std::max(1, seen);
      const PatchTerms& terms = entry_terms_[top_[i].entry];
      if (opt_.rerank_area_spread > 0)
        rerank_scores_[i] += opt_.rerank_area_spread * area_log_stats(terms, query_terms_).spread;
      if (opt_.rerank_shape > 0)
        rerank_scores_[i] += opt_.rerank_shape * shape_distance(terms, query_terms_, ls.rotation_cos, ls.rotation_sin);
      if (rerank_scores_[i] < rerank_scores_[best]) best = i;
    }
    r.match = {top_[best].entry, rerank_scores_[best]};
    r.runner_up = {};
    const int pose = index_.pose_id(r.match.entry);
    for (size_t i = 0; i < top_.size(); ++i)
      if (index_.pose_id(top_[i].entry) != pose && rerank_scores_[i] < r.runner_up.distance)
        r.runner_up = {top_[i].entry, rerank_scores_[i]};
  }
  if (r.match.valid()) r.placement = place_hand(library_.entries[r.match.entry], id, opt_.robust_placement);
}

bool RefineStage::drop_out_of_reach(GloveResult& r) {
  bool dropped_any = false;
  for (int round = 0; round < 3 && r.match.valid() && r.placement.valid; ++round) {
    const double limit = reach_px(r.placement);
    bool dropped = false;
    for (size_t c = 0; c < r.blobs.size(); ++c)
      if (r.identifier.color_present[c] && cv::norm(r.blobs[c].centroid - r.placement.center) > limit)
        r.blobs[c] = ColorBlob{}, dropped = true;
    if (!dropped) break;
    dropped_any = true;
    matcher_.identify_and_match(r.blobs, obs_, r);
  }
  return dropped_any;
}

void RefineStage::process(const DetectStage& detect, GloveResult& r) {
  // Verification by the model: a library entry, placed on the image by the centroid fit (one
  // outlier dropped), says where each of its colours should be; a component of that colour
  // near there (score: ring score times a Gaussian in the distance) replaces the first choice.
  // Hypotheses: the best entry of each of the layout_hypotheses best poses. The new blobs are
  // kept only when they match better, so a wrong hypothesis cannot pull the blobs away from a
  // right layout.
  const auto& components_ = detect.components();
  const auto& ring_score_ = detect.ring_scores();
  const auto& top_ = matcher_.shortlist();
  const auto& rerank_scores_ = matcher_.rerank_scores();
  const PoseIndex& index_ = matcher_.index();
  if (opt_.hand_reach > 0 && drop_out_of_reach(r)) detect.remember(r.blobs);
  if (!r.match.valid() || components_.empty()) return;
  const int n = static_cast<int>(r.blobs.size());
  hypotheses_.clear();
  hypotheses_.push_back(r.match.entry);
  if (opt_.layout_hypotheses > 1 && opt_.rerank > 1 && rerank_scores_.size() == top_.size()) {
    order_.resize(top_.size());
    for (size_t i = 0; i < order_.size(); ++i) order_[i] = static_cast<int>(i);
    std::sort(order_.begin(), order_.end(), [&](int x, int y) { return rerank_scores_[x] < rerank_scores_[y]; });
    for (int i : order_) {
      if (static_cast<int>(hypotheses_.size()) >= opt_.layout_hypotheses) break;
      const int pose = index_.pose_id(top_[i].entry);
      bool seen = false;
      for (int h : hypotheses_) seen = seen || index_.pose_id(h) == pose;
      if (!seen) hypotheses_.push_back(top_[i].entry);
    }
  }
  bool improved = false;
  bool shortlist_is_trials = false;  // top_ / rerank_scores_ last filled for a rejected trial
  for (const int entry : hypotheses_) {
    const PoseLibraryEntry& e = library_.entries[entry];
    const HandPlacement place =
        entry == r.match.entry && r.placement.valid ? r.placement : place_hand(e, r.identifier, opt_.robust_placement);
    if (!place.valid) continue;
    predicted_.assign(n, {});
    double spread = 0;
    int placed = 0;
    for (int c = 0; c < n && c < static_cast<int>(e.centroids.size()); ++c) {
      if (!e.color_present[c]) continue;
      predicted_[c] = place.map(e.centroids[c]);
      const cv::Point2d d = predicted_[c] - place.center;
      spread += d.dot(d), ++placed;
    }
    if (placed < 3) continue;
    const double sigma = std::max(scale_.layout_floor, opt_.layout_sigma * std::sqrt(spread / placed));
    trial_.blobs = r.blobs;
    const double reach = opt_.hand_reach > 0 ? reach_px(place) : 0.0;
    detect.choose_per_color(
        [&](size_t i) {
          const auto& comp = components_[i];
          if (ring_score_[i] < 0 || !e.color_present[comp.color]) return -1.0;
          if (reach > 0 && cv::norm(comp.centroid - place.center) > reach) return -1.0;
          const double d = cv::norm(comp.centroid - predicted_[comp.color]) / sigma;
          return ring_score_[i] * std::exp(-d * d);
        },
        best_score_, trial_.blobs);
    bool changed = false;
    for (int c = 0; c < n; ++c)
      changed = changed || trial_.blobs[c].area != r.blobs[c].area || trial_.blobs[c].centroid != r.blobs[c].centroid;
    if (!changed) continue;
    GloveTracker::observations(trial_.blobs, obs_);
    compute_identifier(obs_, opt_.min_area, trial_.identifier);
    if (trial_.identifier.colors_present() < opt_.min_colors) continue;
    matcher_.match(trial_.identifier, trial_);
    ++rematches_;
    shortlist_is_trials = true;
    if (!trial_.match.valid() || !(trial_.match.distance + opt_.layout_margin < r.match.distance)) continue;
    shortlist_is_trials = false;
    std::swap(r.blobs, trial_.blobs);
    std::swap(r.identifier, trial_.identifier);
    r.match = trial_.match, r.runner_up = trial_.runner_up, r.placement = trial_.placement;
    improved = true;
  }
  if (improved) detect.remember(r.blobs), ++refinements_;
  // The hysteresis reads the shortlist of the reported identifier: refill it when a rejected
  // trial was the last one matched.
  if (shortlist_is_trials && opt_.hold_frames > 0) matcher_.match(r.identifier, r);
}

}  // namespace handsight::glove
