#pragma once
// The glove's pose library and matcher (seed 000 §3.3.3, appendix B, §3.1).
//
// Distance (the seed's rule, appendix B, with angles compared on the circle):
//   for the library entry L and the current identifier Q, over pairs i < j,
//     S_L = sum over pairs in L of  d^2   (d = wrap(L - Q) to (-pi, pi]; pi if Q lacks it)
//     S_Q = sum over pairs in Q of  d^2   (pi if L lacks it)
//     D   = S_L / |L| + S_Q / |Q|
//   (a side with no pairs at all contributes pi^2, the maximum, instead of 0/0).
// The seed subtracts raw angles; we wrap, so 179 deg and -179 deg differ by 2 deg.
//
// Placement (seed §3.1 "2-D projection constraints", plus the seed's future-work
// orientation): the matched entry's stored centroids are mapped onto the observed ones by
// the least-squares similarity transform (scale, in-plane rotation, translation) over the
// colours both have; the entry's stored hand centre mapped the same way is the hand centre.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "handsight/recognise/pose_identifier.hpp"

namespace handsight {

struct PoseLibraryEntry {
  std::string pose;                    ///< pose (solid model) name
  cv::Vec3d rotation{0, 0, 0};         ///< rx, ry, rz of the model, degrees
  std::vector<double> angles;          ///< per pair (PoseIdentifier::pair_index), NaN = missing
  uint64_t pair_mask = 0;              ///< derived from angles
  std::vector<cv::Point2d> centroids;  ///< per colour, in the capture image
  std::vector<uint8_t> color_present;  ///< per colour
  /// Per colour: pixels of the patch at capture (mean over the frames; 0 where absent).
  /// Empty = not recorded (older library files): the area term of the re-rank is skipped.
  std::vector<double> areas;
  /// Per colour: the patch's pixel covariance [xx, xy, yy] at capture, px^2 (its shape; mean
  /// over the frames; 0 where absent). Empty = not recorded: the shape term is skipped.
  std::vector<cv::Vec3d> covariances;
  cv::Point2d center{0, 0};  ///< hand centre in the capture image
  double scale = 1.0;        ///< hand scale at capture (1 when unknown)
  int samples = 1;           ///< frames averaged into this entry

  int pairs_present() const;
  /// Recomputes pair_mask from angles.
  void update_mask();
  /// An entry from a live identifier (centre: given, e.g. sim truth, else the centroid mean).
  static PoseLibraryEntry from_identifier(const PoseIdentifier& id, const std::string& pose, cv::Vec3d rotation,
                                          const cv::Point2d* center = nullptr, double scale = 1.0);
};

class PoseLibrary {
 public:
  std::vector<std::string> color_names;  ///< the palette order the angles refer to
  std::string made_by;                   ///< the command that made the file (saved as `made_by`; empty = unknown)
  std::vector<PoseLibraryEntry> entries;

  int num_colors() const { return static_cast<int>(color_names.size()); }
  int num_pairs() const { return PoseIdentifier::pair_count(num_colors()); }
  /// Throws InputError when the entry's sizes do not fit the colour list.
  void add(PoseLibraryEntry e);
  /// Appends `other`'s entries; throws InputError when the colour lists differ.
  void merge(const PoseLibrary& other);
  /// YAML (.yaml/.yml) or JSON (.json), chosen by extension; atomic write.
  void save(const std::string& path) const;
  /// Throws InputError naming the file and the reason (missing, malformed, wrong angle count...).
  static PoseLibrary load(const std::string& path);
  /// Entries per pose name (for `library show`).
  std::vector<std::pair<std::string, int>> pose_counts() const;
};

struct PoseMatch {
  int entry = -1;  ///< -1: empty library / nothing to match
  double distance = std::numeric_limits<double>::infinity();
  bool valid() const { return entry >= 0; }
};

/// The distance above, in double precision, directly from the definition.
double symmetric_distance(const PoseIdentifier& q, const PoseLibraryEntry& e);
/// Exact linear scan over every entry (tests and the oracle for PoseIndex).
PoseMatch match_brute_force(const PoseLibrary& lib, const PoseIdentifier& q);

/// The fast matcher: pair-major float arrays (missing = NaN, so one SIMD max() turns a
/// missing term into 0), blocks of entries kept in L1, AVX2 when the CPU has it.
/// Same rule as symmetric_distance; returns the same best entry (float rounding aside).
class PoseIndex {
 public:
  void build(const PoseLibrary& lib);
  PoseMatch match(const PoseIdentifier& q) const;
  /// The best entry and the best entry of a different pose (for a margin / confidence).
  PoseMatch match(const PoseIdentifier& q, PoseMatch* runner_up_other_pose) const;
  /// The k best entries, best first (any k; k >= size() = every entry, sorted). `out` is reused.
  /// `ignore`: pairs left out on BOTH sides (e.g. every pair of one colour believed to be
  /// clutter): they count neither as compared nor as missing.
  void match_k(const PoseIdentifier& q, int k, std::vector<PoseMatch>& out, uint64_t ignore = 0) const;
  /// Leave-one-colour-out (one patch lost in same-coloured background or replaced by
  /// clutter): per entry
  ///   D* = min( D, min over the colours c present in q of D_{-c} + penalty )
  /// where D_{-c} is the distance with every pair of colour c ignored on both sides (as
  /// match_k's `ignore`); the k best by D*, best first. penalty < 0: plain D (= match_k).
  void match_k_leave_one_out(const PoseIdentifier& q, int k, double penalty, std::vector<PoseMatch>& out) const;
  size_t size() const { return n_; }
  int num_pairs() const { return pairs_; }
  /// Entry -> a small integer per distinct pose name (equal ids <=> equal names).
  int pose_id(int entry) const { return pose_id_[entry]; }

 private:
  /// Fills the per-entry distances (dist_) and returns a pointer to them.
  const float* distances(const PoseIdentifier& q, uint64_t ignore = 0) const;
  size_t n_ = 0, stride_ = 0;
  int pairs_ = 0;
  std::vector<float> angles_;        ///< [pair][stride_], NaN = missing
  std::vector<uint64_t> masks_;      ///< per entry
  std::vector<float> counts_;        ///< per entry: pairs present
  std::vector<int> pose_id_;         ///< per entry: index into distinct pose names
  mutable std::vector<float> dist_;  ///< scratch, one per entry
  mutable std::vector<float> best_;  ///< scratch: leave-one-out minimum per entry
  /// match_k_leave_one_out's D* into best_ in one pass over the pairs (colour_sets_ holds and
  /// the query's pairs are every pair of its colours `qset`).
  void leave_one_out_one_pass(const PoseIdentifier& q, uint32_t qset, float penalty) const;
  int colours_ = 0;
  std::vector<std::pair<int, int>> pair_colours_;  ///< pair index -> its two colours
  std::vector<uint32_t> sets_;                     ///< per entry: the colours its pairs name
  std::vector<float> sizes_;                       ///< per entry: |sets_|
  bool colour_sets_ = false;                       ///< every entry's pairs are all the pairs of its colour set
  mutable std::vector<float> sums_;                ///< scratch: per-colour partial sums of one block
  mutable std::vector<float> common_;              ///< scratch: |entry ∩ query| per entry of one block
  mutable std::vector<float> kth_;                 ///< scratch: select_k's copy of the distances
  /// The k smallest of d[0..n_), best first, into out.
  void select_k(const float* d, int k, std::vector<PoseMatch>& out) const;
  bool avx2_ = false;
};

struct HandPlacement {
  bool valid = false;
  cv::Point2d center;    ///< hand centre in the image
  double scale = 1.0;    ///< observed size / entry size (times the entry's stored scale)
  double angle_deg = 0;  ///< in-plane rotation of the hand relative to the entry, degrees
  int colors_used = 0;
  double rms_px = 0;  ///< residual of the centroid fit
  /// The fit itself, entry capture image -> this image: [a -b; b a] p + t.
  double a = 1, b = 0;
  cv::Point2d t{0, 0};
  /// Where a point of the entry's capture image (e.g. one of its centroids) lies in this image.
  cv::Point2d map(const cv::Point2d& p) const { return {a * p.x - b * p.y + t.x, b * p.x + a * p.y + t.y}; }
};

/// How well the entry's centroid layout maps onto the observed one by a similarity transform
/// (translation, scale, in-plane rotation; least squares, Procrustes) over the common colours.
/// With s, d the centred entry / observed centroids as complex numbers,
///   residual = 1 - |sum conj(s) d|^2 / (sum |s|^2 * sum |d|^2)   in [0, 1]
/// = the fit's mean squared residual over the observed spread: 0 = the same layout up to a
/// similarity, 1 = unrelated; invariant to scale, rotation and translation of either side.
/// Fewer than 3 common colours: residual 1. `skip_color` is left out on both sides (-1 = none).
/// No allocation.
struct LayoutScore {
  double residual = 1.0;
  int common = 0;   ///< colours on both sides (without skip_color)
  int missing = 0;  ///< colours on exactly one side (without skip_color)
  /// The fit's in-plane rotation entry -> observed as a unit complex number (cos, sin);
  /// (1, 0) when there is no fit.
  double rotation_cos = 1, rotation_sin = 0;
};
LayoutScore layout_residual(const PoseLibraryEntry& e, const PoseIdentifier& q, int skip_color = -1);
/// min over the common colours c of layout_residual(e, q, c).residual (1 when fewer than 4
/// colours are common): the same fits from raw moments in one pass, not two passes per colour
/// (equal to rounding).
double layout_residual_best_drop(const PoseLibraryEntry& e, const PoseIdentifier& q);

/// How differently the patches' visible areas are proportioned (a folded finger shows less of
/// its tip patch, a turned hand less of its palm), invariant to the overall scale: over the
/// colours present on both sides whose entry area is known and > 0,
///   l_c = ln(area_q,c / area_e,c),   spread = (1/k) sum (l_c - mean l)^2
/// (the variance of the log area ratios; 0 = the same proportions). 0 when fewer than 2 such
/// colours or the entry has no areas (older library files). No allocation.
double area_log_spread(const PoseLibraryEntry& e, const PoseIdentifier& q);

/// How differently the patches are shaped (a palm turned 35 degrees shows its disc as an
/// ellipse 0.82 as wide; the centroids barely move): per colour, the covariance's ellipticity
///   eps = ((xx - yy) + 2i xy) / (xx + yy)
/// (0 for a disc, modulus -> 1 for a line, argument twice the long axis's angle; invariant to
/// scale), which an in-plane rotation by phi turns by 2 phi. Over the colours present on both
/// sides whose covariances are known (trace > 0),
///   distance = (1/k) sum |eps_q,c - e^{2 i phi} eps_e,c|^2      in [0, 4]
/// with (cos phi, sin phi) the layout fit's rotation (LayoutScore). 0 when no such colour or
/// the entry has no covariances (older library files). No allocation.
double shape_distance(const PoseLibraryEntry& e, const PoseIdentifier& q, double rotation_cos, double rotation_sin);

/// What the area and shape terms read per colour, worked out once per entry or per query
/// (the re-rank compares one query with a hundred entries: no logarithm or division per pair).
struct PatchTerms {
  std::vector<double> log_area;        ///< ln(pixels); NaN where absent or unknown
  std::vector<cv::Vec2d> ellipticity;  ///< eps (shape_distance); NaN where absent or unknown
};
/// `out` is reused (no allocation once sized).
void patch_terms(const PoseLibraryEntry& e, PatchTerms& out);
void patch_terms(const PoseIdentifier& q, PatchTerms& out);
/// shape_distance from the precomputed terms (the same value).
double shape_distance(const PatchTerms& e, const PatchTerms& q, double rotation_cos, double rotation_sin);

/// The log area ratios' mean and variance (the spread above) over the same colours; count < 2
/// when they say nothing (spread and mean 0).
struct AreaLogStats {
  double mean = 0, spread = 0;
  int count = 0;
};
AreaLogStats area_log_stats(const PoseLibraryEntry& e, const PoseIdentifier& q);
/// The same from the precomputed terms (l_c = ln area_q,c - ln area_e,c: equal to rounding).
AreaLogStats area_log_stats(const PatchTerms& e, const PatchTerms& q);

/// Least-squares similarity transform entry -> observed over the common colours (>= 2;
/// with 1 common colour a translation only). Colours whose residual is far above the
/// others (a centroid pulled by clutter) are dropped once and the fit repeated when
/// `robust` and at least 4 colours remain.
HandPlacement place_hand(const PoseLibraryEntry& e, const PoseIdentifier& q, bool robust = true);

}  // namespace handsight
