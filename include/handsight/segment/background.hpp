#pragma once
// Background model + motion gating for the glove (seed 000 §3.2.1: "a user with a brightly
// coloured shirt or a vibrant mural should ideally not impact the performance").
//
// Learning (the first learn_frames frames): the frame is classified with the colour LUT and,
// per cell of cell x cell pixels and per glove colour, the model counts the frames in which that
// colour covers at least clutter_fraction of the cell while the cell is static (no frame-to-frame
// change). A cell where some colour was present and static in >= static_ratio of the learning
// frames is static glove-coloured clutter; the clutter set is grown by one cell (edges). The
// model also keeps each cell's mean colour (its learned appearance).
//
// Running: a clutter cell is
//   * suppressed (mask 0) while it looks like the learned background (mean |BGR difference|
//     <= change_threshold) and did not move recently (frame-to-frame difference <=
//     motion_threshold for motion_hold frames);
//   * otherwise - the glove moves over it or rests in front of it, however long - open exactly
//     at the pixels that differ from the learned per-pixel background by > pixel_threshold, so
//     the glove counts while the clutter still visible around it stays out (opening whole cells
//     would let clutter fragments next to the glove join its patch). A patch of the clutter's own
//     colour over that clutter is indistinguishable from it and stays suppressed.
// Cells that look like the background and are still slowly follow it (adapt_rate), so gradual
// lighting drift does not reopen the clutter. Non-clutter cells are open.
//
// Late learning (late_frames > 0): what the hand covered while the model learned, and a
// backdrop whose look changed since, are learned later. A cell outside the caller's keep-out box
// (where the glove is) whose mean colour stays within 3 x change_threshold (summed over the
// channels) of its colour when the count began, for late_frames frames in a row:
//   * not clutter and of a glove colour: becomes clutter with its 8 neighbours, their current
//     pixels their learned appearance (an object the hand hid during learning);
//   * clutter that looks other than learned: its current pixels become its learned appearance
//     (the light or the camera's white balance moved beyond change_threshold, which the slow
//     adapt_rate, running only on unchanged cells, can never catch up with).
// Per frame after learning: one INTER_AREA resize to the cell grid and work per cell; the mask
// is only repainted where a cell's state changed. No allocation per frame once learning is over.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/segment/palette.hpp"

namespace handsight {

struct BackgroundConfig {
  int learn_frames = 30;           ///< frames learned at start
  int cell = 8;                    ///< cell size in pixels
  double clutter_fraction = 0.03;  ///< share of a cell's pixels of one colour that makes it "coloured"
  double static_ratio = 0.8;       ///< share of learning frames a cell must be coloured and static
  double change_threshold = 14;    ///< mean |BGR - learned| (0..255) above which the cell is "covered"
  double motion_threshold = 6;     ///< mean |BGR - previous frame| above which the cell "moved"
  int motion_hold = 15;            ///< frames a cell counts as moving after it moved
  double pixel_threshold = 40;     ///< max |BGR - learned pixel| that still counts as background
  double adapt_rate = 0.02;        ///< learned appearance follows unchanged, still cells at this rate
  int late_frames = 0;             ///< still, coloured frames in a row that make a cell clutter later (0 = off)
  /// Throws InputError naming the bad field.
  void validate() const;
};

class BackgroundModel {
 public:
  BackgroundModel(const ColorLut& lut, BackgroundConfig cfg = {});
  /// Feeds one frame (8-bit BGR, constant size; a new size restarts learning). `keep_out`
  /// (pixels of this frame) is where the glove may be: no late clutter is learned there.
  void update(const cv::Mat& bgr, const cv::Rect& keep_out = {});
  bool learning() const { return frames_ < cfg_.learn_frames; }
  int frames_seen() const { return frames_; }
  /// CV_8U, frame size: 0 = suppressed static clutter, 255 = open. All open while learning.
  const cv::Mat& mask() const { return mask_; }
  /// CV_8U cell grid: 1 = static glove-coloured clutter (valid after learning).
  const cv::Mat& clutter_cells() const { return clutter_; }
  /// CV_8U cell grid: kOpen / kSuppressed / kPerPixel (valid after learning).
  const cv::Mat& cell_states() const { return suppressed_; }
  static constexpr uint8_t kOpen = 0, kSuppressed = 1, kPerPixel = 2;
  /// Number of clutter cells / cells currently suppressed / cells masked pixel by pixel.
  int clutter_count() const { return clutter_count_; }
  int suppressed_count() const { return suppressed_count_; }
  int per_pixel_count() const { return per_pixel_count_; }
  const BackgroundConfig& config() const { return cfg_; }
  void reset();

 private:
  void start(const cv::Size& frame_size);
  void learn(const cv::Mat& bgr);
  void finish_learning();
  void paint_cell(int cx, int cy, uint8_t state, const cv::Mat& bgr);
  /// Late clutter: cell (cx, cy) and its still neighbours outside `keep_out` (cells) become
  /// clutter, their current pixels the learned ones.
  void learn_late(int cx, int cy, const cv::Mat& bgr, const cv::Rect& keep_out);
  /// The cell's current pixels become its learned appearance.
  void relearn_cell(int cx, int cy, const cv::Mat& bgr);
  cv::Rect cell_rect(int cx, int cy) const;

  const ColorLut* lut_;
  BackgroundConfig cfg_;
  cv::Size frame_size_, grid_;
  int frames_ = 0;
  cv::Mat small_, prev_small_;    // CV_8UC3 cell means of this / the previous frame
  cv::Mat learned_;               // CV_32FC3 learned appearance per cell
  cv::Mat learned_pixels_;        // CV_32FC3 learned appearance per pixel
  cv::Mat classes_;               // CV_8U class image (learning only)
  std::vector<uint16_t> counts_;  // [cell * colours + colour] frames coloured and static
  std::vector<int> hold_;         // motion hold per cell
  std::vector<int> late_;         // late learning: frames in a row a cell held its look away from the glove
  cv::Mat late_ref_;              // CV_8UC3 the cell's look when that count began
  cv::Mat clutter_, suppressed_, mask_;
  int clutter_count_ = 0, suppressed_count_ = 0, per_pixel_count_ = 0;
  int moved_limit_ = 0;      ///< a cell moved <=> its summed |BGR - previous| > this
  float changed_limit_ = 0;  ///< a cell is covered <=> its summed |BGR - learned| > this
};

}  // namespace handsight
