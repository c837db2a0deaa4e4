#pragma once
// The depth split (MocapSkinOptions::split_far): until the background model has learned a
// skin-coloured backdrop (its first `bg_frames` frames, or a backdrop that flickers), a hand
// is merged with the backdrop into one region larger than any hand, which the hand rules must
// refuse (hands.hpp), and a small backdrop blob is then taken for the hand. The backdrop is
// metres behind the person: a region that large is matched by stereo blocks on the rectified
// rows, and its skin pixels that match more than `split_behind_mm` behind the head are
// dropped. A hand's even skin finds no clear match and stays; a textured backdrop matches
// well. What is left becomes regions again (RegionBuilder), the hand one of them.
#include <array>
#include <optional>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "handsight/apps/mocap/mocap.hpp"
#include "handsight/core/stage.hpp"
#include "handsight/geometry/calibration.hpp"
#include "stages.hpp"

namespace handsight::mocap {

struct SplitInput {
  std::array<cv::Mat, 2> small;                        ///< each view at 1/downscale (BGR, borrowed)
  std::array<std::vector<MocapRegion>*, 2> regions{};  ///< each view's regions, split in place
  std::array<cv::Mat, 2> skin;                         ///< each view's skin mask (1/downscale), borrowed
  std::optional<cv::Rect> face;                        ///< the face followed last frame (left view)
  double head_depth_mm = 0;                            ///< the head's depth last frame (0 = unknown)
};

struct SplitOutput {
  /// Each view's skin mask without the far pixels: a copy when a region of the view was split,
  /// else the input mask itself.
  std::array<cv::Mat, 2> skin;
  int split = 0;  ///< regions split this frame
};

class DepthSplitStage final : public StageOf<SplitInput, SplitOutput> {
 public:
  /// `max_face_areas`: a region of more face boxes is split (MocapLabelOptions::hand_max_face_areas).
  DepthSplitStage(const MocapSkinOptions& o, double max_face_areas, const StereoRig& rig);

 protected:
  void process(const SplitInput& in, SplitOutput& out) override;

 private:
  /// Drops the far skin pixels of view `v` inside `box` (1/downscale px) from `skin`; false when
  /// the box is too narrow to match.
  bool drop_far(int v, const SplitInput& in, const cv::Rect& box, double head_mm, cv::Mat& skin);

  MocapSkinOptions opt_;
  double max_face_areas_ = 6;
  StereoRig rig_;
  geometry::Rectification rect_;
  double focal_baseline_ = 0;                ///< f * B of the rectified pair (px * mm, full resolution)
  std::array<cv::Mat, 2> map_x_, map_y_;     ///< rectified -> raw px, both at 1/downscale
  cv::Ptr<cv::StereoBM> matcher_;
  cv::Mat bgr_[2], grey_[2], gray_[2], disp_, far_, grown_, open_;
  std::array<cv::Mat, 2> skin_copy_;
  std::vector<cv::Point2f> corners_, rect_corners_;
  std::vector<MocapRegion> pieces_, kept_;
  RegionBuilder builder_;
};

}  // namespace handsight::mocap
