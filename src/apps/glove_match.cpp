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
  r.match = index_.match(id, &r.runner_up);
  const int k_best = std::clamp(opt_.rerank, 1, 64);
  index_.match_k(id, k_best, top_);
  const int n = id.num_colors;
  if (opt_.outlier_penalty >= 0 && id.colors_present() > opt_.min_colors) {
    // One colour may be wrong: match again without each present colour (its pairs ignored on
    // both sides) and let those candidates compete at a small extra cost.
    for (int drop = 0; drop < n; ++drop) {
      if (!id.color_present[drop]) continue;
      uint64_t ignore = 0;
      for (int j = 0; j < n; ++j)
        if (j != drop) ignore |= uint64_t{1} << PoseIdentifier::pair_index(std::min(j, drop), std::max(j, drop), n);
      index_.match_k(id, k_best, top_drop_, ignore);
      for (auto m : top_drop_) {
        m.distance += opt_.outlier_penalty;
        auto it = std::find_if(top_.begin(), top_.end(), [&](const PoseMatch& x) { return x.entry == m.entry; });
        if (it == top_.end())
          top_.push_back(m);
        else if (m.distance < it->distance)
          *it = m;
      }
    }
    std::sort(top_.begin(), top_.end(), [](const PoseMatch& a, const PoseMatch& b) { return a.distance < b.distance; });
    if (static_cast<int>(top_.size()) > k_best) top_.resize(k_best);
    if (!top_.empty()) r.match = top_.front();
  }
  if (opt_.rerank > 1 && r.match.valid()) {
    // Angles alone ignore distances: re-rank the shortlist by the whole centroid layout —
    // score = angle distance + w * Procrustes residual (best with at most one colour left
    // out, + drop cost) + missing-colour penalty * (colours on one side only / colours seen).
    const int seen = id.colors_present();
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
    const std::string& pose = library_.entries[r.match.entry].pose;
    for (size_t i = 0; i < top_.size(); ++i)
      if (library_.entries[top_[i].entry].pose != pose && rerank_scores_[i] < r.runner_up.distance)
        r.runner_up = {top_[i].entry, rerank_scores_[i]};
  }
  if (r.match.valid()) r.placement = place_hand(library_.entries[r.match.entry], id, opt_.robust_placement);
}

}  // namespace handsight
