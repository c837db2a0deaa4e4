#include "tools.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/apps/runner.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/eval/calibrate.hpp"
#include "handsight/eval/desk.hpp"
#include "handsight/geometry/chessboard.hpp"
#include "handsight/geometry/disparity.hpp"
#include "handsight/recognise/pose_library.hpp"
#include "handsight/sim/hand.hpp"

namespace fs = std::filesystem;

namespace handsight::studio {

std::string safe_file_name(const std::string& name) {
  std::string out;
  for (char c : name) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    if (ok)
      out += c;
    else if (!out.empty() && out.back() != '_')
      out += '_';
  }
  while (!out.empty() && out.back() == '_') out.pop_back();
  if (out.size() > 64) out.resize(64);
  if (out.empty()) throw InputError("give a name made of letters, digits, '-' or '_' (got '" + name + "')");
  return out;
}

std::string base64(const std::vector<uint8_t>& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint32_t(bytes[i]) << 16) | (uint32_t(bytes[i + 1]) << 8) | bytes[i + 2];
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += k[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const uint32_t v = uint32_t(bytes[i]) << 16;
    out += k[v >> 18], out += k[(v >> 12) & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const uint32_t v = (uint32_t(bytes[i]) << 16) | (uint32_t(bytes[i + 1]) << 8);
    out += k[v >> 18], out += k[(v >> 12) & 63], out += k[(v >> 6) & 63], out += '=';
  }
  return out;
}

std::string jpeg_base64(const cv::Mat& bgr, int quality) {
  std::vector<uint8_t> buf;
  cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, quality});
  return base64(buf);
}

StudioTools::StudioTools(fs::path out_dir) : out_(std::move(out_dir)) { fs::create_directories(out_); }

void StudioTools::observe(const FrameEvents& f) {
  for (const auto& e : f.events)
    if (e.type == EventType::Pose && e.data.contains("identifier") && e.data.contains("centroids")) {
      std::lock_guard<std::mutex> lock(m_);
      last_pose_ = e;
    }
}

nlohmann::json StudioTools::freeze(const StudioFrame& frame) {
  if (frame.raw.empty()) throw InputError("no frame yet: is the source running?");
  std::lock_guard<std::mutex> lock(m_);
  frozen_ = frame.raw.clone();
  frozen_index_ = frame.index;
  return {{"width", frozen_.cols}, {"height", frozen_.rows}, {"frame", frozen_index_}, {"jpeg", jpeg_base64(frozen_)},
          {"palette", palette_json()}};
}

cv::Mat StudioTools::preview(const cv::Mat& bgr) const {
  cv::Mat out = bgr * 0.25;
  if (palette_.colors.empty()) return out;
  const ColorLut lut(palette_);
  cv::Mat classes;
  lut.classify_image(bgr, classes);
  std::vector<cv::Vec3b> paint;
  for (const auto& c : palette_.colors) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(c.hue_mean / 2.0, 255, 255)), rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2BGR);
    paint.push_back(rgb.at<cv::Vec3b>(0, 0));
  }
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* k = classes.ptr<uint8_t>(y);
    auto* o = out.ptr<cv::Vec3b>(y);
    for (int x = 0; x < bgr.cols; ++x)
      if (k[x]) o[x] = paint[k[x] - 1];
  }
  return out;
}

nlohmann::json StudioTools::palette_json() const {
  nlohmann::json colors = nlohmann::json::array();
  for (const auto& c : palette_.colors)
    colors.push_back({{"name", c.name},
                      {"hue_mean", c.hue_mean},
                      {"hue_std", c.hue_std},
                      {"sat_min", c.sat_min},
                      {"sat_max", c.sat_max},
                      {"val_min", c.val_min},
                      {"val_max", c.val_max}});
  return {{"colors", colors}, {"hue_sigmas", palette_.hue_sigmas}};
}

nlohmann::json StudioTools::palette_sample(const cv::Rect& box, const std::string& name) {
  std::lock_guard<std::mutex> lock(m_);
  if (frozen_.empty()) throw InputError("freeze a frame first");
  if (name.empty()) throw InputError("name the colour");
  const PaletteColor c = Palette::from_region(frozen_, box, name);
  palette_.add_or_replace(c);
  const cv::Scalar mean = cv::mean(frozen_(box & cv::Rect(0, 0, frozen_.cols, frozen_.rows)));
  return {{"color", palette_json()["colors"][palette_.find(name)]},
          {"box_mean_bgr", {mean[0], mean[1], mean[2]}},
          {"palette", palette_json()},
          {"preview", jpeg_base64(preview(frozen_))}};
}

nlohmann::json StudioTools::palette_load(const std::string& path) {
  std::lock_guard<std::mutex> lock(m_);
  palette_ = path.empty() ? Palette{} : Palette::load(path);
  nlohmann::json r = {{"palette", palette_json()}};
  if (!frozen_.empty()) r["preview"] = jpeg_base64(preview(frozen_));
  return r;
}

nlohmann::json StudioTools::palette_remove(const std::string& name) {
  std::lock_guard<std::mutex> lock(m_);
  const int i = palette_.find(name);
  if (i < 0) throw InputError("no colour '" + name + "' in the palette");
  palette_.colors.erase(palette_.colors.begin() + i);
  nlohmann::json r = {{"palette", palette_json()}};
  if (!frozen_.empty()) r["preview"] = jpeg_base64(preview(frozen_));
  return r;
}

nlohmann::json StudioTools::palette_save(const std::string& name) {
  std::lock_guard<std::mutex> lock(m_);
  if (palette_.colors.empty()) throw InputError("the palette has no colours yet: drag a box over a patch");
  palette_.validate("studio palette");
  const fs::path path = out_ / (safe_file_name(name) + ".yaml");
  palette_.save(path.string());
  return {{"path", path.string()}, {"palette", palette_json()}};
}

nlohmann::json StudioTools::library_capture(const std::string& name, const std::string& pose, cv::Vec3d rotation,
                                            const std::vector<std::string>& color_names) {
  if (pose.empty()) throw InputError("which pose? (the shown preset's name)");
  std::optional<Event> ev;
  {
    std::lock_guard<std::mutex> lock(m_);
    ev = last_pose_;
  }
  if (!ev) throw InputError("no glove seen yet: run the glove app and hold the glove in view");
  const auto& angles = ev->data["identifier"];
  const auto& centroids = ev->data["centroids"];
  const int n = static_cast<int>(centroids.size());
  if (n != static_cast<int>(color_names.size()) || static_cast<int>(angles.size()) != PoseIdentifier::pair_count(n))
    throw InputError(fmt::format("the glove's pose has {} colours, the palette {}", n, color_names.size()));
  PoseIdentifier id;
  id.num_colors = n;
  id.centroids.assign(n, {0, 0});
  id.areas.assign(n, 0);
  id.color_present.assign(n, 0);
  for (int c = 0; c < n; ++c)
    if (centroids[c].is_array()) {
      id.centroids[c] = {centroids[c][0].get<double>(), centroids[c][1].get<double>()};
      id.color_present[c] = 1;
    }
  id.angles.assign(angles.size(), std::nan(""));
  for (size_t p = 0; p < angles.size(); ++p)
    if (angles[p].is_number()) id.angles[p] = angles[p].get<double>();
  PoseLibraryEntry e = PoseLibraryEntry::from_identifier(id, pose, rotation);
  e.areas.clear();  // the event carries no patch areas or shapes: leave those terms out (older files)
  e.covariances.clear();
  const fs::path path = out_ / (safe_file_name(name) + ".yaml");
  PoseLibrary lib;
  if (fs::exists(path)) {
    lib = PoseLibrary::load(path.string());
    if (lib.color_names != color_names)
      throw InputError("library '" + path.string() + "' was made with other colours than the running palette");
  } else {
    lib.color_names = color_names;
    lib.made_by = "handsight studio (glove library builder: Capture)";
  }
  lib.add(std::move(e));
  lib.save(path.string());
  return {{"path", path.string()},
          {"entries", lib.entries.size()},
          {"pose", pose},
          {"frame", ev->frame},
          {"colors_seen", id.colors_present()}};
}

nlohmann::json StudioTools::poses() {
  const sim::HandModel model;
  sim::HandTransform at_origin;
  at_origin.t = {0, 0, 0};
  nlohmann::json list = nlohmann::json::array();
  for (const auto& name : sim::hand_pose_names()) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : model.keypoints3d(sim::hand_pose(name), at_origin)) pts.push_back({p.x, p.y, p.z});
    list.push_back({{"name", name}, {"keypoints", pts}});
  }
  nlohmann::json bones = nlohmann::json::array();
  for (int f = 0; f < 5; ++f) {
    bones.push_back({0, 1 + 4 * f});
    for (int j = 0; j < 3; ++j) bones.push_back({1 + 4 * f + j, 2 + 4 * f + j});
  }
  for (int f = 1; f < 4; ++f) bones.push_back({1 + 4 * f, 5 + 4 * f});  // across the knuckles
  return {{"poses", list}, {"bones", bones}, {"keypoint_names", sim::hand_keypoint_names()}};
}

nlohmann::json StudioTools::save_settings(const std::string& name, const RunChoice& run,
                                          const std::vector<OptionInfo>& rows,
                                          const std::map<std::string, double>& camera) {
  const fs::path path = out_ / (safe_file_name(name) + ".yaml");
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment(fmt::format("made by handsight studio: {} settings (handsight run {} --config {})", run.app,
                              run.app, path.string()));
  for (const auto& [key, value] : run.overrides) {
    const std::string& name = key;  // clang before 16 cannot capture a structured binding
    const auto row = std::find_if(rows.begin(), rows.end(), [&](const OptionInfo& r) { return r.key == name; });
    const std::string type = row == rows.end() ? "string" : row->type;
    if (type == "int")
      fs << key << std::stoi(value);
    else if (type == "number")
      fs << key << std::stod(value);
    else
      fs << key << value;
  }
  if (!camera.empty()) {
    fs.writeComment(fmt::format("the camera's controls on {}, set when the source opens", run.source));
    fs << kSourceControlsKey << "{";
    for (const auto& [control, value] : camera) fs << control << value;
    fs << "}";
  }
  write_file_atomic(path, fs.releaseAndGetString());
  return {{"path", path.string()}, {"keys", run.overrides.size()}, {"camera", camera}};
}

nlohmann::json StudioTools::capture(const StudioFrame& frame, const std::string& app) {
  if (frame.raw.empty()) throw InputError("no frame yet: is the source running?");
  const fs::path dir = out_ / "captures";
  fs::create_directories(dir);
  const std::string stem = fmt::format("{}-{:06d}", safe_file_name(app), frame.index);
  std::vector<uint8_t> buf;
  cv::imencode(".png", frame.raw, buf);
  write_file_atomic(dir / (stem + ".png"), std::string(buf.begin(), buf.end()));
  cv::imencode(".png", frame.shown, buf);
  write_file_atomic(dir / (stem + "-shown.png"), std::string(buf.begin(), buf.end()));
  return {{"frame", (dir / (stem + ".png")).string()}, {"shown", (dir / (stem + "-shown.png")).string()}};
}

nlohmann::json StudioTools::stereo_reset(const geometry::BoardSpec& board) {
  std::lock_guard<std::mutex> lock(m_);
  board_ = board;
  left_views_.clear();
  right_views_.clear();
  coverage_.release();
  return {{"board", board.to_string()}, {"pairs", 0}};
}

nlohmann::json StudioTools::stereo_capture(const StudioFrame& frame) {
  if (frame.raw.empty() || frame.right.empty())
    throw InputError("the source gives no stereo pairs (try sim:chessboard?stereo=1 or stereo:L,R)");
  std::lock_guard<std::mutex> lock(m_);
  if (!left_views_.empty() && frame.raw.size() != stereo_size_)
    throw InputError("the image size changed since the first view: start again");
  const std::string name = fmt::format("frame{:06d}", frame.index);
  geometry::BoardView l{name, geometry::detect_board(frame.raw, board_)};
  geometry::BoardView r{name, geometry::detect_board(frame.right, board_)};
  const bool kept = l.detection.found && r.detection.found;
  if (kept) {
    stereo_size_ = frame.raw.size();
    left_views_.push_back(l);
    right_views_.push_back(r);
  }
  // Coverage: where on the left image the kept views put corners (a good set fills it).
  cv::Mat cover = frame.raw * 0.5;
  cv::Mat areas = cv::Mat::zeros(frame.raw.size(), CV_8UC3);
  for (const auto& v : left_views_) {
    std::vector<cv::Point> hull;
    std::vector<cv::Point> pts(v.detection.corners.begin(), v.detection.corners.end());
    cv::convexHull(pts, hull);
    cv::fillConvexPoly(areas, hull, cv::Scalar(0, 60, 0), cv::LINE_AA);
    cover += areas;
    areas.setTo(0);
  }
  coverage_ = cover;
  return {{"kept", kept},
          {"pairs", left_views_.size()},
          {"left", l.detection.found ? "found" : l.detection.reason},
          {"right", r.detection.found ? "found" : r.detection.reason},
          {"coverage", jpeg_base64(coverage_)}};
}

nlohmann::json StudioTools::stereo_calibrate() {
  std::lock_guard<std::mutex> lock(m_);
  const geometry::StereoCalibration c = geometry::calibrate_stereo(left_views_, right_views_, stereo_size_, board_);
  const fs::path path = out_ / "stereo.yml";
  geometry::write_stereo_calibration(path.string(), c);
  calibrated_rig_ = c.rig;  // the matcher tuning rectifies with it from now on
  rectified_for_.clear();
  nlohmann::json r = geometry::stereo_report_json(c);
  r["path"] = path.string();
  return r;
}

nlohmann::json StudioTools::disparity(const StudioFrame& frame, const SourceCalibration& calibration,
                                      const std::map<std::string, std::string>& params) {
  if (frame.raw.empty() || frame.right.empty())
    throw InputError("the source gives no stereo pairs (try sim:mocap or stereo:L,R)");
  geometry::DisparityParams p;
  p.set_all(params);
  p.validate();
  std::lock_guard<std::mutex> lock(m_);
  // Rectify with the rig just calibrated here, else the source's own; remake the maps only
  // when the rig or the image size changes.
  std::string which;
  StereoRig rig;
  if (calibrated_rig_ && calibrated_rig_->left.size == frame.raw.size()) {
    rig = *calibrated_rig_;
    which = "studio";
  } else {
    if (calibration.empty()) throw InputError("no stereo calibration: calibrate above, or use a calibrated source");
    rig = StereoRig::read(calibration, "the source's calibration");
    which = calibration.origin;
  }
  const std::string key = fmt::format("{}:{}x{}", which, frame.raw.cols, frame.raw.rows);
  if (key != rectified_for_) {
    rect_ = geometry::rectify(rig);
    rectified_for_ = key;
  }
  cv::Mat l, r, d;
  geometry::rectify_pair(rect_, frame.raw, frame.right, l, r);
  const auto t0 = std::chrono::steady_clock::now();
  geometry::DisparityMatcher matcher(p);
  matcher.compute(l, r, d);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const double valid = d.empty() ? 0.0 : cv::countNonZero(d >= p.min_disparity) / static_cast<double>(d.total());
  return {{"jpeg", jpeg_base64(geometry::colorize_disparity(d, p.min_disparity + p.num_disparities))},
          {"valid_fraction", valid},
          {"ms", ms},
          {"rectified_with", which},
          {"frame", frame.index}};
}

nlohmann::json StudioTools::disparity_save(const SourceCalibration& calibration,
                                           const std::map<std::string, std::string>& params, const std::string& name) {
  geometry::DisparityParams p;
  p.set_all(params);
  p.validate();
  const fs::path path = out_ / (safe_file_name(name) + ".yml");
  std::lock_guard<std::mutex> lock(m_);
  geometry::StereoCalibration c;
  std::string which;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    c = geometry::read_stereo_calibration(path.string());  // keeps its rig and report
    which = path.string();
  } else if (calibrated_rig_) {
    c.rig = *calibrated_rig_;
    which = "studio";
  } else {
    if (calibration.empty()) throw InputError("no stereo calibration to save the matcher into: calibrate above, or use a calibrated source");
    c.rig = StereoRig::read(calibration, "the source's calibration");
    which = calibration.origin;
  }
  if (!(c.rig.baseline() > 0))
    throw InputError("the calibration is no stereo rig (no baseline): the matcher settings belong to a stereo rig");
  if (c.E == cv::Matx33d()) {
    c.E = geometry::essential_matrix(c.rig);
    c.F = geometry::fundamental_matrix(c.rig);
    c.rect = geometry::rectify(c.rig, 0);
  }
  c.disparity = p;
  geometry::write_stereo_calibration(path.string(), c);
  // Read back what the stereo code will read.
  const geometry::DisparityParams back = geometry::read_stereo_calibration(path.string()).disparity;
  return {{"path", path.string()},
          {"rig", which},
          {"disparity",
           {{"algorithm", back.algorithm},
            {"min_disparity", back.min_disparity},
            {"num_disparities", back.num_disparities},
            {"block_size", back.block_size},
            {"uniqueness", back.uniqueness},
            {"speckle_window", back.speckle_window},
            {"speckle_range", back.speckle_range}}}};
}

nlohmann::json StudioTools::calibrate_screen(const std::string& source, const std::string& name,
                                             const std::function<void(const nlohmann::json&)>& progress,
                                             const std::atomic<bool>* cancel) {
  const fs::path path = out_ / (safe_file_name(name) + ".yml");
  ScreenRunOptions o;
  o.source = source;
  o.cancel = cancel;
  o.on_slot = [&](int slot, int slots) {
    if (!progress) return;
    progress({{"kind", "screen"},
              {"slot", slot},
              {"slots", slots},
              {"text", slot == 0 ? std::string("background captured")
                                 : fmt::format("circle {} of {} captured", slot, slots - 1)}});
  };
  const ScreenRunResult r = run_screen_calibration(o, path.string());
  const auto& cal = r.calibration;
  nlohmann::json circles = nlohmann::json::array();
  for (const auto& c : cal.circles) {
    nlohmann::json j{{"index", c.index}, {"screen", {c.screen.x, c.screen.y}}, {"found", c.found}};
    if (c.found) {
      j["left"] = {c.left.x, c.left.y};
      j["right"] = {c.right.x, c.right.y};
      j["screen_residual_px"] = c.screen_residual_px;
      j["plane_residual_mm"] = c.plane_residual_mm;
      j["ray_gap_mm"] = c.ray_gap_mm;
    } else {
      j["why"] = c.why;
    }
    circles.push_back(std::move(j));
  }
  return {{"path", path.string()},
          {"source", source},
          {"residual_px", cal.residual_px},
          {"plane_rms_mm", cal.plane_rms_mm},
          {"plane", {{"normal", {cal.plane.normal[0], cal.plane.normal[1], cal.plane.normal[2]}}, {"d", cal.plane.d}}},
          {"found", r.found},
          {"screen_size", {r.screen.width, r.screen.height}},
          {"circles", circles}};
}

nlohmann::json StudioTools::calibrate_corners(const std::string& source, const std::string& name,
                                              const std::string& mode,
                                              const std::function<void(const nlohmann::json&)>& progress,
                                              const std::atomic<bool>* cancel) {
  const fs::path path = out_ / (safe_file_name(name) + ".yml");
  CornersRunOptions o;
  o.source = source;
  o.cancel = cancel;
  o.mode = mode;
  int shown = -1, held = -1;
  o.progress = [&](const CornerProgress& p) {
    // Each corner when it is first shown, as its mark grows (every 5 frames) and when marked.
    if (!progress || (p.corner == shown && !p.marked && (p.held == held || p.held % 5 != 0))) return true;
    shown = p.corner, held = p.held;
    nlohmann::json j{{"kind", "corners"},
                     {"corner", p.corner},
                     {"target", {p.target.x, p.target.y}},
                     {"held", p.held},
                     {"marked", p.marked}};
    if (p.marked) j["at"] = {p.at.x, p.at.y};
    j["text"] = p.marked ? fmt::format("corner {} of 4 marked at ({:.1f}, {:.1f}) px", p.corner + 1, p.at.x, p.at.y)
                         : fmt::format("corner {} of 4: hold still on the cross ({} frames)", p.corner + 1, p.held);
    progress(j);
    return true;
  };
  const CornersRunResult r = run_corner_calibration(o, path.string());
  const auto& cal = r.calibration;
  nlohmann::json marks = nlohmann::json::array();
  for (size_t i = 0; i < cal.image_pts.size(); ++i) {
    const cv::Point2d s = cal.to_screen(cal.image_pts[i]);
    marks.push_back({{"image", {cal.image_pts[i].x, cal.image_pts[i].y}},
                     {"screen", {cal.screen_pts[i].x, cal.screen_pts[i].y}},
                     {"error_px", cv::norm(s - cal.screen_pts[i])}});
  }
  return {{"path", path.string()},
          {"source", source},
          {"residual_px", cal.residual_px},
          {"screen_size", {cal.screen_size.width, cal.screen_size.height}},
          {"image_size", {cal.image_size.width, cal.image_size.height}},
          {"plane", cal.plane.has_value()},
          {"simulated", r.simulated},
          {"marks", marks}};
}

void StudioTools::prepare(RunChoice& run) {
  if (run.app != "desk" || !run.calibration.empty() || run.overrides.count("screen")) return;
  const std::string source = run.source.empty() ? "sim:desk" : run.source;
  if (source.rfind("sim:desk", 0) != 0) return;  // a real rig: the user calibrates (Screen page)
  // The simulator's screen, calibrated from its circles as `handsight calibrate screen` does
  // (never from the simulator's truth); one file per rig, made once.
  const fs::path file = out_ / fmt::format("desk-screen-{:016x}.yml", std::hash<std::string>{}(source));
  if (!fs::exists(file)) calibrate_sim_desk_screen(source, 1, file.string());
  run.calibration = file.string();
}

}  // namespace handsight::studio
