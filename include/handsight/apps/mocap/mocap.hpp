#pragma once
// `handsight run mocap`: seed 001's stereo head-and-hands motion capture driving an IK
// skeleton, with the 3-D tracking of the Boulic et al. work it reviews (§2.3).
//   stereo frame -> skin (HSV range minus the static background the model has learned, median
//   filter, external contours, the largest regions, a point each; seed §4.6) -> depth split (a
//   region larger than a hand, merged with a backdrop not learned yet, loses the skin that
//   stereo blocks put far behind the head) -> labels (Haar
//   frontal face run only inside the candidate regions of the left view, or round the followed
//   face; the head's pieces merge round a found face; when it drops out the head stays on the
//   region nearest the last head; the next two are the hands, first by image side, then by
//   identity kept over time with a motion prediction, so crossing hands do not swap) -> 3-D (each labelled
//   left region against every right region on the same rectified row: every pairing
//   triangulated, the one nearest the filter's prediction kept; a constant-velocity Kalman
//   filter per end effector; impossible jumps rejected) -> skeleton (rest lengths from a
//   calibration pose, look-at head, two-bone arms; ik/skeleton.hpp) -> events and BVH.
// Event contract: `head` (id 0) and `hand` (id 1 = left, 2 = right; label "left"/"right",
// the person's own sides) carry `world` (filtered, mm, left camera frame), `image` (left px)
// and data {measured, joints: {NAME: {rotation_zxy_deg, quaternion_wxyz, position}}} for the
// joints of that end effector's chain (Hips Spine Neck Head; Shoulder Arm ForeArm Hand),
// data.ik_error_mm; the head adds data.face (the detector saw it this frame).
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "handsight/core/app.hpp"
#include "handsight/core/options.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/ik/skeleton.hpp"
#include "handsight/track/kalman.hpp"
#include "handsight/track/one_euro.hpp"

namespace handsight {

AppSpec mocap_app_spec();

enum class MocapCentre { Seed, Centroid, Palm };

struct MocapSkinOptions {
  /// Where a region's point is: the centre of its minimum-area rectangle (seed §4.6), its
  /// centroid (first moments), or the deepest point of its distance transform (the palm).
  MocapCentre centre = MocapCentre::Palm;
  /// `palm`: the palm's core is the region's pixels whose distance to the border is at least
  /// `palm_core` of the largest (0 = the single deepest point); its distance-weighted centre is
  /// the start. The deepest part sits on the knuckle line, the hand's widest part, while the
  /// palm's centre lies toward the wrist: the point then moves `palm_shift` of the way plus
  /// `palm_shift_radii` inscribed radii toward the region's centroid (never past it).
  double palm_core = 0.85;
  double palm_shift = 0;
  double palm_shift_radii = 0.4;
  /// HSV range, OpenCV units (H 0-180, S and V 0-255); h_min > h_max wraps through red.
  int h_min = 4, h_max = 22, s_min = 45, s_max = 255, v_min = 40, v_max = 255;
  int median = 5;      ///< median filter aperture (odd; seed: CV_MEDIAN)
  int regions = 5;     ///< the largest regions kept (head and its pieces, two hands)
  int min_area = 120;  ///< smaller regions are noise (px, at full resolution)
  int downscale = 2;   ///< segment at 1/downscale of the size (1 = full)
  /// Static-background suppression (the cameras do not move): a pixel whose colour has stayed
  /// within `bg_steady` levels for `bg_frames` frames is learned as background (outside the
  /// face box the labels protect), and a skin pixel within `bg_diff` of its background is not
  /// skin of the person. Skin-coloured wood, cloth and walls drop out after `bg_frames`.
  bool background = true;
  int bg_frames = 10;  ///< frames of steadiness before a pixel is learned as background
  int bg_steady = 8;   ///< a steady pixel's colour stays within this (levels, per channel)
  int bg_diff = 18;    ///< a skin pixel this close to its background colour is background
  /// A moving hand's even skin stays within `bg_steady` for many frames and was learned as
  /// background inside the palm. The background is not learned in a square of
  /// ±`bg_guard_radii` inscribed radii around each hand's point while the hand was measured in
  /// 3-D within `bg_guard_reach_mm` of the head (a backdrop blob taken for a hand is not) and
  /// its point moved within the last `bg_guard_still_frames` frames (0 = no guard).
  double bg_guard_radii = 2;
  double bg_guard_reach_mm = 1000;
  int bg_guard_still_frames = 8;
  /// Depth split (src/apps/mocap/depth_split.hpp): a region larger than a hand
  /// (labels.hand_max_face_areas face boxes: a hand merged with a skin-coloured backdrop not
  /// learned yet) loses the skin pixels that stereo block matching puts more than
  /// `split_behind_mm` behind the head; what is left becomes regions. Disparities are searched
  /// down to `split_near_min_mm` (or a metre before the head), blocks of `split_block` px at
  /// 1/downscale.
  bool split_far = true;
  double split_behind_mm = 400;
  double split_near_min_mm = 300;
  int split_block = 9;
};

struct MocapLabelOptions {
  std::string cascade;        ///< Haar cascade; empty = opencv-data's haarcascade_frontalface_alt2.xml
  double scale_factor = 1.1;  ///< detectMultiScale scale step
  int min_neighbors = 3;      ///< detectMultiScale neighbours
  double margin = 0.25;       ///< a region's box grows by this share on each side before detection
  int min_face_px = 24;       ///< smallest face looked for
  double head_jump_px = 120;  ///< persistence: the head moves at most this far per frame
  int search_every = 6;       ///< while the head is followed, other regions are searched every Nth frame
  /// A face found in a region's window holds at least this share of skin pixels: a face
  /// printed on a box beside a hand holds none (0 = not checked).
  double face_skin_min = 0.2;
  double hand_gate_px = 150;  ///< a hand farther from its prediction is a new hand
  /// The head's point: this fraction of the detected face box's height below its top (the
  /// cascade's box reaches below the mouth, so the mid-face point is above its centre).
  double face_y = 0.42;
  int side_frames = 15;  ///< both hands this long beyond the head on the wrong sides: swapped
  /// A hand's region holds at most this many face boxes (larger: backdrop, or a hand merged
  /// with it; 0 = no limit).
  double hand_max_face_areas = 6;
  /// Pieces of one arm (hand and forearm split at the wrist) this close, box to box, in face
  /// widths, are one hand region (0 = never merged).
  double arm_piece_gap = 0.25;
  /// After each detection of the followed face, this many frames follow it by template
  /// matching instead of the cascade (0 = the cascade every frame; 2 measured in
  /// docs/experiments/mocap.md, session 12).
  int face_track_frames = 2;
  bool mirror = false;      ///< false: the hand on the image's left is the person's right
  bool full_frame = false;  ///< run the detector on the whole frame (the seed's way; slow)
};

enum class MocapFilter { Kalman, OneEuro, None };

struct MocapTrackOptions {
  double q = 4e6;          ///< Kalman process noise, mm²/s³ (hands reach fast)
  double r = 100;          ///< Kalman measurement noise, mm² per coordinate
  double epipolar_px = 6;  ///< rectified rows of a pair differ at most this much
  /// The pairing's disparity refined by matching a rectified patch of the left view along the
  /// right view's row (the region points of two views are not the same surface point).
  bool refine = true;
  int refine_px = 16;  ///< search radius around the regions' disparity
  /// A hand's patch is compared on its skin pixels (grown by `refine_grow_px`: the
  /// silhouette's edge is the hand's) only: the backdrop beside it is 1-2 m farther, at another
  /// disparity. Over sim:mocap seeds 1-8 it lowered the hand error 20.6 -> 19.6 mm (mean of the
  /// medians); the masked correlation is geometry::MaskedRowMatcher (OpenCV's masked
  /// matchTemplate cost 1.2 ms more per pair).
  bool refine_skin_only = true;
  /// The skin pixels compared are grown by this radius (px) to take in the silhouette's edge,
  /// the hand's own texture against an even palm. Each pixel more takes in backdrop 1-2 m
  /// farther, which pulls the disparity to the backdrop's (radii measured in
  /// docs/experiments/mocap.md, session 12).
  int refine_grow_px = 1;
  /// With a prediction, only this many pairings (the nearest it, unrefined) are refined (0 = all).
  int refine_best = 2;
  /// A hand's point lies this far behind the surface the cameras see (the palm centre inside
  /// the hand, behind the palm or the curled fingers), along the viewing ray. The bias it
  /// corrects depends on the pose (sim:mocap seeds 1-8, with 10: an open palm is measured
  /// 11 mm behind its centre, a victory sign 9 mm in front); 12 is the best constant on
  /// seeds 1-8 and held-out 9-14 (docs/experiments/mocap.md, session 12).
  double hand_depth_mm = 12;
  /// A hand farther than this from the head (measured this frame) is not the person's: a
  /// skin-coloured backdrop blob taken for a hand (0 = no limit). An arm's reach from the head
  /// is under a metre.
  double hand_reach_mm = 1200;
  double min_depth_mm = 300, max_depth_mm = 4000;
  double max_speed_mm_s = 5000;  ///< faster than this is a mismatch, not a move
  double jump_margin_mm = 120;   ///< allowance on top of the speed limit
  int lost_frames = 8;           ///< after this many rejected or missing frames the filter restarts
  /// Smoothing of the output points: the Kalman filter's estimate, the 1€ filter of the
  /// measurements, or none (raw triangulated points). The Kalman filter always runs: its
  /// prediction picks the pairing and gates the jumps.
  MocapFilter filter = MocapFilter::Kalman;
  double euro_min_cutoff_hz = 1.0;  ///< 1€ filter: cutoff at rest
  double euro_beta = 0.01;          ///< 1€ filter: cutoff growth per mm/s
};

struct MocapSkeletonOptions {
  int calibration_frames = 15;  ///< frames of the calibration pose at the start (0 = none)
  double height_mm = 1750;      ///< body height when no calibration pose is seen
  double head_cone_deg = 120;   ///< look-at cone of the head (seed §4.4.1)
  double elbow_min_deg = 25;    ///< inner elbow angle limits
  double elbow_max_deg = 180;
  double elbow_swivel_deg = 30;  ///< elbows swing out this much as the hands rise
};

struct MocapAppOptions {
  MocapSkinOptions skin;
  MocapLabelOptions labels;
  MocapTrackOptions track;
  MocapSkeletonOptions skeleton;
  std::string record;  ///< BVH file written at the end of the run (atomically); empty = none
  bool annotate = true;
};
const OptionSchema<MocapAppOptions>& mocap_app_schema();

/// One skin region of one view.
struct MocapRegion {
  cv::Point2d centre{0, 0};  ///< full-resolution px (raw, distorted image)
  cv::Rect box;              ///< bounding box, full-resolution px
  double area = 0;           ///< px at full resolution
  // Shape (full-resolution px): first moments, the principal axis (unit vector of the second
  // moments' larger eigenvalue; its sign is arbitrary), the inscribed radius (the distance
  // transform's peak, at the `palm` centre; 0 for the other centre modes), and the spreads
  // (standard deviations) along the axis and across it.
  cv::Point2d centroid{0, 0};
  cv::Point2d axis{1, 0};
  double radius = 0;
  double spread_along = 0, spread_across = 0;
  /// A piece the depth split cut out of a region merged with the backdrop (MocapSkinOptions::split_far).
  bool split = false;
};

enum MocapEffector : int { kMocapHead = 0, kMocapLeft = 1, kMocapRight = 2 };
const char* mocap_effector_name(int e);

/// Labels of the left view's regions: which region is which end effector (-1 = none).
struct MocapLabels {
  std::array<int, 3> region{-1, -1, -1};
  /// The left-view point of each labelled effector: the hands' region points; the head's is
  /// the detected face's centre (a head region also holds the neck), or, while the detector
  /// drops out, the region's top centre plus the face's last offset from it.
  std::array<cv::Point2d, 3> point{};
  /// The face was found this frame: by the detector, or (face_tracked) by the last
  /// detection's template on the frame right after it.
  bool face_detected = false;
  bool face_tracked = false;
  std::optional<cv::Rect> face;        ///< where (full-resolution px)
  std::array<cv::Point2d, 3> image{};  ///< last image position per effector
  std::array<bool, 3> known{false, false, false};
};

/// One end effector after the 3-D stage.
struct MocapEffectorState {
  bool valid = false;                        ///< has an estimate (measured now or recently)
  bool measured = false;                     ///< triangulated this frame
  bool rejected = false;                     ///< a measurement this frame was an impossible jump
  cv::Point3d raw{0, 0, 0}, world{0, 0, 0};  ///< triangulated and filtered, mm, left camera frame
  cv::Point2d left{0, 0}, right{0, 0};       ///< the pair used (raw px)
  int unseen = 0;
};

/// Labels for one view alone (mono sources: `eval mocap` on a video): skin + labels stages.
class MocapLabeller {
 public:
  explicit MocapLabeller(const MocapAppOptions& opt = {});
  ~MocapLabeller();
  MocapLabeller(MocapLabeller&&) noexcept;
  MocapLabeller& operator=(MocapLabeller&&) noexcept;
  void process(const cv::Mat& bgr);
  const std::vector<MocapRegion>& regions() const;
  const MocapLabels& labels() const;
  std::vector<const Stage*> stages() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The whole pipeline without the App wrapper (eval and bench drive it frame by frame).
class MocapTracker {
 public:
  MocapTracker(StereoRig rig, MocapAppOptions opt = {});
  ~MocapTracker();
  MocapTracker(MocapTracker&&) noexcept;
  MocapTracker& operator=(MocapTracker&&) noexcept;
  /// One stereo pair (BGR) at time t seconds. Throws InputError for frames of another size
  /// than the rig's.
  void process(const cv::Mat& left, const cv::Mat& right, double t);
  const std::vector<MocapRegion>& regions(int view) const;
  const MocapLabels& labels() const;
  const std::array<MocapEffectorState, 3>& effectors() const;
  /// The skeleton of the last frame; empty until all three end effectors were seen once.
  const std::optional<ik::SkeletonPose>& pose() const;
  const ik::Skeleton* skeleton() const;
  /// Calibration: "pose" (lengths from the calibration pose), "default" (height_mm), or
  /// "pending"; and the reason the pose was not used.
  const std::string& calibration() const;
  const std::string& calibration_note() const;
  const StereoRig& rig() const;
  std::vector<const Stage*> stages() const;
  /// Both views side by side: regions, labels, face box and the skeleton projected.
  void draw(const cv::Mat& left, const cv::Mat& right, cv::Mat& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// opencv-data's frontal-face cascade (haarcascade_frontalface_alt2.xml, seed §4.6), or
/// `path` when given. Throws InputError naming the file when it is missing or unreadable.
std::string mocap_cascade_path(const std::string& path = "");

}  // namespace handsight
