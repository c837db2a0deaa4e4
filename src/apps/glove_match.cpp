// The glove tracker's matcher (seed 000 §3.3.3, appendix B, plus re-ranking and hysteresis):
// identifier -> best library entry, runner-up and hand placement.
#include <algorithm>
#include <cmath>

#include "handsight/apps/glove.hpp"

namespace handsight {

void GloveTracker::apply_hysteresis(GloveResult& r) {
  // The user holds a pose for a while: keep the previous pose unless another wins by
  // hold_margin (re-rank score) in hold_frames consecutive frames.
  if (!r.match.valid()) return;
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

void GloveTracker::match_identifier(const PoseIdentifier& id, GloveResult& r) {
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
    // out, + drop cost) + missing-colour penalty * (colours on one side only / colours seen).
    const int seen = id.colors_present(), n = id.num_colors;
    rerank_scores_.resize(top_.size());
    size_t best = 0;
    for (size_t i = 0; i < top_.size(); ++i) {
      const auto& e = library_.entries[top_[i].entry];
      const LayoutScore ls = layout_residual(e, id);
      double res = ls.residual;
      if (opt_.rerank_drop >= 0 && ls.common > 3)
        for (int c = 0; c < n; ++c)
          if (id.color_present[c] && e.color_present[c])
            res = std::min(res, layout_residual(e, id, c).residual + opt_.rerank_drop);
      rerank_scores_[i] = opt_.rerank_angle_weight * top_[i].distance + opt_.rerank_weight * res +
                          opt_.rerank_missing * ls.missing / std::max(1, seen);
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

}  // namespace handsight
