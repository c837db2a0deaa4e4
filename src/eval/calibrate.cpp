// The screen and corner calibrations on a source (calibrate.hpp): moved out of the CLI so the
// studio's page runs the same code.
#include "handsight/eval/calibrate.hpp"

#include <algorithm>
#include <memory>

#include <fmt/format.h>

#include "handsight/apps/board/board.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/geometry/triangulation.hpp"
#include "handsight/io/sources.hpp"

namespace handsight {

ScreenRunResult run_screen_calibration(ScreenRunOptions a, const std::string& out) {
  if (a.source.empty()) throw InputError("calibrate screen: give a source (e.g. sim:desk?circles=1)");
  if (out.empty()) throw InputError("calibrate screen: give the file to write");
  const SourceSpec spec = SourceSpec::parse(a.source);
  if (spec.scheme == "sim") {
    // The simulator shows the circles itself: follow its schedule and screen size.
    a.circle_frames = static_cast<int>(spec.option_number("circle_frames", a.circle_frames));
    a.width = static_cast<int>(spec.option_number("screen_width", a.width));
    a.height = static_cast<int>(spec.option_number("screen_height", a.height));
    if (spec.option("circles", "0") != "1")
      throw InputError("calibrate screen: the simulator shows the circles only with circles=1 (sim:desk?circles=1)");
    a.circles = 9;
  }
  auto src = open_source(a.source);
  const SourceInfo info = src->info();
  ScreenRunResult r;
  if (!a.rig.empty()) {
    r.rig = StereoRig::read(SourceCalibration::load(a.rig), "rig '" + a.rig + "'");
  } else if (!info.calibration.empty()) {
    r.rig = StereoRig::read(info.calibration, "the calibration of " + a.source);
  } else {
    throw InputError(
        "calibrate screen: the source carries no calibration; give a rig file (handsight calibrate stereo)");
  }
  if (info.size.width > 0 && info.size != r.rig.left.size)
    throw InputError(fmt::format("calibrate screen: the rig is calibrated for {}x{} images but {} gives {}x{}",
                                 r.rig.left.size.width, r.rig.left.size.height, a.source, info.size.width,
                                 info.size.height));
  geometry::ScreenCaptureOptions co;
  co.circles = a.circles;
  co.circle_frames = a.circle_frames;
  co.settle_frames = a.settle;
  co.detect.min_difference = a.min_difference;
  co.detect.min_circularity = a.min_circularity;
  co.on_slot = a.on_slot;
  co.cancel = a.cancel;
  r.screen = cv::Size(a.width, a.height);
  auto circles = geometry::capture_screen_circles(*src, r.rig, r.screen, co);
  r.calibration = geometry::solve_screen_calibration(r.rig, r.screen, std::move(circles));
  r.calibration.save(out, &r.rig);  // the rig too: the file alone calibrates the desk
  for (const auto& c : r.calibration.circles) r.found += c.found;
  return r;
}

namespace {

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

}  // namespace

CornersRunResult run_corner_calibration(const CornersRunOptions& a, const std::string& out) {
  if (out.empty()) throw InputError("calibrate corners: give the file to write");
  if (a.mode != "mono" && a.mode != "stereo" && a.mode != "ir")
    throw InputError("calibrate corners: mode is mono, stereo or ir, not '" + a.mode + "'");
  auto src = open_source(a.source);
  const SourceInfo info = src->info();
  Frame f;
  if (!src->read(f) || f.color.empty()) throw InputError("calibrate corners: '" + a.source + "' gave no colour frame");
  const bool stereo = !f.right.empty();
  cv::Size screen(a.width, a.height);
  std::vector<cv::Point2d> left, right;
  CornersRunResult result;
  auto report = [&](const CornerProgress& p) {
    if ((a.cancel && *a.cancel) || (a.progress && !a.progress(p)))
      throw Cancelled(fmt::format("calibrate corners: cancelled at corner {} of 4; nothing written", p.corner + 1));
  };
  if (f.truth.is_object() && f.truth.contains("corners")) {
    // The simulator plays the user: the four picture corners as its camera sees them.
    result.simulated = true;
    left = json_points(f.truth["corners"]);
    if (stereo && f.truth.contains("corners_right")) right = json_points(f.truth["corners_right"]);
    if (f.truth.contains("screen_size")) screen = {f.truth["screen_size"][0].get<int>(), f.truth["screen_size"][1].get<int>()};
    const auto targets = geometry::CornerCalibration::screen_corners(screen);
    for (size_t k = 0; k < left.size() && k < targets.size(); ++k) {
      CornerProgress p;
      p.corner = static_cast<int>(k);
      p.target = targets[k];
      p.marked = true;
      p.at = left[k];
      report(p);
    }
  } else {
    // A person: the caller shows the crosshairs; the fingertip (or LED) held still on each.
    std::shared_ptr<const SkinLut> skin;
    if (a.mode != "ir") skin = std::make_shared<const SkinLut>(SkinLut::load(resolve_data_path(a.skin)));
    const auto targets = geometry::CornerCalibration::screen_corners(screen);
    cv::Mat scratch;
    for (size_t k = 0; k < targets.size(); ++k) {
      const cv::Point2d t(std::clamp(targets[k].x, 30.0, screen.width - 30.0), std::clamp(targets[k].y, 30.0, screen.height - 30.0));
      std::vector<cv::Point2d> recent_l, recent_r;
      bool done = false;
      for (int i = 0; i < a.timeout_frames && !done; ++i) {
        CornerProgress p;
        p.corner = static_cast<int>(k);
        p.target = t;
        p.held = static_cast<int>(recent_l.size());
        report(p);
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
          p.marked = true;
          p.at = left.back();
          report(p);
        }
      }
      if (!done)
        throw InputError(fmt::format(
            "calibrate corners: corner {} was not marked (nothing held still for {} frames); nothing written", k + 1,
            a.hold));
    }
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
  cal.save(out, [&](cv::FileStorage& fs) {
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
  result.calibration = std::move(cal);
  return result;
}

}  // namespace handsight
