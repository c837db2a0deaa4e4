#pragma once
// The glove's pose identifier (seed 000, §3.3.2 and appendix A): for every pair of glove
// colours (i, j), i < j, whose largest components are both present, the angle of the line
// from colour i's centroid to colour j's centroid. Angles are invariant to where the hand
// is in the frame and to its size, which is why the seed uses them.
//
// Conventions (ours, stated once):
//  - angle = atan2(yj - yi, xj - xi) in image coordinates (x right, y DOWN), radians in
//    (-pi, pi] — the seed's text ("colour 1 is at 354 degrees from the x axis") in the
//    units its code publishes and its matcher compares (appendix B uses Math.PI).
//    (The seed's code computes atan2(dx, dy) and its author suspected a swap; the literal
//    version lives in reference/glove_seed_matcher.hpp.)
//  - pairs are numbered pair_index(i, j) = row-major over i < j.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

namespace handsight {

/// The seed's missing-component marker in the text block ("i j -1000"), appendix A.
inline constexpr double kSeedMissingAngle = -1000.0;

/// Per-colour observation: the centroid of the colour's largest component and its area
/// (area 0 = colour not seen at all).
struct ColorObservation {
  cv::Point2d centroid;
  int64_t area = 0;
  cv::Vec3d covariance{0, 0, 0};  ///< the component's pixel covariance [xx, xy, yy], px^2 (0 = unknown)
};

struct PoseIdentifier {
  int num_colors = 0;
  std::vector<cv::Point2d> centroids;  ///< per colour (meaningful where color_present)
  std::vector<int64_t> areas;          ///< per colour, pixels of the largest component
  std::vector<cv::Vec3d> covariances;  ///< per colour, the component's covariance [xx, xy, yy] (0 = unknown)
  std::vector<uint8_t> color_present;  ///< per colour: area >= min_area
  std::vector<double> angles;          ///< per pair (pair_index), radians; NaN when missing
  uint64_t pair_mask = 0;              ///< bit p set <=> pair p present (num pairs <= 64)
  int pairs_present = 0;

  static int pair_count(int n) { return n * (n - 1) / 2; }
  /// i < j required.
  static int pair_index(int i, int j, int n) { return i * n - i * (i + 1) / 2 + (j - i - 1); }
  bool has_pair(int p) const { return (pair_mask >> p) & 1u; }
  int colors_present() const;
};

/// Maximum colours: pairs must fit one 64-bit mask (11 colours = 55 pairs).
inline constexpr int kMaxGloveColors = 11;

/// Builds the identifier from per-colour observations; colours below `min_area` pixels
/// are missing (seed: < 50 px). Reuses `out`'s buffers (no allocation once sized).
/// Throws InputError when there are more than kMaxGloveColors colours.
void compute_identifier(const std::vector<ColorObservation>& colors, int64_t min_area, PoseIdentifier& out);

/// The seed's published text block for one frame (appendix A's output string): one line
/// "i j angle" per pair i < j of colours seen in the frame, angle in radians (6 decimals),
/// or "i j -1000" when either colour is below min_area; colours never seen are left out,
/// as the seed does. Followed by one empty line, the block terminator (the seed's stream
/// had none — its reader re-read the whole map per frame — a socket reader needs one).
/// Lines carry no '\n'. Appends to `lines`.
void identifier_text_lines(const PoseIdentifier& id, std::vector<std::string>& lines);

/// Parses one block (lines as produced above, terminator optional) back into
/// pair -> angle (NaN for "-1000"). Throws InputError on a malformed line.
PoseIdentifier parse_identifier_text(const std::vector<std::string>& lines, int num_colors);

/// d = wrap(a - b) into (-pi, pi]: angles compared on the circle.
double angle_difference(double a, double b);

}  // namespace handsight
