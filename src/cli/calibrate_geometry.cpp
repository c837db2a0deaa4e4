// handsight calibrate camera / handsight calibrate stereo — chessboard calibration of one
// camera or a stereo rig, from image files or live from a source (see docs/geometry.md).
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/geometry/board_views.hpp"
#include "handsight/geometry/calibration.hpp"
#include "handsight/io/sources.hpp"

namespace fs = std::filesystem;

namespace handsight::cli {

namespace {

using namespace handsight::geometry;

struct CommonArgs {
  std::string board = "9x6";
  double square = 25;
  std::string detector = "classic";
  int subpix = 0;
  double max_edge_width = 6.0;
  std::string source;
  int views = 20;
  std::string out;
  std::string annotate;
  std::string json;
  bool quiet = false;
};

void add_common(CLI::App* c, CommonArgs& a, const std::string& default_out) {
  a.out = default_out;
  c->add_option("--board", a.board, "inner corners COLSxROWS")->capture_default_str();
  c->add_option("--square", a.square, "square size in millimetres")->capture_default_str();
  c->add_option("--detector", a.detector, "corner detector: classic (findChessboardCorners + cornerSubPix) or sb")
      ->capture_default_str();
  c->add_option("--subpix", a.subpix, "cornerSubPix half window in px (0 = sized to the board)")->capture_default_str();
  c->add_option("--max-edge-width", a.max_edge_width, "reject views whose edges are wider (px; blur), 0 = off")
      ->capture_default_str();
  c->add_option("--views", a.views, "live sources: views to capture")->capture_default_str();
  c->add_option("--out,-o", a.out, "calibration file to write (OpenCV FileStorage YAML)")->capture_default_str();
  c->add_option("--annotate", a.annotate, "folder for annotated corner pictures (and a rectified pair)");
  c->add_option("--json", a.json, "write the report here as JSON");
  c->add_flag("--quiet,-q", a.quiet, "no progress bar");
}

DetectOptions detect_options(const CommonArgs& a) {
  DetectOptions d;
  d.detector = parse_detector(a.detector);
  d.subpix_half_window = a.subpix;
  d.max_edge_width_px = a.max_edge_width;
  return d;
}

void write_png(const fs::path& p, const cv::Mat& m) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", m, png)) throw Error("cannot encode '" + p.string() + "'");
  write_file_atomic(p, std::string(png.begin(), png.end()));
}

std::string safe_name(std::string n) {
  for (auto& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' && ch != '-') ch = '_';
  return n;
}

void write_annotations(const std::string& dir, const std::vector<BoardView>& views,
                       const std::vector<cv::Mat>& pictures, const std::string& prefix) {
  if (dir.empty()) return;
  for (size_t i = 0; i < views.size() && i < pictures.size(); ++i)
    write_png(fs::path(dir) / (prefix + safe_name(fs::path(views[i].name).stem().string()) + ".png"), pictures[i]);
}

std::vector<cv::Mat> annotate_all(const std::vector<BoardView>& views, const std::vector<cv::Mat>& images,
                                  const BoardSpec& board) {
  std::vector<cv::Mat> out;
  for (size_t i = 0; i < views.size(); ++i)
    out.push_back(annotate_board(images[i], board, views[i].detection, views[i].name));
  return out;
}

std::string matx_str(const double* v, int n) {
  std::string s;
  char b[32];
  for (int i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%s%.6g", i ? " " : "", v[i]);
    s += b;
  }
  return s;
}

void print_camera(const char* label, const CameraModel& c) {
  std::printf("%s: fx %.3f fy %.3f cx %.3f cy %.3f | k1 k2 p1 p2 k3: %s\n", label, c.fx(), c.fy(), c.K(0, 2), c.K(1, 2),
              matx_str(c.dist.val, 5).c_str());
}

nlohmann::json camera_json(const CameraModel& c) {
  return {{"fx", c.fx()},
          {"fy", c.fy()},
          {"cx", c.K(0, 2)},
          {"cy", c.K(1, 2)},
          {"dist", {c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]}},
          {"width", c.size.width},
          {"height", c.size.height}};
}

void run_camera(const CommonArgs& a, const std::string& images, const std::string& list) {
  const BoardSpec board = BoardSpec::parse(a.board, a.square);
  const DetectOptions det = detect_options(a);
  std::vector<BoardView> views;
  std::vector<cv::Mat> pictures;
  cv::Size size;
  const int inputs = !a.source.empty() + !images.empty() + !list.empty();
  if (inputs != 1) throw InputError("calibrate camera: give exactly one of --source, --images or --list");
  if (!a.source.empty()) {
    auto src = open_source(a.source);
    CaptureOptions co;
    co.views = a.views;
    CapturedViews cap = capture_board_views(*src, board, det, co, !a.quiet);
    views = cap.left;
    size = cap.size;
    if (!a.annotate.empty()) pictures = annotate_all(views, cap.left_images, board);
    std::printf("captured %zu views from %lld frames (coverage %.0f%% of the image)\n", views.size(),
                static_cast<long long>(cap.frames_read), 100 * cap.coverage);
  } else {
    const auto files = !images.empty() ? list_images(images, "--images") : read_image_list(list);
    LoadedViews lv = load_board_views(files, board, det, "detecting corners", !a.quiet, !a.annotate.empty());
    views = std::move(lv.views);
    pictures = std::move(lv.annotated);
    size = lv.size;
  }
  write_annotations(a.annotate, views, pictures, "corners_");
  const CameraCalibration c = calibrate_camera(views, size, board);
  write_camera_calibration(a.out, c);
  std::printf("%-28s %-6s %9s %9s  %s\n", "view", "used", "rms px", "edge px", "reason");
  nlohmann::json jv = nlohmann::json::array();
  int used = 0;
  for (const auto& v : c.views) {
    std::printf("%-28s %-6s %9.3f %9.2f  %s\n", v.name.c_str(), v.used ? "yes" : "no", v.rms_px, v.edge_width_px,
                v.reason.c_str());
    jv.push_back({{"name", v.name},
                  {"used", v.used},
                  {"reason", v.reason},
                  {"rms_px", v.rms_px},
                  {"edge_width_px", v.edge_width_px}});
    used += v.used;
  }
  print_camera("camera", c.camera);
  std::printf("RMS reprojection error %.4f px over %d of %zu views (board %s); wrote %s\n", c.rms_px, used,
              c.views.size(), board.to_string().c_str(), a.out.c_str());
  write_json_output(a.json, {{"rms_px", c.rms_px},
                             {"views_used", used},
                             {"views_total", c.views.size()},
                             {"camera", camera_json(c.camera)},
                             {"views", jv},
                             {"output", a.out}});
}

void run_stereo(const CommonArgs& a, const std::string& left, const std::string& right, const std::string& list,
                const std::vector<std::string>& disparity_kv) {
  std::map<std::string, std::string> disparity;
  for (const auto& kv : disparity_kv) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--disparity '" + kv + "': expected KEY=VALUE");
    disparity[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  DisparityParams{}.set_all(disparity);  // fail early on a bad key
  const BoardSpec board = BoardSpec::parse(a.board, a.square);
  const DetectOptions det = detect_options(a);
  std::vector<BoardView> lv, rv;
  std::vector<cv::Mat> lp, rp, l_images, r_images;
  cv::Size size;
  if (!a.source.empty()) {
    if (!left.empty() || !right.empty() || !list.empty())
      throw InputError("calibrate stereo: give either --source or --left/--right or --list");
    auto src = open_source(a.source);
    CaptureOptions co;
    co.views = a.views;
    CapturedViews cap = capture_board_views(*src, board, det, co, !a.quiet);
    if (cap.right.empty()) throw InputError("calibrate stereo: source '" + a.source + "' is not a stereo source");
    lv = cap.left;
    rv = cap.right;
    l_images = cap.left_images;
    r_images = cap.right_images;
    size = cap.size;
    if (!a.annotate.empty()) {
      lp = annotate_all(lv, l_images, board);
      rp = annotate_all(rv, r_images, board);
    }
    std::printf("captured %zu pairs from %lld frames (coverage %.0f%% of the left image)\n", lv.size(),
                static_cast<long long>(cap.frames_read), 100 * cap.coverage);
  } else {
    std::vector<fs::path> lf, rf;
    if (!list.empty()) {
      if (!left.empty() || !right.empty()) throw InputError("calibrate stereo: give either --list or --left/--right");
      const auto all = read_image_list(list);
      if (all.size() % 2 != 0)
        throw InputError("image list '" + list + "': " + std::to_string(all.size()) +
                         " names, but a stereo list alternates left and right (even count)");
      for (size_t i = 0; i < all.size(); i += 2) {
        lf.push_back(all[i]);
        rf.push_back(all[i + 1]);
      }
    } else {
      if (left.empty() || right.empty())
        throw InputError("calibrate stereo: give --left and --right (or --list, or --source)");
      lf = list_images(left, "--left");
      rf = list_images(right, "--right");
      if (lf.size() != rf.size())
        throw InputError("calibrate stereo: mismatched left/right counts (" + std::to_string(lf.size()) + " in '" +
                         left + "', " + std::to_string(rf.size()) + " in '" + right + "')");
    }
    LoadedViews L = load_board_views(lf, board, det, "detecting corners (left)", !a.quiet, !a.annotate.empty());
    LoadedViews R = load_board_views(rf, board, det, "detecting corners (right)", !a.quiet, !a.annotate.empty());
    if (L.size != R.size) throw InputError("calibrate stereo: left and right images differ in size");
    lv = std::move(L.views);
    rv = std::move(R.views);
    lp = std::move(L.annotated);
    rp = std::move(R.annotated);
    size = L.size;
    if (!a.annotate.empty()) {
      l_images.push_back(cv::imread(lf.front().string()));
      r_images.push_back(cv::imread(rf.front().string()));
    }
  }
  write_annotations(a.annotate, lv, lp, "corners_");
  write_annotations(a.annotate, rv, rp, "corners_");
  StereoCalibration c = calibrate_stereo(lv, rv, size, board);
  c.disparity.set_all(disparity);
  write_stereo_calibration(a.out, c);
  if (!a.annotate.empty() && !l_images.empty()) {
    cv::Mat rl, rr, both;
    rectify_pair(c.rect, l_images.front(), r_images.front(), rl, rr);
    cv::hconcat(rl, rr, both);
    for (int y = 20; y < both.rows; y += 32) cv::line(both, {0, y}, {both.cols - 1, y}, cv::Scalar(0, 255, 0), 1);
    write_png(fs::path(a.annotate) / "rectified_pair.png", both);
  }
  std::printf("%-34s %-5s %9s %11s  %s\n", "pair", "used", "rms px", "epipolar px", "reason");
  int used = 0;
  for (const auto& p : c.pairs) {
    std::printf("%-34s %-5s %9.3f %11.3f  %s\n", p.name.c_str(), p.used ? "yes" : "no", p.rms_px, p.epipolar_px,
                p.reason.c_str());
    used += p.used;
  }
  print_camera("left ", c.rig.left);
  print_camera("right", c.rig.right);
  std::printf("T %s mm (baseline %.3f mm)\n", matx_str(c.rig.T.val, 3).c_str(), c.rig.baseline());
  std::printf("recipe: %s\n", c.recipe.c_str());
  std::printf("per-camera RMS: left %.4f px, right %.4f px\n", c.left_rms_px, c.right_rms_px);
  std::printf("stereo RMS reprojection error %.4f px, average epipolar error %.4f px, %d of %zu pairs; wrote %s\n",
              c.rms_px, c.epipolar_px, used, c.pairs.size(), a.out.c_str());
  nlohmann::json report = geometry::stereo_report_json(c);
  report["left"] = camera_json(c.rig.left);
  report["right"] = camera_json(c.rig.right);
  report["T"] = {c.rig.T[0], c.rig.T[1], c.rig.T[2]};
  report["output"] = a.out;
  write_json_output(a.json, report);
}

}  // namespace

void register_geometry_calibrate_commands(Cli& cli) {
  {
    auto* c = cli.calibrate->add_subcommand("camera", "intrinsics and distortion of one camera from chessboard views");
    auto a = std::make_shared<CommonArgs>();
    auto images = std::make_shared<std::string>(), list = std::make_shared<std::string>();
    add_common(c, *a, "camera.yaml");
    c->add_option("--source,-s", a->source, "live source: views are taken when the board is steady and adds coverage");
    c->add_option("--images", *images, "folder of images, or a glob such as data/left*.jpg");
    c->add_option("--list", *list, "OpenCV image list (e.g. stereo_calib.xml)");
    c->callback([a, images, list] { run_camera(*a, *images, *list); });
  }
  {
    auto* c =
        cli.calibrate->add_subcommand("stereo", "stereo rig (R, T, E, F) and rectification from chessboard pairs");
    auto a = std::make_shared<CommonArgs>();
    auto left = std::make_shared<std::string>(), right = std::make_shared<std::string>(),
         list = std::make_shared<std::string>();
    add_common(c, *a, "stereo.yaml");
    c->add_option("--source,-s", a->source, "live stereo source (stereo:A,B or sim:chessboard?stereo=1)");
    c->add_option("--left", *left, "left images: a folder or a glob such as data/left*.jpg");
    c->add_option("--right", *right, "right images: a folder or a glob (paired with --left in sorted order)");
    c->add_option("--list", *list, "OpenCV image list alternating left/right (e.g. stereo_calib.xml)");
    auto disparity = std::make_shared<std::vector<std::string>>();
    c->add_option("--disparity", *disparity,
                  "disparity parameter KEY=VALUE saved with the rig (repeatable; e.g. num_disparities=64)");
    c->callback([a, left, right, list, disparity] { run_stereo(*a, *left, *right, *list, *disparity); });
  }
}

}  // namespace handsight::cli
