#include "handsight/geometry/board_views.hpp"
#include "handsight/core/filestorage_guard.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/progress.hpp"

namespace fs = std::filesystem;

namespace handsight::geometry {

namespace {
bool is_image(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff" || e == ".ppm" ||
         e == ".pgm" || e == ".webp";
}
}  // namespace

std::vector<fs::path> list_images(const std::string& spec, const std::string& what) {
  std::vector<fs::path> out;
  const fs::path p(spec);
  const std::string name = p.filename().string();
  if (name.find_first_of("*?[") != std::string::npos) {
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    require_dir(dir, what);
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && fnmatch(name.c_str(), e.path().filename().c_str(), 0) == 0) out.push_back(e.path());
  } else {
    require_dir(p, what);
    for (const auto& e : fs::directory_iterator(p))
      if (e.is_regular_file() && is_image(e.path())) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw InputError(what + " '" + spec + "': no images found");
  return out;
}

std::vector<fs::path> read_image_list(const std::string& path) {
  const cv::FileStorage f = open_filestorage_file(path, "image list", FileStorageRoot::Any);
  cv::FileNode n = f.getFirstTopLevelNode();
  if (n.type() != cv::FileNode::SEQ)
    throw InputError("image list '" + path + "': the first node must be a list of file names");
  std::vector<fs::path> out;
  const fs::path dir = fs::path(path).parent_path();
  for (const auto& item : n) {
    if (!item.isString()) throw InputError("image list '" + path + "': entries must be file names");
    fs::path p(static_cast<std::string>(item));
    out.push_back(p.is_absolute() ? p : dir / p);
  }
  if (out.empty()) throw InputError("image list '" + path + "': empty");
  return out;
}

LoadedViews load_board_views(const std::vector<fs::path>& files, const BoardSpec& board, const DetectOptions& detect,
                             const std::string& label, bool progress, bool annotate) {
  LoadedViews out;
  Progress bar(label, static_cast<int64_t>(files.size()), progress);
  for (const auto& f : files) {
    require_file(f, "image");
    cv::Mat img = cv::imread(f.string(), cv::IMREAD_COLOR);
    if (img.empty()) throw InputError("image '" + f.string() + "': cannot be decoded (not an image, or corrupt)");
    if (out.size.empty())
      out.size = img.size();
    else if (img.size() != out.size)
      throw InputError("image '" + f.string() + "': " + std::to_string(img.cols) + "x" + std::to_string(img.rows) +
                       " differs from the first image's " + std::to_string(out.size.width) + "x" +
                       std::to_string(out.size.height));
    BoardView v{f.filename().string(), detect_board(img, board, detect)};
    if (annotate) out.annotated.push_back(annotate_board(img, board, v.detection, v.name));
    out.views.push_back(std::move(v));
    bar.tick();
  }
  bar.finish();
  return out;
}

namespace {

constexpr int kGridW = 8, kGridH = 6;

std::set<int> covered_cells(const std::vector<cv::Point2f>& corners, cv::Size image) {
  std::vector<cv::Point2f> hull;
  cv::convexHull(corners, hull);
  std::set<int> cells;
  for (int gy = 0; gy < kGridH; ++gy)
    for (int gx = 0; gx < kGridW; ++gx) {
      const cv::Point2f c((gx + 0.5f) * image.width / kGridW, (gy + 0.5f) * image.height / kGridH);
      if (cv::pointPolygonTest(hull, c, false) >= 0) cells.insert(gy * kGridW + gx);
    }
  return cells;
}

/// Shape signature of the board outline: its four outer corners relative to its centre,
/// normalised by its size (changes with tilt, rotation and scale-free position).
std::vector<cv::Point2f> outline_signature(const std::vector<cv::Point2f>& c, cv::Size inner) {
  const int w = inner.width, h = inner.height;
  std::vector<cv::Point2f> q{c[0], c[w - 1], c[(h - 1) * w + w - 1], c[(h - 1) * w]};
  cv::Point2f m(0, 0);
  for (auto& p : q) m += p;
  m *= 0.25f;
  double size = 0;
  for (auto& p : q) size += cv::norm(p - m);
  for (auto& p : q) p = (p - m) * static_cast<float>(4.0 / size);
  return q;
}

double mean_motion(const std::vector<cv::Point2f>& a, const std::vector<cv::Point2f>& b) {
  if (a.size() != b.size() || a.empty()) return 1e9;
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += cv::norm(a[i] - b[i]);
  return s / static_cast<double>(a.size());
}

}  // namespace

CapturedViews capture_board_views(Source& source, const BoardSpec& board, const DetectOptions& detect,
                                  const CaptureOptions& o, bool progress) {
  CapturedViews out;
  std::set<int> covered;
  std::vector<std::vector<cv::Point2f>> signatures;
  std::vector<cv::Point2f> previous;
  int steady = 0;
  Progress bar("capturing views", o.views, progress);
  Frame f;
  while (static_cast<int>(out.left.size()) < o.views && out.frames_read < o.max_frames && source.read(f)) {
    ++out.frames_read;
    if (f.color.empty()) continue;
    const bool stereo = f.kind == FrameKind::Stereo;
    if (out.size.empty()) out.size = f.color.size();
    BoardDetection dl = detect_board(f.color, board, detect);
    if (!dl.found) {
      previous.clear();
      steady = 0;
      continue;
    }
    const double motion = mean_motion(dl.corners, previous);
    previous = dl.corners;
    steady = motion <= o.steady_px ? steady + 1 : 0;
    if (steady < o.steady_frames) continue;
    // New coverage, or a pose unlike every kept one.
    const std::set<int> cells = covered_cells(dl.corners, out.size);
    int fresh = 0;
    for (int c : cells) fresh += covered.count(c) == 0;
    const auto sig = outline_signature(dl.corners, board.inner);
    double nearest = 1e9;
    for (const auto& s : signatures) nearest = std::min(nearest, mean_motion(sig, s));
    if (fresh < o.min_new_cells && nearest < o.min_pose_change) continue;
    BoardDetection dr;
    if (stereo) {
      dr = detect_board(f.right, board, detect);
      if (!dr.found) continue;
    }
    const std::string name = "frame " + std::to_string(f.index);
    out.left.push_back({name, dl});
    out.left_images.push_back(f.color.clone());
    if (stereo) {
      out.right.push_back({name, dr});
      out.right_images.push_back(f.right.clone());
    }
    covered.insert(cells.begin(), cells.end());
    signatures.push_back(sig);
    steady = 0;  // wait for the board to settle again
    bar.tick();
  }
  bar.finish();
  out.coverage = static_cast<double>(covered.size()) / (kGridW * kGridH);
  if (out.left.size() < 3)
    throw SourceError("calibration capture: only " + std::to_string(out.left.size()) + " usable views in " +
                      std::to_string(out.frames_read) +
                      " frames (hold the whole board steady in view, at different places and angles)");
  return out;
}

}  // namespace handsight::geometry
