#pragma once
// `handsight run desk`: seed 003's stereo fingertip pointing on an augmented desk.
//   stereo frame -> blob (luminance threshold inside the calibrated screen area, optionally
//   only in the Kalman-predicted windows) -> contour (8-connected chain codes) -> fingertip
//   (direction-cancellation vector, one O(n) pass per contour, one tip per blob) -> 3-D
//   (left/right tips paired by ray gap, triangulated, one constant-velocity Kalman filter per
//   fingertip, identities kept frame to frame) -> touch (plane distance with hysteresis)
//   -> fingertip (hover) and touch_down / touch_move / touch_up events.
// Event contract: touch_* carry `id` (the touch, stable while it lasts), `screen` [x, y]
// screen px, `world` (filtered, mm, left camera frame), data.screen_size [W, H],
// data.plane_distance_mm and data.track; `fingertip` events carry `screen`, `world`, `image`
// (left px), data.plane_distance_mm, data.touching; id = the fingertip's track.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "handsight/blobs/chain_code.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/options.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/geometry/screen_calibration.hpp"
#include "handsight/track/kalman.hpp"

namespace handsight {

AppSpec desk_app_spec();

enum class DeskLuminance { Mask, Fixed, Otsu };

struct DeskBlobOptions {
  /// How the hand's luminance is told from the screen's: the seed's bit mask, a fixed grey
  /// threshold, or Otsu's threshold of the screen area's histogram each frame (the default:
  /// a lit hand over a glowing screen is darker than the screen, but not below 16).
  DeskLuminance luminance = DeskLuminance::Otsu;
  /// Seed 003 §4.1: a pixel is hand when (grey & mask) == 0; 240 = 11110000 (grey < 16).
  int mask = 240;
  int threshold = 160;                ///< luminance=fixed: hand when grey < threshold
  int otsu_min = 60, otsu_max = 220;  ///< luminance=otsu: the threshold is clamped to this range
  /// Screen picture model (seed 003 §6.2: "low luminance parts [of the displayed image] will be
  /// mistaken for the blob of the hand"): a per-view colour picture of the screen learnt from the
  /// frames, starting from the first one. A hand pixel must also differ from it by more than
  /// `background_contrast` (sum of |B|+|G|+|R| differences), so the picture's own dark parts
  /// (title bars, text, icons) never join the hand's blob, while a finger over them still
  /// differs in colour. Outside the hand (dilated by `background_guard_px`) the picture follows the
  /// frames at `background_rate` per frame; under the hand at `background_rate_hand` (a hand
  /// resting for seconds stays, a region the hand covered in the first frame is relearnt).
  bool background = true;
  int background_contrast = 60;         ///< sum of channel differences, grey levels
  double background_rate = 0.05;        ///< per frame, outside the hand
  double background_rate_hand = 0.002;  ///< per frame, under the hand
  int background_guard_px = 6;          ///< the hand's mask is dilated by this before updating
  int background_every = 4;             ///< the picture is updated every this many frames (cost)
  /// A blob that does not enter the screen area from its edge is no hand (a hand comes in over
  /// the edge): the picture under it follows the frames at `background_rate`, not at
  /// `background_rate_hand`. A wrong picture (where a hand rested while the picture was learnt)
  /// makes a dark screen part differ from it, so it is masked as hand, and under the hand it
  /// would be relearnt only at the slow rate: it held itself for hundreds of frames and joined
  /// the finger's blob when the finger came near (sim:desk seed 38, docs/experiments/desk.md).
  bool background_islands = true;
  /// Start-up: 0 = the first frame is the picture everywhere (a hand present then is found once
  /// it moves off where it was, and the screen's dark parts it covered stay "hand" until then).
  /// N > 0 (default) = the first frame's dark pixels are unknown, the luminance rule alone decides
  /// there, and they are learnt when first seen outside the hand or after N frames under it.
  /// Fingertips do not press on unknown picture (a dark title bar joined to the hand in the
  /// first second is not a finger).
  int background_warmup_frames = 30;
  /// A skin model (segment/skin; `handsight board train-skin` makes one for real hands): under
  /// the hand the picture is not learnt where the frame's pixel is skin, so a fingertip resting
  /// for seconds is not absorbed into the picture, while the ghosts `background_rate_hand` is
  /// for (screen parts the picture got wrong, the arm's sleeve) are still relearnt. Empty = off.
  std::string skin = "config/board/skin.yml";
  /// A finger over screen content of its own colour (a dark grey text line under a grey-brown
  /// finger) differs from the picture by less than `background_contrast` there, so the
  /// picture test cuts the finger into stripes that the opening then erases. A closing of this
  /// radius, kept to pixels the luminance rule calls hand, joins the stripes again (0 = off).
  int close_px = 2;
  int open_px = 2;                ///< morphological opening radius (removes thin dark lines of the picture)
  int border_px = 3;              ///< the screen area is shrunk by this (its edge blurs into the desk)
  bool predicted_window = false;  ///< threshold only around each fingertip's Kalman prediction
  int window_px = 160;            ///< side of that window
};

enum class DeskTipPick { Norm, Farthest };

struct DeskFingertipOptions {
  /// Among the positions passing the DCV criteria: the smallest norm (seed 003) or the one
  /// farthest from where the blob enters the screen area (the arm), which skips knuckles and
  /// thumbs whose span happens to cancel better than the foreshortened tip of a pressing finger.
  DeskTipPick pick = DeskTipPick::Farthest;
  int refine_codes = 3;  ///< the tip is the mean of the contour points within this many codes
  /// The tip is the end of the finger's outline along its midline, to a fraction of a pixel: the
  /// vertex of a parabola fitted, in the finger's own axes, to the contour points around the
  /// point farthest along the midline. The contour mean (refine_codes) lies inside a curved end
  /// and moves by up to a pixel when the pick moves by one code; at 12 mm of depth per pixel of
  /// disparity that was the largest Table-1 error (docs/experiments/desk.md, 25 Dec).
  bool end_fit = true;
  int dcv_s = 40;              ///< DCV half window (seed 003 §4.2)
  int dcv_max_component = 12;  ///< accept |v_j| <= this
  int dcv_max_norm = 30;       ///< accept sum |v_j| <= this
  FingertipCriteria criteria() const { return {dcv_s, dcv_max_component, dcv_max_norm}; }
  int min_area = 120;        ///< blobs below are not hands (px; a finger at the far corner is ~250 px at 640x480)
  bool require_edge = true;  ///< a hand blob enters the screen area from its edge
  int max_tips = 4;          ///< fingertips per view (largest blobs first)
};

struct DeskTrackOptions {
  double q = 2e5;   ///< Kalman process noise: white-noise acceleration density, mm²/s³
  double r = 25.0;  ///< Kalman observation noise: variance of a triangulated coordinate, mm²
  track::KalmanOptions kalman() const { return {q, r, 1e5}; }
  double max_ray_gap_mm = 12;   ///< left/right tips whose rays miss by more are not one point
  double match_radius_mm = 80;  ///< a measurement farther from every prediction starts a new fingertip
  int lost_frames = 5;          ///< a fingertip unseen this long ends
  double min_height_mm = -20;   ///< a pair triangulated farther below the screen plane is a mismatch
  double max_height_mm = 300;   ///< ... or this far above it (its touch ends)
  /// The two views' outline ends (end_fit) are not the same point of the finger: each is where
  /// that camera's line of sight grazes the round end, so their triangulation lies about the
  /// end's radius off the apex, towards the cameras. With the end as a sphere of the finger's
  /// half width, the point is moved from that silhouette point to the apex along the finger's
  /// axis. The axis' direction on the screen comes from the image; its pitch to the screen,
  /// which a rig whose baseline runs along the finger cannot measure, is cap_pitch_deg.
  bool cap_model = true;
  double cap_pitch_deg = 30;  ///< the finger's end pitched this much down towards the screen
};

struct DeskTouchOptions {
  double press_mm = 40;  ///< seed 003 §5: press below 4 cm
  /// Release above this (hysteresis). 60, not 50: near the screen's far edge the triangulated
  /// depth of a tip is noisy by 10-20 mm, and a lifting tip measured back below press_mm after
  /// a release at 50 made one tap two (sim:desk seed 10, docs/experiments/desk.md).
  double release_mm = 60;
  double move_px = 1;  ///< touch_move when the screen point moved this far
  /// A fingertip presses or releases only on frames where it was measured in both views, and
  /// only once it has been measured this many times: a Kalman prediction coasting through a
  /// missed frame, or a one-off mismatched pair, never makes a touch.
  int min_hits = 3;
  /// A fingertip presses only after a descent: measured at least descent_mm below the highest
  /// point its track was measured at (the seed's tap comes from above). A dark title bar that
  /// joins the hand's blob puts a tip on the screen that never came down, and a track first
  /// seen while lifting away is at its highest: neither presses. A new track born within
  /// descent_carry_px (screen) of where another ended, at most descent_carry_frames before,
  /// carries on that track's descent (a fingertip lost for a few frames on its way down; near
  /// the screen's far edge a hovering tip is outside the searched area and is first seen low).
  /// On (default) since 25 Dec 2026: sim:desk seeds 1-45 have no false touch left (6 before)
  /// and one tap more missed (docs/experiments/desk.md). Off: a confirmed tip presses below
  /// press_mm wherever its track began.
  bool require_hover = true;
  double descent_mm = 15;
  int descent_carry_frames = 30;
  double descent_carry_px = 60;
  /// A touching fingertip whose track ends holds its touch this many frames: a track that is
  /// born within rejoin_px of its last screen point meanwhile continues the same touch (a drag
  /// over dark screen content loses the tip for a few frames; that is not a release and a new
  /// press). 0 (default) = a lost track releases at once; measured in docs/experiments/desk.md
  /// (the demo's tip is lost for 20-30 frames over the drawn graph and, in a drag, comes back
  /// more than rejoin_px away: a motion-predicted rejoin is the next step).
  int grace_frames = 0;
  double rejoin_px = 80;  ///< screen px
};

struct DeskAppOptions {
  std::string screen;          ///< screen calibration file (when --calibration is the rig alone)
  std::string graph;           ///< interactive graph drawing (seed 003 §5): the graph's JSON file ("" = off)
  std::string graph_out;       ///< the final layout ("" = GRAPH's folder, NAME.layout.json)
  double graph_unit_px = 110;  ///< Eades' natural spring length in screen px
  double graph_grab_px = 40;   ///< a touch this close to a node grabs it
  double graph_drag_px = 20;   ///< a grabbed node moves once its touch has moved this far (a tap does not move it)
  int graph_steps = 1;         ///< spring-embedder steps per frame
  /// A `status` event labelled "graph" with the layout each frame (the studio's graph page).
  bool graph_events = false;
  DeskBlobOptions blob;
  DeskFingertipOptions fingertip;
  DeskTrackOptions track;
  DeskTouchOptions touch;
  bool annotate = true;
};
const OptionSchema<DeskAppOptions>& desk_app_schema();

/// One fingertip in one view.
struct DeskTip {
  cv::Point2d image{0, 0};
  int contour = -1;  ///< index into that view's contours
  int norm = 0;      ///< L1 norm of its DCV
  /// The end of the finger's outline (end_fit; `image` otherwise), the unit direction of its
  /// midline towards the tip and its half width, px (0 when not measured).
  cv::Point2d end{0, 0};
  cv::Point2d axis{0, 0};
  double half_width_px = 0;
};

/// One tracked fingertip after the 3-D stage.
struct DeskTrack {
  int id = -1;
  bool measured = false;  ///< seen in both views this frame
  int hits = 0;           ///< frames it was measured in, since it started
  cv::Point2d left{0, 0}, right{0, 0};
  cv::Point3d measured_world{0, 0, 0}, world{0, 0, 0};  ///< raw and filtered, mm
  /// The apex of the finger's end from the outline ends (end_fit, cap_model), raw and filtered:
  /// the point reported. `world` (from the contour tips) is the one pairing, tracking and the
  /// touch decisions use, as measured on sim:desk seeds 1-60.
  cv::Point3d measured_apex{0, 0, 0}, apex{0, 0, 0};
  int unseen = 0;
  /// The screen picture under its tip is learnt in both views (false in the start-up warm-up
  /// where the first frame was dark): a fingertip only presses where it is.
  bool picture_known = true;
};

/// One fingertip's state after the touch stage.
struct DeskPointer {
  int track = -1;
  int touch_id = -1;  ///< >= 0 while touching
  bool touching = false;
  bool lost = false;  ///< the fingertip ended this frame (only its touch_up is reported)
  double plane_distance_mm = 0;
  cv::Point2d screen{0, 0};
  cv::Point2d image{0, 0};
  cv::Point3d world{0, 0, 0};
};

/// Touch hysteresis of one fingertip (seed 003 §5 with a release threshold).
class TouchHysteresis {
 public:
  enum class Step { None, Down, Move, Up };
  explicit TouchHysteresis(DeskTouchOptions o = {}) : opt_(o) {}
  /// Feeds one distance and screen point; returns what happened.
  Step update(double plane_distance_mm, const cv::Point2d& screen);
  /// Ends a touch (the fingertip was lost): Up when touching, else None.
  Step lost();
  bool touching() const { return down_; }

 private:
  DeskTouchOptions opt_;
  bool down_ = false;
  cv::Point2d last_{0, 0};
};

/// The pipeline without the App wrapper (eval and bench drive it frame by frame).
class DeskTracker {
 public:
  DeskTracker(StereoRig rig, geometry::ScreenCalibration screen, DeskAppOptions opt = {});
  ~DeskTracker();
  DeskTracker(DeskTracker&&) noexcept;
  DeskTracker& operator=(DeskTracker&&) noexcept;
  /// One stereo pair (BGR or grey) at time t seconds. Throws InputError for images of
  /// another size than the rig's.
  void process(const cv::Mat& left, const cv::Mat& right, double t);
  const std::vector<DeskPointer>& pointers() const;
  const std::vector<DeskTrack>& tracks() const;
  /// Tips and contours of the last frame, per view (0 = left).
  const std::vector<DeskTip>& tips(int view) const;
  const std::vector<ChainContour>& contours(int view) const;
  const cv::Mat& blob_mask(int view) const;
  /// Touch transitions of the last frame: (pointer index, step).
  const std::vector<std::pair<int, TouchHysteresis::Step>>& steps() const;
  const geometry::ScreenCalibration& screen() const;
  const StereoRig& rig() const;
  std::vector<const Stage*> stages() const;
  /// Left and right views with blob, contour, fingertip, screen point and touch state.
  void draw(const cv::Mat& left, const cv::Mat& right, cv::Mat& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace handsight
