// handsight calibrate corners — the board's calibration (seed 002 §2.4): crosshairs at the four
// corners of the projected picture, one after another, in a full-screen window; the user holds
// the fingertip (mono, stereo) or the glove's LED (ir) on each until it is still for --hold
// frames. Camera -> screen homography (RANSAC when more points are given), OpenCV YAML written
// atomically with the source's camera / rig copied in (so `run board --calibration FILE` needs
// nothing else). A stereo source also gets the picture's plane from the corners in both views.
// On sim:board the simulator plays the user: the marks are its picture corners as seen.
#include <cstdio>

#include <fmt/format.h>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "handsight/apps/board/board.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/geometry/triangulation.hpp"
#include "handsight/io/sources.hpp"

namespace handsight::cli {

namespace {

struct CornersArgs {
  std::string source = "sim:board", out = "corners.yml", mode = "mono", skin = "config/board/skin.yml";
  int width = 1024, height = 768, hold = 20, timeout_frames = 900;
  double still_px = 3;
};

cv::Vec4d plane_through(const std::vector<cv::Point3d>& p) {
  cv::Mat A(static_cast<int>(p.size()), 3, CV_64F);
  cv::Point3d c(0, 0, 0);
  for (const auto& q : p) c += q;
  c *= 1.0 / double(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    A.at<double>(int(i), 0) = p[i].x - c.x, A.at<double>(int(i), 1) = p[i].y - c.y, A.at<double>(int(i), 2) = p[i].z - c.z;
  }
  cv::SVD svd(A, cv::SVD::FULL_UV);
  cv::Vec3d n(svd.vt.at<double>(2, 0), svd.vt.at<double>(2, 1), svd.vt.at<double>(2, 2));
  if (n[2] > 0) n = -n;  // towards the camera
  return {n[0], n[1], n[2], -n.dot(cv::Vec3d(c.x, c.y, c.z))};
}

std::vector<cv::Point2d> json_points(const nlohmann::json& a) {
  std::vector<cv::Point2d> p;
  for (const auto& q : a) p.emplace_back(q[0].get<double>(), q[1].get<double>());
  return p;
}

void calibrate(const CornersArgs& a) {
  auto src = open_source(a.source);
  const SourceInfo info = src->info();
  Frame f;
  if (!src->read(f) || f.color.empty()) throw InputError("calibrate corners: '" + a.source + "' gave no colour frame");
  const bool stereo = !f.right.empty();
  cv::Size screen(a.width, a.height);
  std::vector<cv::Point2d> left, right;
  if (f.truth.is_object() && f.truth.contains("corners")) {
    // The simulator plays the user: the four picture corners as its camera sees them.
    left = json_points(f.truth["corners"]);
    if (stereo && f.truth.contains("corners_right")) right = json_points(f.truth["corners_right"]);
    if (f.truth.contains("screen_size")) screen = {f.truth["screen_size"][0].get<int>(), f.truth["screen_size"][1].get<int>()};
  } else {
    // A person: crosshairs full-screen, the fingertip (or LED) held still on each.
    BoardAppOptions bo;
    std::shared_ptr<const SkinLut> skin;
    if (a.mode != "ir") skin = std::make_shared<const SkinLut>(SkinLut::load(resolve_data_path(a.skin)));
    const char* win = "handsight calibrate corners";
    cv::namedWindow(win, cv::WINDOW_NORMAL);
    cv::setWindowProperty(win, cv::WND_PROP_FULLSCREEN, cv::WINDOW_FULLSCREEN);
    const auto targets = geometry::CornerCalibration::screen_corners(screen);
    cv::Mat scratch;
    for (size_t k = 0; k < targets.size(); ++k) {
      const cv::Point2d t(std::clamp(targets[k].x, 30.0, screen.width - 30.0), std::clamp(targets[k].y, 30.0, screen.height - 30.0));
      cv::Mat pic(screen, CV_8UC3, cv::Scalar(235, 235, 235));
      cv::drawMarker(pic, t, {0, 0, 255}, cv::MARKER_CROSS, 60, 3);
      cv::putText(pic, fmt::format("hold your {} on the cross ({} of 4)", a.mode == "ir" ? "LED" : "fingertip", k + 1),
                  {screen.width / 4, screen.height / 2}, cv::FONT_HERSHEY_SIMPLEX, 1.0, {40, 40, 40}, 2, cv::LINE_AA);
      cv::imshow(win, pic);
      std::vector<cv::Point2d> recent_l, recent_r;
      bool done = false;
      for (int i = 0; i < a.timeout_frames && !done; ++i) {
        if (cv::waitKey(1) == 27) throw InputError("calibrate corners: cancelled (Esc); nothing written");
        if (!src->read(f)) break;
        auto find = [&](const cv::Mat& img) -> std::optional<cv::Point2d> {
          if (a.mode == "ir") return board::ir_spot(img, 200, 3, scratch);
          auto r = board::photo_region(img, *skin, img.cols * img.rows / 400);
          if (!r) return std::nullopt;
          return r->tip;
        };
        const auto pl = find(f.color);
        const auto pr = stereo ? find(f.right) : std::optional<cv::Point2d>(cv::Point2d());
        if (!pl || !pr) {
          recent_l.clear(), recent_r.clear();
          continue;
        }
        if (!recent_l.empty() && cv::norm(*pl - recent_l.front()) > a.still_px) recent_l.clear(), recent_r.clear();
        recent_l.push_back(*pl), recent_r.push_back(*pr);
        if (static_cast<int>(recent_l.size()) >= a.hold) {
          cv::Point2d ml(0, 0), mr(0, 0);
          for (size_t j = 0; j < recent_l.size(); ++j) ml += recent_l[j], mr += recent_r[j];
          left.push_back(ml / double(recent_l.size()));
          if (stereo) right.push_back(mr / double(recent_r.size()));
          done = true;
        }
      }
      if (!done) throw InputError(fmt::format("calibrate corners: corner {} was not marked (nothing held still for {} frames); nothing written", k + 1, a.hold));
    }
    cv::destroyWindow(win);
  }
  auto cal = geometry::CornerCalibration::solve(f.color.size(), screen, left,
                                                geometry::CornerCalibration::screen_corners(screen));
  std::optional<StereoRig> rig;
  if (stereo && right.size() == left.size() && !info.calibration.empty()) {
    rig = StereoRig::read(info.calibration, "calibration of '" + a.source + "'");
    const geometry::RigTriangulator tri(*rig);
    std::vector<cv::Point3d> pts;
    for (size_t i = 0; i < left.size(); ++i) pts.push_back(tri.midpoint(left[i], right[i]));
    cal.plane = plane_through(pts);
  }
  const std::string cam_yaml = info.calibration.yaml;
  cal.save(a.out, [&](cv::FileStorage& fs) {
    if (rig) {
      rig->write(fs);
    } else if (!cam_yaml.empty()) {
      cv::FileStorage in(cam_yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
      try {
        CameraModel::read(in.root(), "", "camera").write(fs);
      } catch (const InputError&) {
        // the source's calibration holds no single camera: the corners stand alone
      }
    }
  });
  std::printf("corners: %zu points, residual %.3f px, screen %dx%d%s; wrote %s\n", left.size(), cal.residual_px,
              screen.width, screen.height, cal.plane ? ", plane from both views" : "", a.out.c_str());
}

}  // namespace

void register_corners_calibrate_command(Cli& cli) {
  auto a = std::make_shared<CornersArgs>();
  auto* c = cli.calibrate->add_subcommand(
      "corners", "the board: mark the projected picture's four corners; camera -> screen homography (OpenCV YAML)");
  c->add_option("--source,-s", a->source, "the board's camera (sim:board plays the user)")->capture_default_str();
  c->add_option("--out,-o", a->out, "corner calibration file, written atomically")->capture_default_str();
  c->add_option("--mode", a->mode, "what marks a corner: mono/stereo (fingertip) or ir (LED)")->capture_default_str();
  c->add_option("--skin", a->skin, "skin model for the fingertip")->capture_default_str();
  c->add_option("--width", a->width, "screen width, px")->capture_default_str();
  c->add_option("--height", a->height, "screen height, px")->capture_default_str();
  c->add_option("--hold", a->hold, "frames the mark must be held still")->capture_default_str();
  c->callback([a] { calibrate(*a); });
}

}  // namespace handsight::cli
