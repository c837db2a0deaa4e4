#pragma once
// Backgrounds for the simulator: real photographs from the opencv-doc package
// (/usr/share/doc/opencv-doc/examples/data) plus drawn clutter: objects in glove-like
// colours, white paper, wood panels and skin-coloured distractors.
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight::sim {

/// Folder of the opencv-doc example images.
std::string photo_folder();
/// Photos suitable for the glove scene (busy, colourful) and the skin scene (indoor, wood,
/// skin-like tones).
const std::vector<std::string>& glove_background_photos();
const std::vector<std::string>& skin_background_photos();
/// Loads photo `name` from photo_folder(); throws SourceError naming the file if missing.
cv::Mat load_photo(const std::string& name);

/// A backdrop of `size` from `photo`: a random crop (scale 0.6-1.0 of the photo, maybe
/// mirrored), resized with INTER_AREA.
cv::Mat photo_backdrop(const cv::Mat& photo, cv::Size size, std::mt19937_64& rng);

/// Adds `count` solid shaded objects (ellipses, boxes, polygons, stripes) in colours near
/// `colours` (hue, saturation and value perturbed), size 1..6 % of the image width.
/// Centres are drawn on `grid` (whole cells, default: the canvas's pixels) and scaled to the
/// canvas, so a scene that passes the same grid at every resolution draws the same layout.
void add_colour_clutter(cv::Mat& canvas, const std::vector<cv::Vec3b>& colours, int count, std::mt19937_64& rng,
                        cv::Size grid = {});
/// A wood-grain panel (procedural rings) filling `where`.
void draw_wood(cv::Mat& canvas, cv::Rect where, std::mt19937_64& rng);
/// Skin-coloured distractors: shaded ellipses and a face-like oval, in tones near skin_tones().
void add_skin_clutter(cv::Mat& canvas, int count, std::mt19937_64& rng);

}  // namespace handsight::sim
