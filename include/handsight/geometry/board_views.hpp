#pragma once
// Collecting chessboard views for calibration: from image files (a folder, a glob, or an
// OpenCV image list such as stereo_calib.xml) or live from a source, where a view is taken
// only when the board is steady and adds coverage of the image.
#include <filesystem>
#include <string>
#include <vector>

#include "handsight/core/source.hpp"
#include "handsight/geometry/calibration.hpp"

namespace handsight::geometry {

/// Images named by `spec`: a folder (every image in it, sorted), or a path whose file name
/// holds * or ? (e.g. data/left*.jpg). Throws InputError when nothing matches.
std::vector<std::filesystem::path> list_images(const std::string& spec, const std::string& what);

/// OpenCV image list (<imagelist> of file names, relative to the list's folder), as the
/// stereo_calib sample reads; alternating left/right when `stereo`.
std::vector<std::filesystem::path> read_image_list(const std::string& path);

struct LoadedViews {
  std::vector<BoardView> views;
  std::vector<cv::Mat> annotated;  ///< filled when asked
  cv::Size size;
};

/// Loads and detects every image (progress bar labelled `label`). Throws InputError for an
/// unreadable image or one whose size differs from the first.
LoadedViews load_board_views(const std::vector<std::filesystem::path>& files, const BoardSpec& board,
                             const DetectOptions& detect, const std::string& label, bool progress, bool annotate);

struct CaptureOptions {
  int views = 20;                 ///< views to collect
  int64_t max_frames = 3000;      ///< give up after this many frames
  double steady_px = 1.0;         ///< mean corner motion between consecutive frames, at most
  int steady_frames = 1;          ///< consecutive steady frame pairs before a capture
  int min_new_cells = 4;          ///< coverage grid cells (8x6) the view must add...
  double min_pose_change = 0.15;  ///< ...or a change of board outline shape (relative)
};

struct CapturedViews {
  std::vector<BoardView> left, right;  ///< right empty for a mono source
  std::vector<cv::Mat> left_images, right_images;
  cv::Size size;
  int64_t frames_read = 0;
  double coverage = 0;  ///< share of the 8x6 grid cells covered in the left image
};

/// Reads frames and keeps views where the board is found (in both images for a stereo
/// source), steady, and new. Throws SourceError when the source ends before `min_views`.
CapturedViews capture_board_views(Source& source, const BoardSpec& board, const DetectOptions& detect,
                                  const CaptureOptions& options, bool progress);

}  // namespace handsight::geometry
