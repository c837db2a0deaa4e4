#pragma once
// Chessboard calibration targets: the board's geometry, sub-pixel corner detection with a
// reason for every rejected view, and an annotated picture of what was found.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight::geometry {

/// A chessboard with `inner` inner corners (columns x rows, as OpenCV counts them) and
/// squares of `square_mm` millimetres.
struct BoardSpec {
  cv::Size inner{9, 6};
  double square_mm = 25.0;
  /// "9x6" -> {9, 6}; throws InputError for anything else (both at least 2).
  static BoardSpec parse(const std::string& size, double square_mm);
  int corner_count() const { return inner.width * inner.height; }
  /// Corner (i, j) at (i * square, j * square, 0), row-major as OpenCV orders them.
  std::vector<cv::Point3f> object_points() const;
  std::string to_string() const;
};

enum class CornerDetector {
  Classic,      ///< findChessboardCorners + cornerSubPix with a window sized to the board
  SectorBased,  ///< findChessboardCornersSB (ACCURACY), falling back to Classic when it misses
};
CornerDetector parse_detector(const std::string& name);  ///< "classic" | "sb"; throws InputError

struct DetectOptions {
  CornerDetector detector = CornerDetector::Classic;
  /// cornerSubPix half window; 0 = automatic (a third of the smallest corner spacing, 2..7 px).
  int subpix_half_window = 0;
  /// Views whose mean edge width (cv::estimateChessboardSharpness, px) exceeds this are
  /// rejected as blurred. 0 disables the check.
  double max_edge_width_px = 6.0;
};

struct BoardDetection {
  bool found = false;
  std::string reason;                ///< why not found/rejected (empty when accepted)
  std::vector<cv::Point2f> corners;  ///< all corners when found, row-major
  int corners_seen = 0;              ///< corners the detector saw (partial when not found)
  double edge_width_px = 0;          ///< sharpness: mean edge rise width, smaller is sharper
  int subpix_half_window = 0;        ///< the window used
};

/// Detects the board in a BGR or grey image. Never throws for an image without a board
/// (found = false, reason set); throws InputError for an empty image.
BoardDetection detect_board(const cv::Mat& image, const BoardSpec& board, const DetectOptions& options = {});

/// Smallest distance between neighbouring corners (px) of a detected grid.
double min_corner_spacing(const std::vector<cv::Point2f>& corners, cv::Size inner);

/// Draws the detection (coloured corners and grid, or the reason in red) onto a copy of `image`.
cv::Mat annotate_board(const cv::Mat& image, const BoardSpec& board, const BoardDetection& d,
                       const std::string& caption);

}  // namespace handsight::geometry
