#pragma once
// Glove colour blobs in ONE pass over the frame (seed 000 §3.3.1 and its proposed improvement:
// "each connected component ... appended to the list of the lower number ... remove the need for
// the second pass"). Each row is classified through the ColorLut and cut into runs of equal
// non-zero class while it is read; a run is joined (union-find) to the runs of the same class that
// overlap it in the row above (4-connectivity: the seed checks only the top and left neighbours);
// area and first moments (sum x, sum y) and the bounding box are accumulated per run and merged
// at the root, so centroids need no second pass. The largest component per colour is the blob of
// that colour; fewer than min_area pixels = missing (the seed's "count < 50").
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/segment/palette.hpp"

namespace handsight {

struct ColorBlob {
  int color = -1;        ///< palette index
  int64_t area = 0;      ///< pixels; 0 => missing
  cv::Point2d centroid;  ///< mean pixel position (pixel centres at integer coordinates, as OpenCV)
  cv::Rect bbox;
  bool touches_edge = false;  ///< the blob reaches the first/last row or column
  /// The pixels' covariance about the centroid [xx, xy, yy], px^2 (second central moments /
  /// area, as cv::moments' mu20, mu11, mu02 over m00): the blob's shape.
  cv::Vec3d covariance{0, 0, 0};
};

/// Per-channel byte tables (B, G, R) a pixel is read through before the colour LUT, e.g. a
/// white balance's gains: the LUT sees (t[0][b], t[1][g], t[2][r]).
using ChannelTables = std::array<std::array<uint8_t, 256>, 3>;

struct ColorBlobsConfig {
  int min_area = 50; /* seed: < 50 px = missing */
};

/// One pass over the frame: LUT classification + run-based labelling (union-find) + moments on the fly.
class ColorBlobExtractor {
 public:
  ColorBlobExtractor(const ColorLut& lut, ColorBlobsConfig cfg = {});
  /// largest[i] = largest component of colour i (area 0 => missing). No allocation per frame after the first.
  /// `mask` (optional, CV_8U, frame size): pixels where mask == 0 count as "no glove colour".
  void process(const cv::Mat& bgr, std::vector<ColorBlob>& largest, const cv::Mat& mask = cv::Mat());
  /// Every component of the frame inside `roi` in one pass (LUT + labelling as process()), in
  /// frame coordinates (touches_edge: the frame's border). `roi_mask` (optional, CV_8U, roi
  /// size): 0 = "no glove colour". Components are in raster order of their first pixel.
  /// `tables` (optional): each pixel is read through them (no corrected copy of the box is made).
  void components(const cv::Mat& bgr, const cv::Rect& roi, const cv::Mat& roi_mask, std::vector<ColorBlob>& out,
                  const ChannelTables* tables = nullptr);
  /// All components (for tests against cv::connectedComponentsWithStats).
  /// class_image: CV_8U, 0 = background, k > 0 = colour k - 1. components are in raster order of
  /// their first pixel; labels (optional) gets CV_32S with 0 = background, i + 1 = components[i].
  void label_all(const cv::Mat& class_image, std::vector<ColorBlob>& components, cv::Mat* labels = nullptr);

  const ColorBlobsConfig& config() const { return cfg_; }
  void set_config(const ColorBlobsConfig& c) { cfg_ = c; }
  /// Runs and provisional labels of the last frame (diagnostics / bench).
  size_t last_run_count() const { return run_count_; }
  size_t last_label_count() const { return comps_.size(); }

 private:
  struct Run {
    int x0, x1;  // inclusive
    int label;
    int cls;
  };
  struct Comp {
    int64_t area, sum_x, sum_y, sum_xx, sum_xy, sum_yy;
    int min_x, max_x, min_y, max_y;
    int parent;
    int cls;
  };
  void scan(const cv::Mat& bgr, const cv::Mat& mask, const ChannelTables* tables = nullptr);  // classify + label
  void add_run_row(int y, std::vector<Run>* all_runs);
  int find(int a);
  void unite(int a, int b);
  ColorBlob blob_of(const Comp& c, int width, int height) const;

  const ColorLut* lut_;
  ColorBlobsConfig cfg_;
  std::vector<Run> prev_, cur_, all_runs_;
  std::vector<Comp> comps_;
  size_t run_count_ = 0;
};

}  // namespace handsight
