#pragma once
// `handsight run glove`: seed 000's coloured-glove pose controller.
//   frame -> cloth (white glove regions, 1/4 resolution) -> background (static clutter mask)
//         -> detect (colour LUT + one-pass labelling in the glove's box, one component per
//            colour) -> match (pairwise-angle identifier, library match, re-rank, placement)
//         -> refine (drop blobs beyond the placed hand's reach, re-choose colours where the
//            matched layout puts them) -> hold (hysteresis)
//   -> Pose / Warning events, and the seed's "i j angle" blocks on stream sinks.
// The stages live in src/apps/glove/stages.hpp; this header is what the app, `eval glove`,
// `bench glove` and library users need.
#include <memory>
#include <string>
#include <vector>

#include "handsight/blobs/color_blobs.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/options.hpp"
#include "handsight/recognise/pose_identifier.hpp"
#include "handsight/recognise/pose_library.hpp"
#include "handsight/segment/palette.hpp"

namespace handsight {

/// `run glove` app spec (registered in src/apps/registry.cpp).
AppSpec glove_app_spec();

/// Seed 000 appendix A: "count < 50" pixels = the colour is missing (used on rendered patch
/// pixels: library capture from simulator truth, the eval's diagnostics, the seed's matcher).
inline constexpr int kSeedMinArea = 50;

inline constexpr char kDefaultGlovePalette[] = "config/glove/sim_palette.yaml";
inline constexpr char kDefaultGloveLibrary[] = "config/glove/sim_library.yaml";

/// Resolves a path given relative to the source tree when it does not exist as given
/// (so `handsight run glove` works from any folder).
std::string glove_resolve_path(const std::string& path);

/// The palette file at `path` (resolved as above). Throws InputError when it is missing or bad.
Palette load_glove_palette(const std::string& path);

/// Which component stands for a colour: Largest = the seed's rule ("largest"); Glove = the
/// largest after weighting each component by how much white glove cloth rings it, so a patch on
/// the glove beats a bigger patch of the same colour in the background ("glove").
enum class GloveSelect { Glove, Largest };

/// The tracker's options; the one-line meaning, range and unit of each key are in
/// glove_tracker_schema() (and `handsight run glove --help-config`). Measurements behind the
/// defaults: docs/experiments/glove.md.
struct GloveTrackerOptions {
  /// Blob pixels below which a colour is missing: 35 blob px stand for the seed's 50 patch px,
  /// because a small patch's blob keeps only about half its rendered pixels.
  int min_area = 35;
  int min_colors = 3;
  int background_frames = 30;
  int background_scale = 4;
  /// Late clutter: a glove-coloured cell still for this many frames in a row away from the
  /// glove is learned as clutter after the start (an object the hand hid while the model
  /// learned, or backdrop panned into view). 0 = only the first background_frames learn.
  int background_late_frames = 15;
  /// The background model follows the backdrop's shift (a hand-held or slowly panning camera):
  /// the shift since learning is tracked each frame and the learned clutter moves with it.
  bool background_pan = true;
  /// Online white balance from the glove's white cloth (segment/white_balance.hpp): the light's
  /// colour cast beyond `white_balance_dead_band` (|log| per channel) is undone before any
  /// colour test; after `white_balance_reset_frames` frames without a glove it starts again.
  bool white_balance = true;
  double white_balance_dead_band = 0.03;
  double white_balance_rate = 0.3;
  int white_balance_reset_frames = 90;
  bool robust_placement = true;
  GloveSelect select = GloveSelect::Glove;
  int rerank = 128;
  double rerank_weight = 20.0;
  double rerank_angle_weight = 1.0;
  double rerank_missing = 2.0;
  int hold_frames = 0;
  double hold_margin = 0.1;
  /// Re-rank: the layout residual may leave one colour out at this cost (< 0 = off): a blob of
  /// clutter then costs the right entry 0.1, not its whole misfit (session 20: seeds 1-40 top-1
  /// 0.949 -> 0.951, min 0.838 -> 0.875; held-out 41-60 0.933 -> 0.938; drift=2 0.897 -> 0.902).
  double rerank_drop = 0.1;
  /// Re-rank weight of area_log_spread: a turned hand shows some patches smaller than others,
  /// which the centroid fit cannot see (docs/experiments/glove.md, session 14).
  double rerank_area_spread = 1.0;
  /// Re-rank weight of shape_distance: a turned hand flattens its patches' discs (0 = off).
  double rerank_shape = 3.0;
  /// The reported rotation corrects the matched entry's for the viewing direction: a hand
  /// near the image's edge is seen turned by the ray's angle (up to 27 degrees at 62 degrees of
  /// field), so the entry captured elsewhere is carried over by the two rays' rotations and the
  /// fit's in-plane turn, then snapped to the library's nearest rotation.
  bool rotation_from_view = true;
  /// The camera's horizontal field of view (degrees) for the viewing rays; the library's
  /// capture is taken to have the same.
  double camera_hfov = 62.0;
  double outlier_penalty = 0.05;
  bool compact = true;
  double track_weight = 2.0;
  double track_radius = 15.0;
  /// Compact re-choice: colour c's Gaussian radius is reach_c times the first choices' median
  /// distance to their median (at least 40 px); reach_c is this quantile over the library's
  /// entries (compact_reach_for), so the wrist band of a fist, far from the bunched
  /// fingertips, is not traded for a nearer decoy. 0 = reach 2 for every colour.
  double compact_reach_quantile = 0.9;
  /// Compact re-choice: a component farther than this many Gaussian radii from the first
  /// choices' median is no patch of this glove, even when it is its colour's only component
  /// (a few mixed pixels on a far clutter edge turned a fist into a point at 320x240).
  /// 0 = no limit.
  double compact_max_distance = 3.0;
  /// Compact re-choice: the cluster's centre is taken over the first choices within this many
  /// hand reaches (hand_proportions: the hand's size from the blobs' areas) of the first choice
  /// with the most others that near, so glove-coloured clutter far away, however many colours
  /// it takes, does not move the centre (0 = the median of every first choice).
  double compact_support = 1.0;
  /// Compact re-choice: with compact_support, a component farther from the cluster's centre than
  /// this many times that hand's-reach radius is no patch of the glove (0 = no such limit).
  double compact_hand_limit = 2.0;
  /// A component is no patch when the same colour's other components within its box grown by
  /// the ring's width hold more than this many times its own pixels: a patch is one solid blob,
  /// sensor noise on a dark or pale object of the colour breaks into many fragments, a few of
  /// them above min_area on a small frame (0 = off; 0.3 measured in docs/experiments/glove.md).
  double speckle_ratio = 0.3;
  /// A component's score is area^ring_area_power x (0.02 + its white-ring fraction)^2. Below 1
  /// the ring counts for more against size: a large glove-coloured object that touches the
  /// glove's cloth on one side no longer outweighs a small patch ringed all round (session 21,
  /// 1 / 0.75 / 0.6: seeds 1-40 top-1 0.964 / 0.966 / 0.966, drift=2 0.907 / 0.919 / 0.921).
  double ring_area_power = 0.6;
  /// A component is no patch when more than this share of its white-ring samples are masked
  /// static clutter of its own colour: it is a piece of that clutter the background model could
  /// not mask where the glove hid it while learning (0 = off).
  double clutter_ring = 0.2;
  bool glove_mask = true;
  bool layout_refine = true;
  double layout_sigma = 0.25;
  int layout_hypotheses = 6;
  double layout_margin = 0.05;
  /// A hand's patches lie within its reach of its centre: the library's farthest patch from
  /// its entry's centre, in hand scales, times this. After the match, blobs beyond the placed
  /// hand's reach are dropped and the rest matched again; the refine stage's hypotheses take no
  /// component beyond their own placement's reach (0 = off).
  double hand_reach = 2.0;
  bool library_colors_only = true;
  int roi_margin = 24;
  int lut_bits = 8;
  int mask_min_value = 110;
  double mask_max_saturation = 0.3;
};

/// Every tracker key with default, range, unit and meaning.
const OptionSchema<GloveTrackerOptions>& glove_tracker_schema();

/// The app's own keys around the tracker's.
struct GloveAppOptions {
  std::string palette = kDefaultGlovePalette;
  std::string library = kDefaultGloveLibrary;
  GloveTrackerOptions tracker;
  int warning_frames = 3;
  bool annotate = true;
  std::string haptics = "none";
  int haptic_port = 0;
};
const OptionSchema<GloveAppOptions>& glove_app_schema();

/// What the per-frame path found in one frame.
struct GloveResult {
  std::vector<ColorBlob> blobs;  ///< the component chosen per colour
  PoseIdentifier identifier;
  PoseMatch match;      ///< best library entry
  PoseMatch runner_up;  ///< best entry of another pose
  HandPlacement placement;
  bool visible = false;   ///< >= min_colors colours seen
  bool at_edge = false;   ///< a glove blob touches the image border
  bool learning = false;  ///< still learning the background (no match this frame)
  /// The hand's 3-D rotation (rx, ry, rz degrees, geometry/rotation.hpp): the library's
  /// rotation nearest to rotation_estimate (with rotation_from_view off: the matched entry's).
  cv::Vec3d rotation{0, 0, 0};
  /// The matched entry's rotation carried to this view: corrected for where each was seen
  /// (the viewing rays through the two hands differ) and for the in-plane turn of the fit.
  cv::Vec3d rotation_estimate{0, 0, 0};
};

/// The whole per-frame path without events or drawing — shared by the app, `eval glove`
/// and `bench glove`: a composition of the stages named at the top of this file. No
/// allocation per frame once warmed up (except the background model's first frames).
class GloveTracker {
 public:
  GloveTracker(Palette palette, PoseLibrary library, GloveTrackerOptions opt = {});
  ~GloveTracker();
  GloveTracker(GloveTracker&&) noexcept;
  GloveTracker& operator=(GloveTracker&&) noexcept;
  void process(const cv::Mat& bgr, GloveResult& r);
  /// Match + placement of an identifier (the match stage alone; fills r.match, r.runner_up,
  /// r.placement). With re-ranking, match.distance is the re-rank score.
  void match_identifier(const PoseIdentifier& id, GloveResult& r);
  const Palette& palette() const;
  const PoseLibrary& library() const;
  const GloveTrackerOptions& options() const;
  /// Takes the keys the options table marks live (min_colors, hold_frames, hold_margin) from
  /// `o` between frames; every other key stays as the tracker was made with.
  void set_live_options(const GloveTrackerOptions& o);
  /// The options at the last frame's size: pixel lengths and areas scaled by width / 640
  /// (the defaults are tuned at 640x480; the glove spans proportionally more pixels on a
  /// larger frame of the same field of view).
  const GloveTrackerOptions& effective_options() const;
  /// The box the last frame's colours were classified in (select=glove: around the glove; the
  /// whole frame when no glove region was found) — for pictures and diagnostics.
  cv::Rect searched_box() const;
  /// Re-matches the refine stage has run so far, and how many of them were kept (diagnostics).
  int64_t layout_rematches() const;
  int64_t layout_refinements() const;
  /// The stages in processing order (timed; each can draw its debug picture).
  std::vector<const Stage*> stages() const;
  /// Observations (centroid, area) for the identifier from a blob list.
  static void observations(const std::vector<ColorBlob>& blobs, std::vector<ColorObservation>& obs);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A patch cluster's centre (per-axis upper median of the points) and spread (upper median of
/// their distances to it): one definition for the compactness re-choice and for the library
/// statistic its radius comes from (compact_reach_for). `scratch` is reused (no allocation once
/// warm); an empty list gives {0, 0}, 0.
struct PatchCluster {
  cv::Point2d centre{0, 0};
  double spread = 0;
};
PatchCluster median_cluster(const std::vector<cv::Point2d>& points, std::vector<double>& scratch);

/// How big a hand's patches are and how far they lie from its centre, in hand scales
/// (PoseLibraryEntry::scale): per colour the median over the entries showing it of
/// area / scale² (0 where no entry records an area), and the farthest patch centroid from its
/// entry's centre / scale. A blob's area then says how big the hand it belongs to is, and the
/// reach how far from that hand's centre its patches can be.
struct HandProportions {
  std::vector<double> area_per_scale2;
  double reach = 0;
};
HandProportions hand_proportions(const PoseLibrary& library);

/// Per colour: the `quantile` over the library's entries of the colour's centroid distance to
/// the entry's median centroid (per-axis median of its colours), divided by the entry's median
/// such distance — how far out of the patch cluster a colour lies in the hand's own layouts
/// (the wrist band of a fist lies several median distances from the fingertips). At least 2;
/// 2 for a colour seen in fewer than 20 entries.
std::vector<double> compact_reach_for(const PoseLibrary& library, double quantile);

/// Builds the tracker from app options (palette, library and the tracker keys). Throws
/// InputError for bad files / colour mismatches / values out of range.
GloveTracker make_glove_tracker(const GloveAppOptions& o);
GloveTracker make_glove_tracker(const Config& c);

/// Draws the annotated picture: centroids + colour names, hand centre, pose, and a small
/// picture of the matched library entry's centroid layout.
void draw_glove_annotation(const cv::Mat& bgr, const GloveResult& r, const GloveTracker& t, cv::Mat& out);

/// The seed's wire format (§3.3.2): per frame, one "i j angle" line per pair of colours seen
/// (angle -1.0 when a pair is missing) and an empty line ending the block, built from the
/// frame's Pose event (data.identifier, data.seen). Stream sinks of `run glove` speak it.
class GloveBlockProtocol final : public LineProtocol {
 public:
  void encode(const FrameEvents& f, std::vector<std::string>& lines) override;
};

}  // namespace handsight
