#pragma once
// The mocap app's stages (see include/handsight/apps/mocap/mocap.hpp for the pipeline).
#include <array>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

#include "handsight/apps/mocap/mocap.hpp"
#include "handsight/core/stage.hpp"
#include "handsight/geometry/calibration.hpp"
#include "handsight/geometry/patch_match.hpp"
#include "face_track.hpp"
#include "hands.hpp"

namespace handsight::mocap {

struct View {
  cv::Mat image;  ///< BGR, borrowed
  /// Boxes (full-resolution px) the background model must not learn: the followed face (a
  /// head can hold still longer than the model's steadiness time).
  const std::vector<cv::Rect>* protect = nullptr;
};

struct Regions {
  std::vector<MocapRegion> regions;  ///< largest first (after a depth split: hand-sized ones first), at most `regions`
};

/// Skin regions from a 0/255 skin mask at 1/downscale of the frame (seed §4.6): external
/// contours, the largest `regions` of at least `min_area`, one point each (`centre`), in
/// full-resolution pixels. `offset`: where the mask's top-left lies in the 1/downscale frame
/// (a part of the mask). The one implementation of a region, for the skin stage and the depth
/// split.
class RegionBuilder {
 public:
  /// Replaces `out` by the regions of `mask`, largest first.
  void build(const cv::Mat& mask, cv::Point offset, const MocapSkinOptions& opt, std::vector<MocapRegion>& out);

 private:
  std::vector<std::vector<cv::Point>> contours_;
  std::vector<std::pair<double, int>> order_;
  cv::Mat region_, dist_;
};

/// Skin regions of one view (seed §4.6): HSV range, median, external contours, the largest
/// regions, one point each.
class SkinStage final : public StageOf<View, Regions> {
 public:
  SkinStage(const MocapSkinOptions& o, const char* name);
  const cv::Mat& mask() const { return mask_; }  ///< at 1/downscale
  /// The last frame at 1/downscale (BGR; the frame itself when downscale is 1).
  const cv::Mat& small() const { return segmented_; }
  /// 255 where the background model knows the background colour (at 1/downscale).
  const cv::Mat& background_known() const { return has_bg_; }
  /// Forgets the background model.
  void reset();

 protected:
  void process(const View& in, Regions& out) override;

 private:
  /// Updates the background model with `img` and clears the skin pixels of `skin` that match it.
  void suppress_background(const cv::Mat& img, cv::Mat& skin, const std::vector<cv::Rect>* protect, int ds);

  MocapSkinOptions opt_;
  cv::Mat small_, segmented_, hsv_, raw_, raw2_, mask_;
  cv::Mat ref_, bg_, has_bg_, steady_, guard_;  ///< background model (1/downscale)
  RegionBuilder builder_;
};

struct LabelInput {
  cv::Mat image;                            ///< left view, BGR, borrowed
  /// Its skin regions; the stage merges the pieces of the head (face, neck) around a detected
  /// face into one region whose box holds the face.
  std::vector<MocapRegion>* regions;
  double t = 0;
  cv::Mat skin;        ///< the regions' skin mask (borrowed; empty = faces are not checked for skin)
  int skin_scale = 1;  ///< the mask is 1/skin_scale of the image's size
};

/// Head by a Haar face inside the candidate regions, with persistence; the hands by side and
/// kept identities.
class LabelStage final : public StageOf<LabelInput, MocapLabels> {
 public:
  explicit LabelStage(const MocapLabelOptions& o);
  /// Forgets the identities (a new person).
  void reset();
  /// The last detected face box when it was found at most `within_s` before the last frame.
  std::optional<cv::Rect> recent_face(double within_s) const {
    return now_ - face_t_ <= within_s ? std::optional<cv::Rect>(last_face_) : std::nullopt;
  }

 protected:
  void process(const LabelInput& in, MocapLabels& out) override;

 private:
  bool detect_in(const cv::Mat& image, const cv::Rect& roi, cv::Rect& face);
  /// Share of `face`'s pixels on the skin mask (1 when there is no mask).
  static double skin_share(const LabelInput& in, const cv::Rect& face);
  /// The face again near the last one: a window around it, sizes 0.7-1.5 of it, the patch
  /// scaled so the smallest is the cascade's window plus a margin.
  bool redetect(const cv::Mat& image, cv::Rect& face);
  /// The followed face this frame: tracked by its template right after a detection (at most
  /// `face_track_frames` frames), else detected again near the last one.
  bool follow(const cv::Mat& image, cv::Rect& face, bool& tracked);
  /// Merges the regions whose centres lie on the face or just below it (the neck) into one head
  /// region holding the face box; returns its index.
  int merge_head(std::vector<MocapRegion>& regions, const cv::Rect& face);
  MocapLabelOptions opt_;
  HandRules rules_;
  FaceTemplate face_templ_;
  int tracked_frames_ = 1 << 20;  ///< frames tracked since the last detection
  std::vector<int> hand_cand_;
  cv::CascadeClassifier cascade_;
  cv::Mat gray_, patch_, small_;
  int64_t calls_ = 0;
  double face_t_ = -1e9;  ///< when the face was last detected
  double now_ = 0;        ///< the last frame's time
  cv::Rect last_face_;    ///< and where
  std::vector<cv::Rect> found_;
  // Per effector: last position and velocity in the image (px, px/s), and when.
  std::array<cv::Point2d, 3> pos_{}, vel_{};
  std::array<bool, 3> known_{false, false, false};
  std::array<double, 3> seen_t_{0, 0, 0};
  cv::Point2d face_offset_{0, 0};  ///< face centre - head region's top centre, last detection
  bool have_offset_ = false;
  int side_count_ = 0;  ///< frames both hands sat on the wrong sides of the head
};

/// The boxes the background model must not learn: the recently detected face (grown by half its
/// size each side, shifted by `shift` px for the other view); empty when no face is followed.
void protect_face(const LabelStage& labels, const cv::Point2d& shift, std::vector<cv::Rect>& out);
/// The hand guard's memory: each hand's last point and how many frames it has held still.
struct HandGuard {
  std::array<cv::Point2d, 2> last{};
  std::array<int, 2> still{0, 0};
};

/// Adds to `left` and `right` the boxes the background model must not learn around the moving
/// hands (MocapSkinOptions::bg_guard_*): a moving hand's even skin stays within the
/// steadiness tolerance for many frames and was learned as background inside the palm.
void guard_hands(const MocapLabels& labels, const std::vector<MocapRegion>& regions,
                 const std::array<MocapEffectorState, 3>& effectors, const MocapSkinOptions& o, HandGuard& state,
                 std::vector<cv::Rect>& left, std::vector<cv::Rect>& right);

struct StereoInput {
  cv::Mat left_image, right_image;  ///< BGR, borrowed (the block-matching refinement)
  const std::vector<MocapRegion>* left;
  const std::vector<MocapRegion>* right;
  const MocapLabels* labels;
  double t = 0;
  /// The left view's skin mask at 1/mask_scale of the frame (raw pixels), or empty: a hand's
  /// patch is compared on its skin pixels only.
  cv::Mat left_mask;
  int mask_scale = 1;
};

/// Every left/right pairing of each labelled region triangulated on the rectified rows; the
/// candidate nearest the Kalman prediction kept; jumps faster than a body moves rejected.
class StereoStage final : public StageOf<StereoInput, std::array<MocapEffectorState, 3>> {
 public:
  StereoStage(const MocapTrackOptions& o, const StereoRig& rig);
  /// Rectified pixel of a raw pixel in view 0 (left) or 1 (right).
  cv::Point2d rectify_point(int view, const cv::Point2d& raw) const;
  /// The rectified pair (x_l, y_l) with disparity d, in the left camera frame (mm).
  cv::Point3d triangulate(const cv::Point2d& rect_left, double disparity) const;

 protected:
  void process(const StereoInput& in, std::array<MocapEffectorState, 3>& out) override;

 private:
  MocapTrackOptions opt_;
  StereoRig rig_;
  geometry::Rectification rect_;
  std::array<track::ConstantVelocityKalman, 3> filter_;
  std::array<double, 3> filter_t_{0, 0, 0};
  std::array<track::OneEuroFilter, 3> euro_;
  std::array<double, 3> euro_t_{0, 0, 0};
  std::array<MocapEffectorState, 3> state_{};
  /// Sub-pixel disparity by normalised cross-correlation of a rectified patch around the left
  /// point along the right view's rectified row near d0; false when no clear peak.
  bool refine(const StereoInput& in, const cv::Point2d& rect_left, double d0, int radius, double patch_side,
              bool skin_only, cv::Point2d& rect_left_used, double& d, double& score);
  struct Pairing {
    int j;              ///< right region
    double d, dy;       ///< disparity and row difference of the regions' centroids
    cv::Point3d X;      ///< the effector's point at d, unrefined
  };
  std::vector<Pairing> pairs_;
  std::vector<cv::Point2f> in_pts_, out_pts_;
  cv::Mat patch_, strip_, score_, patch_mask_, mask_map_x_, mask_map_y_;
  geometry::MaskedRowMatcher masked_match_;
  cv::Mat grow_;  ///< the ellipse a hand's patch mask is grown by (the silhouette's edge); empty = none
  std::vector<cv::Point2d> rect_right_;
};

struct SkeletonOutput {
  std::optional<ik::SkeletonPose> pose;
  std::string calibration = "pending";
  std::string note;
};

/// Rest lengths from the calibration pose (the first frames), then the skeleton every frame.
class SkeletonStage final : public StageOf<std::array<MocapEffectorState, 3>, SkeletonOutput> {
 public:
  /// `warmup_frames`: the first frames are not calibration samples (the background model is
  /// still learning what is not the person).
  explicit SkeletonStage(const MocapSkeletonOptions& o, int warmup_frames = 0);
  const ik::Skeleton* skeleton() const { return skeleton_ ? &*skeleton_ : nullptr; }

 protected:
  void process(const std::array<MocapEffectorState, 3>& in, SkeletonOutput& out) override;

 private:
  MocapSkeletonOptions opt_;
  std::optional<ik::Skeleton> skeleton_;
  std::array<std::vector<cv::Point3d>, 3> samples_;
  ik::SkeletonPose pose_;
  int warmup_ = 0;
  int64_t seen_ = 0;
};

}  // namespace handsight::mocap
