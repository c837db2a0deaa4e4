#pragma once
// The glove tracker's stages (private to src/apps/glove/). GloveTracker (tracker.cpp) composes
// them; each is timed and can draw what it did on the last frame.
//   cloth      bgr -> white glove regions at 1/4 resolution              (segment/glove_mask)
//   background bgr + cloth -> static glove-coloured clutter mask          (segment/background)
//   detect     bgr + cloth + background -> one component per colour       (detect.cpp)
//   match      blobs -> identifier, best entry, runner-up, placement      (match.cpp)
//   refine     detection + match -> blobs beyond the placed hand's reach dropped, blobs
//              re-chosen by the matched layout                            (match.cpp)
//   hold       match -> hysteresis over frames                            (match.cpp)
//   balance    cloth + glove region + blobs -> the light's cast; the next frame's cloth,
//              background and detect stages read their pixels through it (segment/white_balance)
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/stage.hpp"
#include "handsight/segment/background.hpp"
#include "handsight/segment/glove_mask.hpp"
#include "handsight/segment/white_balance.hpp"

namespace handsight::glove {

/// Pixel lengths of the tracker's rules at the current frame size. The defaults were tuned at
/// 640 px width; a webcam's field of view is about the same at every resolution, so the same
/// glove spans `s = width / 640` times as many pixels: lengths scale by s, areas by s².
struct FrameScale {
  double s = 1.0;
  int ring_grow = 3;            ///< the white-cloth ring is sampled this far outside a component's box
  int ring_step = 2;            ///< ... every this many pixels
  double compact_floor = 40.0;  ///< smallest Gaussian radius of the compact re-choice, px
  double layout_floor = 4.0;    ///< smallest Gaussian radius of the layout refine, px
};

struct BalanceInput {
  const GloveMask* cloth = nullptr;
  int glove_label = 0;  ///< the white region the detector chose (0 = none)
  const std::vector<ColorBlob>* blobs = nullptr;
  bool visible = false;
};

/// The light's colour cast (white_balance), measured after each frame on the glove's own white
/// cloth beside the reported blobs; the next frame's colour tests read their pixels through its
/// gains (the cloth stage on the 1/4-size frame, the detect stage on the glove's box only), so no
/// stage makes a white-balanced copy of the whole frame. A frame without a glove counts towards
/// the reset. Output: whether the cast was updated.
class BalanceStage final : public StageOf<BalanceInput, bool> {
 public:
  BalanceStage(const GloveTrackerOptions& opt, const FrameScale& scale);
  const WhiteBalance& balance() const { return wb_; }

 protected:
  void process(const BalanceInput& in, bool& updated) override;

 private:
  const GloveTrackerOptions& opt_;
  const FrameScale& scale_;
  WhiteBalance wb_;
  std::vector<cv::Vec3b> white_;
  int unseen_ = 0;
};

/// White glove cloth at 1/4 resolution (off when select=largest or glove_mask=0).
class ClothStage final : public StageOf<cv::Mat, GloveMask> {
 public:
  explicit ClothStage(const WhiteBalance* balance = nullptr) : StageOf("cloth"), balance_(balance) {}
  void draw_debug(const cv::Mat& frame, cv::Mat& out) const override;
  const GloveMask* last = nullptr;  ///< the mask of the last frame (for the debug picture)

 protected:
  void process(const cv::Mat& bgr, GloveMask& mask) override {
    mask.compute(bgr, balance_);
    last = &mask;
  }

 private:
  const WhiteBalance* balance_;
};

struct BackgroundInput {
  const cv::Mat* bgr = nullptr;
  const GloveMask* cloth = nullptr;       ///< null when the cloth stage is off
  const WhiteBalance* balance = nullptr;  ///< null when off
  cv::Rect keep_out;                      ///< where the glove may be (frame pixels): no late clutter there
};

/// Seed §4.2's first remedy: static glove-coloured clutter learned at start is masked out (the
/// model re-opens cells the glove moves over). While learning the mask is all open.
class BackgroundStage final : public StageOf<BackgroundInput, bool> {
 public:
  BackgroundStage(const ColorLut& lut, const GloveTrackerOptions& opt, const FrameScale& scale);
  /// The mask at full resolution (resized from the model's on first use in a frame).
  const cv::Mat& mask_full() const;
  /// The model's mask at its own (reduced) resolution, in the current frame's coordinates.
  const cv::Mat& mask_small() const { return pan_ ? shifted_mask_ : model_.mask(); }
  /// The backdrop's shift since learning, in model pixels (the camera panned).
  cv::Point pan() const { return shift_; }
  /// Whether the frame pixel p lies inside clutter the model learned: its cell and the cell's 4
  /// neighbours are clutter (BackgroundModel::clutter_cells, after the pan); false while
  /// learning and outside the learned view.
  bool learned_clutter_at(cv::Point p) const;
  void draw_debug(const cv::Mat& frame, cv::Mat& out) const override;

 protected:
  /// `learning` = still learning (no match this frame).
  void process(const BackgroundInput& in, bool& learning) override;

 private:
  const GloveTrackerOptions& opt_;
  BackgroundModel model_;
  cv::Mat small_;
  cv::Size frame_size_;
  // Pan compensation (background_pan): the backdrop's integer shift since learning, tracked by
  // a +-1 px search each frame against the last learning frame (grey, model resolution); the
  // model sees the frame moved back into the learned place, its mask is moved out again.
  bool pan_ = false;
  cv::Mat ref_gray_, gray_, aligned_, shifted_mask_;
  // The search compares every 2nd pixel: the reference split into its four 2x2 phases (made
  // once per learning) and the gain-scaled current grid, so each shift's cost runs over
  // contiguous rows.
  std::array<cv::Mat, 4> ref_phase_;
  cv::Mat scaled_;
  cv::Point shift_{0, 0};
  std::vector<int> gain_counts_;  ///< the pan search's gain histogram, 1/256 steps
  void track_pan(const cv::Mat& small_bgr);
  void split_reference();
  /// `keep_out` in the model's pixels of this frame.
  void feed(const cv::Mat& small_bgr, const cv::Rect& keep_out);
  mutable cv::Mat mask_full_;
  mutable bool full_fresh_ = false;
};

struct DetectInput {
  const cv::Mat* bgr = nullptr;
  const GloveMask* cloth = nullptr;             ///< null when off
  const BackgroundStage* background = nullptr;  ///< null when off
  const WhiteBalance* balance = nullptr;        ///< null when off: the glove's box is read through it
};

/// Which colour component stands for each glove colour: the glove's box at 1/4 resolution, the
/// exact LUT and one-pass labelling inside it, the white-cloth ring test, the glove-region
/// gate, the compactness re-choice with its temporal prior (select=glove); or the largest
/// component per colour (select=largest).
class DetectStage final : public StageOf<DetectInput, std::vector<ColorBlob>> {
 public:
  /// `proportions`: the library's (GloveMatcher::proportions(), computed once for both).
  DetectStage(const Palette& palette, const PoseLibrary& library, const GloveTrackerOptions& opt,
              const FrameScale& scale, const HandProportions& proportions);
  /// The options changed (a new frame size): follow min_area.
  void rescale();
  /// Every component of the last frame and its ring score (< 0 = not a candidate).
  const std::vector<ColorBlob>& components() const { return components_; }
  const std::vector<double>& ring_scores() const { return ring_score_; }
  /// Component ci lies among same-colour fragments holding more than speckle_ratio times its
  /// pixels within `grown` (its box grown by the ring's width).
  bool speckled(size_t ci, const cv::Rect& grown) const;
  /// area^ring_area_power, the size part of a component's ring score.
  double area_weight(int64_t area) const {
    return opt_.ring_area_power == 1.0 ? static_cast<double>(area)
                                       : std::pow(static_cast<double>(area), opt_.ring_area_power);
  }
  /// Per colour: some library entry shows it (a colour no entry shows cannot tell poses apart).
  bool library_color(int c) const { return library_color_[c] != 0; }
  /// The temporal prior follows the blobs finally reported: the refine stage, which may change
  /// them, feeds them back here (the prior is feedback state, hence const + mutable).
  void remember(const std::vector<ColorBlob>& blobs) const { previous_ = blobs; }
  cv::Rect searched_box() const { return roi_; }
  /// The white region the last frame's glove box was found on (0 = none).
  int glove_label() const { return glove_label_; }
  const ColorLut& lut() const { return *lut_; }
  void draw_debug(const cv::Mat& frame, cv::Mat& out) const override;
  /// Per colour, the component with the highest score(i) replaces out[colour]; score < 0 skips
  /// the component. `best` is scratch (one entry per colour).
  template <class Score>
  void choose_per_color(Score score, std::vector<double>& best, std::vector<ColorBlob>& out) const {
    best.assign(out.size(), -1.0);
    for (size_t i = 0; i < components_.size(); ++i) {
      const double s = score(i);
      const size_t c = static_cast<size_t>(components_[i].color);
      if (s >= 0 && c < out.size() && s > best[c]) best[c] = s, out[c] = components_[i];
    }
  }

 protected:
  void process(const DetectInput& in, std::vector<ColorBlob>& blobs) override;

 private:
  void detect_on_glove(const DetectInput& in, std::vector<ColorBlob>& out);
  /// `tables`: the white balance's, through which bgr's pixels are read (null = as they are).
  void select_glove_components(const cv::Mat& bgr, const ChannelTables* tables, const GloveMask* cloth,
                               const BackgroundStage* background, std::vector<ColorBlob>& out);
  /// The white region with the most distinct colours beside it at 1/4 resolution, 0 when none
  /// has min_colors; fills candidates_ (blocks worth a full-resolution look).
  int find_glove_region(const GloveMask& cloth, const BackgroundStage* background);
  cv::Rect glove_roi(const DetectInput& in);

  const Palette& palette_;
  const GloveTrackerOptions& opt_;
  const FrameScale& scale_;
  std::unique_ptr<ColorLut> lut_, small_lut_;
  std::unique_ptr<ColorBlobExtractor> extractor_;
  std::vector<uint8_t> library_color_;
  std::vector<double> compact_reach_;  ///< per colour, see GloveTrackerOptions::compact_reach_quantile
  HandProportions proportions_;        ///< the library's patch areas and reach per hand scale
  std::vector<ColorBlob> components_;
  mutable std::vector<ColorBlob> previous_;
  std::vector<double> ring_score_, best_score_, cluster_scratch_;
  std::vector<cv::Point2d> cluster_points_;
  struct RingLabels {
    std::array<std::pair<int, int>, 4> hits{};  ///< (white region label, ring samples), 0 = unused
    int samples = 0;
  };
  std::vector<RingLabels> ring_labels_;
  std::vector<double> region_evidence_;
  cv::Mat small_classes_, candidates_;
  bool small_classes_fresh_ = false;  ///< small_classes_ is this frame's (find_glove_region ran)
  cv::Rect roi_;
  int glove_label_ = 0;
  cv::Mat roi_mask_storage_;  ///< frame-size buffer; the scan mask is its view over the glove box
  const cv::Mat* last_frame_ = nullptr;
};

/// The library matcher: seed distance shortlist (leave-one-out), re-rank by layout, placement.
/// Shared by the match, refine and hold stages (the latter two read its shortlist).
class GloveMatcher {
 public:
  GloveMatcher(const PoseLibrary& library, const GloveTrackerOptions& opt);
  void match(const PoseIdentifier& id, GloveResult& r);
  /// blobs -> r's identifier (pairwise angles), at_edge, visible, and match() when visible.
  /// `obs` is scratch.
  void identify_and_match(const std::vector<ColorBlob>& blobs, std::vector<ColorObservation>& obs, GloveResult& r);
  const std::vector<PoseMatch>& shortlist() const { return top_; }
  const std::vector<double>& rerank_scores() const { return rerank_scores_; }
  const PoseIndex& index() const { return index_; }
  /// The library's farthest patch from its entry's centre, in hand scales (entry.scale).
  double reach() const { return proportions_.reach; }
  /// The library's patch areas and reach per hand scale (hand_proportions).
  const HandProportions& proportions() const { return proportions_; }
  /// The frame's size: the pinhole of its viewing rays (camera_hfov).
  void set_frame_size(cv::Size size);
  /// r.rotation and r.rotation_estimate from r.match and r.placement: once per frame, after
  /// the match, refine and hold have settled them (not for every trial match).
  void estimate_rotation(GloveResult& r) const;

 private:
  const PoseLibrary& library_;
  const GloveTrackerOptions& opt_;
  PoseIndex index_;
  std::vector<PoseMatch> top_;
  std::vector<double> rerank_scores_;
  HandProportions proportions_;
  std::vector<PatchTerms> entry_terms_;  ///< per entry: its area and shape terms
  PatchTerms query_terms_;               ///< the last query's
  cv::Matx33d frame_K_ = cv::Matx33d::eye(), library_K_ = cv::Matx33d::eye();
  std::vector<cv::Vec3d> rotations_;            ///< the library's distinct rotations
  std::vector<cv::Matx33d> rotation_matrices_;  ///< rotation_xyz_deg of each
};

/// blobs -> identifier (pairwise angles), visibility, edge flag, and the library match.
/// `r.blobs` is the input: the stage reads it and fills the rest of `r`.
class MatchStage final : public StageOf<std::vector<ColorBlob>, GloveResult> {
 public:
  MatchStage(GloveMatcher& matcher, const GloveTrackerOptions& opt) : StageOf("match"), matcher_(matcher), opt_(opt) {}

 protected:
  void process(const std::vector<ColorBlob>& blobs, GloveResult& r) override;

 private:
  GloveMatcher& matcher_;
  const GloveTrackerOptions& opt_;
  std::vector<ColorObservation> obs_;
};

/// Verification by the model: the best entries of the best poses, placed on the image, say
/// where each colour should be; a component of that colour near there replaces the first
/// choice, and the new blobs are kept only when they match better.
class RefineStage final : public StageOf<DetectStage, GloveResult> {
 public:
  RefineStage(GloveMatcher& matcher, const PoseLibrary& library, const GloveTrackerOptions& opt,
              const FrameScale& scale)
      : StageOf("refine"), matcher_(matcher), library_(library), opt_(opt), scale_(scale) {}
  int64_t rematches() const { return rematches_; }
  int64_t refinements() const { return refinements_; }

 protected:
  void process(const DetectStage& detect, GloveResult& r) override;

 private:
  /// Drops r's blobs beyond the placed hand's reach (hand_reach) and matches the rest again,
  /// until none is dropped (at most a few rounds). Returns whether anything was dropped.
  bool drop_out_of_reach(GloveResult& r);
  double reach_px(const HandPlacement& p) const { return opt_.hand_reach * matcher_.reach() * p.scale; }
  GloveMatcher& matcher_;
  const PoseLibrary& library_;
  const GloveTrackerOptions& opt_;
  const FrameScale& scale_;
  GloveResult trial_;
  std::vector<cv::Point2d> predicted_;
  std::vector<int> hypotheses_, order_;
  std::vector<double> best_score_;
  std::vector<ColorObservation> obs_;
  int64_t rematches_ = 0, refinements_ = 0;
};

/// Hysteresis: keep the previous pose unless another beats it by hold_margin in hold_frames
/// consecutive frames. Runs every frame (it also counts frames without a glove).
class HoldStage final : public StageOf<GloveMatcher, GloveResult> {
 public:
  HoldStage(const PoseLibrary& library, const GloveTrackerOptions& opt)
      : StageOf("hold"), library_(library), opt_(opt) {}

 protected:
  void process(const GloveMatcher& matcher, GloveResult& r) override;

 private:
  const PoseLibrary& library_;
  const GloveTrackerOptions& opt_;
  int held_entry_ = -1, challenger_run_ = 0, unseen_frames_ = 0;
  std::string challenger_pose_;
};

}  // namespace handsight::glove
