#pragma once
// The coloured glove of seed 000 (§3.5: a white glove whose coloured regions mark the joints;
// the tracker keeps the largest connected component per colour). One patch per palette colour,
// each on a distinct part, so "largest component of colour i" identifies part i.
#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight::sim {

struct GloveColor {
  std::string name;
  cv::Vec3b bgr;
};

/// 8 well-separated hues (red, green, blue, yellow, magenta, cyan, orange, purple).
const std::vector<GloveColor>& default_glove_palette();

/// Where palette colour i is painted (i = 0..9): thumb_tip, index_tip, middle_tip, ring_tip,
/// little_tip (the distal phalanges), palm (centre of the palm side), back (back of the hand),
/// wrist (a band round the wrist), index_pip (a band round the index PIP joint), thumb_mcp
/// (a band round the thumb MCP joint). A palette of n colours uses the first n sites.
const std::vector<std::string>& glove_patch_sites();
inline constexpr int kMinGloveColors = 6;
inline constexpr int kMaxGloveColors = 10;

/// Reads a palette from OpenCV FileStorage YAML/JSON:
///   glove_palette: [ { name: red, bgr: [40, 40, 220] }, ... ]   (6..10 entries)
/// Throws InputError naming the file and the problem.
std::vector<GloveColor> read_glove_palette(const std::string& path);
/// Throws InputError unless the palette has 6..10 colours with distinct names.
void validate_glove_palette(const std::vector<GloveColor>& p, const std::string& what);

/// The built-in set of exactly 5 hand rotations (rx, ry, rz degrees about the palm centre)
/// used by `sim:glove?rotations=default`: frontal, turned +-35 deg about y, tilted 30 deg
/// about x, rolled 30 deg in the image plane.
const std::vector<cv::Vec3d>& glove_rotation_set();
/// "rx,ry,rz" in degrees -> rotation; throws InputError naming `what` if malformed or any
/// angle is outside [-180, 180].
cv::Vec3d parse_rotation(const std::string& text, const std::string& what);

/// The 20 presets sim:glove cycles through by default (hand_pose_names() has more).
const std::vector<std::string>& glove_default_poses();

}  // namespace handsight::sim
