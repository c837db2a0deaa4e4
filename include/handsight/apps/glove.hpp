#pragma once
// `handsight run glove`: seed 000's coloured-glove pose controller.
//   frame -> colour blobs (LUT + one-pass labelling, background mask) -> identifier (pairwise
//   angles) -> library match (symmetric mean squared angle difference) -> placement (hand
//   centre, scale, in-plane angle) -> Pose / Warning events + the seed's "i j angle" block.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "handsight/apps/glove_mask.hpp"
#include "handsight/blobs/color_blobs.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/source.hpp"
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

/// The palette file at `path`; when it is the default and does not exist, a palette made
/// from the simulator's glove colours (sim/glove.hpp). Throws InputError otherwise.
Palette load_glove_palette(const std::string& path);

/// A palette made from the simulator's painted colours: hue of the paint, hue std 6 deg,
/// saturation/value floors well below the paint (shading, drift).
Palette palette_from_sim_glove();

/// Which component stands for a colour: Largest = the seed's rule ("largest"); Glove = the
/// largest after weighting each component by how much white glove cloth rings it, so a patch on
/// the glove beats a bigger patch of the same colour in the background ("glove").
enum class GloveSelect { Glove, Largest };

struct GloveTrackerOptions {
  /// Blob pixels below which a colour is missing. The seed's rule is 50 px of patch; a small
  /// patch's blob keeps only about half its rendered pixels (blurred rims mixed with the white
  /// cloth fall below the palette's saturation floor: blob/patch area median 0.51 for patches
  /// under 120 px on sim:glove seed 5), so 35 blob px stands for the seed's 50 patch px
  /// (measured, 1000 frames, seeds 1/3/11: top-1 0.937/0.923/0.837 at 50, 0.946/0.944/0.841 at 35).
  int min_area = 35;
  int min_colors = 3;             ///< fewer visible colours = no glove in view
  /// Frames learned as background at start (0 = off): static glove-coloured clutter is
  /// masked, cells that change or move (motion gating) stay open (segment/background.hpp).
  int background_frames = 30;
  /// The background model runs on the frame shrunk by this factor (its mask scaled back up).
  int background_scale = 4;
  bool robust_placement = true;
  /// Which component stands for a colour (config key `select`).
  GloveSelect select = GloveSelect::Glove;
  int rerank = 128;  ///< re-rank the k best (leave-one-out seed distance) by layout; >= library size = every entry; 0/1 = off
  double rerank_weight = 20.0;    ///< weight of the Procrustes residual (layout_residual) in the re-rank score
  double rerank_angle_weight = 1.0;  ///< weight of the angle distance in the re-rank score
  double rerank_missing = 2.0;    ///< re-rank: cost per colour seen on one side only, over the colours seen
  /// Hysteresis: keep the previous pose unless another beats it by hold_margin (score) in
  /// hold_frames consecutive frames (0 = off).
  int hold_frames = 0;              ///< measured: +-1% top-1 on the sim stream, so off by default
  double hold_margin = 0.1;
  double rerank_drop = -1.0;      ///< re-rank: residual may leave one colour out at this cost (< 0 = off)
  /// Also match with each colour left out in turn (a patch lost in same-coloured background
  /// or replaced by clutter), at this extra cost; < 0 = off.
  double outlier_penalty = 0.05;
  bool compact = true;            ///< "glove" selection: re-choose each colour near the first choices' median
  double track_weight = 2.0;      ///< compact re-choice: bonus for a component near last frame's blob (0 = off)
  double track_radius = 15.0;     ///< ... Gaussian radius of that bonus, pixels
  /// Compact re-choice: the Gaussian radius of colour c is reach_c times the first choices'
  /// median distance to their median (at least 40 px), reach_c this quantile over the library
  /// entries of colour c's distance to its entry's median in units of that entry's median
  /// distance (compact_reach_for); 0 = reach 2 for every colour. Measured (1000 frames, top-1,
  /// seeds 3/7/11/1): 0 -> 0.949/0.899/0.851/0.957, 0.9 -> 0.949/0.899/0.851/0.986 (the wrist
  /// band of a fist is no longer traded for a nearer purple decoy), 0.95 -> 11: 0.837, 0.99 ->
  /// 7/11: 0.879/0.802; held-out seeds 5/13/17/21 unchanged at 0.9.
  double compact_reach_quantile = 0.9;
  /// "glove" selection: keep only components ringed by the white region that rings the most
  /// distinct colours (apps/glove_mask.hpp).
  bool glove_mask = true;
  /// "glove" selection: after the match, re-choose each colour's component near where the
  /// matched entry's layout (placed on the image) puts it, and keep the new blobs when they
  /// match better (refine_by_layout).
  bool layout_refine = true;
  double layout_sigma = 0.25;  ///< ... Gaussian radius of that prior, times the placed layout's rms radius
  int layout_hypotheses = 6;   ///< ... entries tried: the best entry of each of this many best poses
  double layout_margin = 0.05;  ///< ... the new blobs' score must be lower by more than this
  /// "glove" selection: ignore colours no library entry shows (see library_color_).
  bool library_colors_only = true;
  /// "glove" selection: colours are classified and labelled only inside the glove region's box
  /// (found at 1/4 resolution) grown by this many pixels; the whole frame when none is found.
  int roi_margin = 24;
  /// Colour LUT bits per channel (8 = exact, 16 MiB; 7 = 2 MiB; 6 = 256 KiB, cells classified
  /// by their centre colour) — segment/palette.hpp.
  int lut_bits = 8;
  int mask_min_value = 110;          ///< glove mask: max(B,G,R) of white cloth
  double mask_max_saturation = 0.3;  ///< glove mask: (max - min) / max of white cloth
};

/// What the per-frame path found in one frame.
struct GloveResult {
  std::vector<ColorBlob> blobs;   ///< largest component per colour
  PoseIdentifier identifier;
  PoseMatch match;                ///< best library entry
  PoseMatch runner_up;            ///< best entry of another pose
  HandPlacement placement;
  bool visible = false;           ///< >= min_colors colours seen
  bool at_edge = false;           ///< a glove blob touches the image border
  bool learning = false;          ///< still learning the background (no match this frame)
};

/// The whole per-frame path without events or drawing — shared by the app, `eval glove`
/// and `bench glove`. No allocation per frame once warmed up (except the background model's
/// first frames).
class GloveTracker {
 public:
  GloveTracker(Palette palette, PoseLibrary library, GloveTrackerOptions opt = {});
  ~GloveTracker();
  GloveTracker(GloveTracker&&) noexcept;
  void process(const cv::Mat& bgr, GloveResult& r);
  /// Match + placement of an identifier (the second half of process(); fills r.match,
  /// r.runner_up, r.placement). With re-ranking, match.distance is the re-rank score.
  void match_identifier(const PoseIdentifier& id, GloveResult& r);
  const Palette& palette() const { return palette_; }
  const PoseLibrary& library() const { return library_; }
  const GloveTrackerOptions& options() const { return opt_; }
  /// The box the last frame's colours were classified in (select=glove: around the glove; the
  /// whole frame when no glove region was found) — for pictures and diagnostics.
  cv::Rect searched_box() const { return roi_; }
  /// Re-matches refine_by_layout has run so far, and how many of them were kept (diagnostics).
  int64_t layout_rematches() const { return layout_rematches_; }
  int64_t layout_refinements() const { return layout_refinements_; }
  /// Observations (centroid, area) for the identifier from a blob list.
  static void observations(const std::vector<ColorBlob>& blobs, std::vector<ColorObservation>& obs);

 private:
  struct Background;
  Palette palette_;
  PoseLibrary library_;
  GloveTrackerOptions opt_;
  std::unique_ptr<ColorLut> lut_, small_lut_;
  std::unique_ptr<ColorBlobExtractor> extractor_;
  PoseIndex index_;
  std::vector<ColorObservation> obs_;
  std::vector<ColorBlob> components_;
  std::vector<PoseMatch> top_;
  std::vector<double> rerank_scores_;
  void apply_hysteresis(GloveResult& r);
  const cv::Mat& background_mask() const;
  cv::Mat background_small_, background_mask_;
  int held_entry_ = -1, challenger_run_ = 0, unseen_frames_ = 0;
  std::string challenger_pose_;
  std::vector<double> ring_score_, best_score_, cluster_scratch_;  ///< per-frame scratch of the selection
  std::vector<cv::Point2d> cluster_points_;
  struct RingLabels {
    std::array<std::pair<int, int>, 4> hits{};  ///< (white region label, ring samples), 0 = unused
    int samples = 0;
  };
  std::vector<RingLabels> ring_labels_;
  std::vector<double> region_evidence_;
  std::unique_ptr<GloveMask> glove_mask_;
  /// select=glove: the glove's box and scan mask, its components, the choice per colour.
  void detect_on_glove(const cv::Mat& bgr, std::vector<ColorBlob>& out);
  void select_glove_components(const cv::Mat& bgr, std::vector<ColorBlob>& out);
  /// Re-chooses r.blobs by the placed layout of r.match's entry; re-matches and keeps the
  /// result when its score is lower. Returns true when r changed.
  bool refine_by_layout(GloveResult& r);
  GloveResult trial_;                      ///< refine_by_layout's scratch
  std::vector<cv::Point2d> predicted_;     ///< ... the entry's centroids placed on the image
  std::vector<int> hypotheses_, order_;    ///< ... entries tried; the shortlist by re-rank score
  int64_t layout_rematches_ = 0, layout_refinements_ = 0;
  /// The white region (glove mask label) with the most distinct colours beside it at 1/4
  /// resolution, 0 when none has min_colors.
  int find_glove_region();
  cv::Mat small_classes_, candidates_;  ///< 1/4 resolution: classes; blocks worth a full-resolution look
  cv::Rect roi_;
  cv::Mat roi_mask_storage_;  ///< frame-size buffer; the scan mask is its view over the glove box
  std::vector<ColorBlob> previous_;  ///< last frame's blob per colour
  std::vector<double> compact_reach_;  ///< per colour, see GloveTrackerOptions::compact_reach_quantile
  /// Per colour: some library entry shows it. A colour no entry shows cannot tell poses apart,
  /// so the "glove" selection neither looks for it nor counts it as glove evidence.
  std::vector<uint8_t> library_color_;
  /// The box the "glove" selection classifies (aligned to the glove mask's factor).
  cv::Rect glove_roi(cv::Size frame);
  /// The background model's mask at its own (reduced) resolution, or null when there is none.
  const cv::Mat* background_mask_small() const;
  std::unique_ptr<Background> background_;
  int64_t frames_ = 0;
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

/// Per colour: the `quantile` over the library's entries of the colour's centroid distance to
/// the entry's median centroid (per-axis median of its colours), divided by the entry's median
/// such distance — how far out of the patch cluster a colour lies in the hand's own layouts
/// (the wrist band of a fist lies several median distances from the fingertips). At least 2;
/// 2 for a colour seen in fewer than 20 entries.
std::vector<double> compact_reach_for(const PoseLibrary& library, double quantile);

/// Builds the tracker from app config keys (palette, library, min_area, min_colors,
/// background_frames). Throws InputError for bad files / colour mismatches.
GloveTracker make_glove_tracker(const Config& c);

/// Draws the annotated picture: centroids + colour names, hand centre, pose, and a small
/// picture of the matched library entry's centroid layout.
void draw_glove_annotation(const cv::Mat& bgr, const GloveResult& r, const GloveTracker& t, cv::Mat& out);

// ----------------------------------------------------------------------------- library capture

/// The identifier of what a source shows, averaged over `frames` frames (seed §3.4: "the
/// developer ... holds her hand in front of the camera, and presses the capture button"):
/// per pair the circular mean of the angles seen in at least half of the frames; per colour
/// the mean centroid. Hand centre and scale come from the frames' simulator truth when they
/// carry it, otherwise the centroid mean and 1. Throws InputError when the glove (>= 2
/// colours) is never seen, SourceError when the source fails.
/// `truth_centroids`: take the per-colour centroids and pixel counts from the frames'
/// simulator truth (the rendered patches, i.e. a perfect capture on a plain backdrop)
/// instead of the colour blobs; frames without truth fall back to the blobs.
PoseLibraryEntry capture_library_entry(const Palette& palette, Source& source, const std::string& pose,
                                       cv::Vec3d rotation, int frames, int min_area = 50,
                                       bool truth_centroids = false);

struct SimLibraryOptions {
  std::vector<std::string> poses;      ///< empty = the sim:glove stream's poses (glove_default_poses)
  std::vector<cv::Vec3d> rotations;    ///< empty = sim glove_rotation_set()
  uint64_t seed = 1000;                ///< render seed (the eval stream uses others)
  int frames_per_entry = 3;
  int samples = 1;                     ///< separate renders (seed -> subject, place) per pose x rotation
  bool truth_centroids = true;         ///< see capture_library_entry
  std::string extra_options;           ///< appended to each sim:glove string ("k=v&k=v")
  bool progress = false;
};
/// Renders every pose x rotation with sim:glove and captures one entry each.
PoseLibrary build_sim_library(const Palette& palette, const SimLibraryOptions& opt);

/// The sim:glove source string for one library entry.
std::string sim_glove_entry_source(const std::string& pose, cv::Vec3d rotation, uint64_t seed, int frames,
                                   const std::string& extra_options);

}  // namespace handsight
