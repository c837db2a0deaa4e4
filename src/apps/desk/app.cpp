// `handsight run desk` (seed 003): the tracker's stages, hover and touch events, and the
// annotated picture, and the seed's application (interactive graph drawing, --graph FILE). The
// rig comes from the source's calibration (or --calibration FILE); the screen from the file
// `handsight calibrate screen` wrote (--calibration screen.yml holds both, or --set screen=FILE).
// Without a screen calibration the app refuses to start, naming the command that makes one: a
// desk's screen moves, so there is no sensible default (eval and demo run the circle calibration
// on sim:desk?circles=1 themselves).
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "handsight/apps/desk/graph.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "stages.hpp"

namespace handsight {

// ----------------------------------------------------------------------------- touch

TouchHysteresis::Step TouchHysteresis::update(double d, const cv::Point2d& screen) {
  if (!down_) {
    if (d < opt_.press_mm) {
      down_ = true;
      last_ = screen;
      return Step::Down;
    }
    return Step::None;
  }
  if (d > opt_.release_mm) {
    down_ = false;
    return Step::Up;
  }
  if (cv::norm(screen - last_) >= opt_.move_px) {
    last_ = screen;
    return Step::Move;
  }
  return Step::None;
}

TouchHysteresis::Step TouchHysteresis::lost() {
  if (!down_) return Step::None;
  down_ = false;
  return Step::Up;
}

// ----------------------------------------------------------------------------- tracker

struct DeskTracker::Impl {
  StereoRig rig;
  geometry::ScreenCalibration screen;
  DeskAppOptions opt;
  desk::BlobStage blob;
  desk::ContourStage contour;
  desk::FingertipStage fingertip;
  desk::StereoStage stereo;
  desk::TouchStage touch;
  desk::Views views;
  desk::Masks masks;
  desk::Contours contours;
  desk::Tips tips;
  desk::Tracks tracks;
  desk::Pointers pointers;

  Impl(StereoRig r, geometry::ScreenCalibration s, DeskAppOptions o)
      : rig(std::move(r)),
        screen(std::move(s)),
        opt(std::move(o)),
        blob(opt.blob, rig, screen),
        contour(opt.fingertip),
        fingertip(opt.fingertip),
        stereo(opt.track, rig, screen.plane),
        touch(opt.touch, screen, rig) {}
};

DeskTracker::DeskTracker(StereoRig rig, geometry::ScreenCalibration screen, DeskAppOptions opt) {
  if (opt.touch.release_mm < opt.touch.press_mm)
    throw InputError(
        fmt::format("desk: release_mm ({}) must not be below press_mm ({})", opt.touch.release_mm, opt.touch.press_mm));
  if (screen.image_size != rig.left.size)
    throw InputError(
        fmt::format("desk: the screen calibration was made for {}x{} images but the rig is for {}x{} "
                    "(recalibrate the screen with this rig)",
                    screen.image_size.width, screen.image_size.height, rig.left.size.width, rig.left.size.height));
  impl_ = std::make_unique<Impl>(std::move(rig), std::move(screen), std::move(opt));
}
DeskTracker::~DeskTracker() = default;
DeskTracker::DeskTracker(DeskTracker&&) noexcept = default;
DeskTracker& DeskTracker::operator=(DeskTracker&&) noexcept = default;

void DeskTracker::process(const cv::Mat& left, const cv::Mat& right, double t) {
  Impl& m = *impl_;
  if (left.size() != m.rig.left.size || right.size() != m.rig.right.size)
    throw InputError(fmt::format("desk: the rig is calibrated for {}x{} images, the frames are {}x{}",
                                 m.rig.left.size.width, m.rig.left.size.height, left.cols, left.rows));
  if (m.opt.blob.predicted_window) {
    std::array<std::vector<cv::Rect>, 2> w;
    const auto pred = m.stereo.predictions(t);
    const int half = m.opt.blob.window_px / 2;
    for (const auto& P : pred) {
      for (int v = 0; v < 2; ++v) {
        const cv::Point3d Q = v == 0 ? P : m.rig.to_right(P);
        if (Q.z <= 0) continue;
        const cv::Point2d p = (v == 0 ? m.rig.left : m.rig.right).project(Q);
        w[v].emplace_back(cvRound(p.x) - half, cvRound(p.y) - half, 2 * half, 2 * half);
      }
    }
    // Only while every fingertip is predicted in both views; otherwise search the whole screen.
    if (pred.empty() || w[0].size() != pred.size() || w[1].size() != pred.size()) w = {};
    m.blob.set_windows(std::move(w));
  }
  m.views.image = {left, right};
  m.blob.run(m.views, m.masks);
  m.contour.run(m.masks, m.contours);
  m.fingertip.run(m.contours, m.tips);
  m.stereo.set_time(t);
  m.stereo.run(m.tips, m.tracks);
  for (auto& tr : m.tracks.tracks) tr.picture_known = m.blob.known(0, tr.left) && m.blob.known(1, tr.right);
  m.touch.run(m.tracks, m.pointers);
  // A predicted window that lost its fingertip: search everywhere next frame.
  if (m.opt.blob.predicted_window)
    for (const auto& tr : m.tracks.tracks)
      if (!tr.measured) m.blob.set_windows({});
}

const std::vector<DeskPointer>& DeskTracker::pointers() const { return impl_->pointers.pointers; }
const std::vector<DeskTrack>& DeskTracker::tracks() const { return impl_->tracks.tracks; }
const std::vector<DeskTip>& DeskTracker::tips(int view) const { return impl_->tips.views[view & 1]; }
const std::vector<ChainContour>& DeskTracker::contours(int view) const { return impl_->contours.views[view & 1]; }
const cv::Mat& DeskTracker::blob_mask(int view) const { return impl_->masks.hand[view & 1]; }
const std::vector<std::pair<int, TouchHysteresis::Step>>& DeskTracker::steps() const { return impl_->pointers.steps; }
const geometry::ScreenCalibration& DeskTracker::screen() const { return impl_->screen; }
const StereoRig& DeskTracker::rig() const { return impl_->rig; }
std::vector<const Stage*> DeskTracker::stages() const {
  return {&impl_->blob, &impl_->contour, &impl_->fingertip, &impl_->stereo, &impl_->touch};
}

void DeskTracker::draw(const cv::Mat& left, const cv::Mat& right, cv::Mat& out) const {
  const Impl& m = *impl_;
  std::array<cv::Mat, 2> pic;
  for (int v = 0; v < 2; ++v) {
    const cv::Mat& img = v == 0 ? left : right;
    if (img.channels() == 1)
      cv::cvtColor(img, pic[v], cv::COLOR_GRAY2BGR);
    else
      img.copyTo(pic[v]);
    if (!m.masks.hand[v].empty()) pic[v].setTo(cv::Scalar(60, 60, 230), m.masks.hand[v]);  // the blob, red
    cv::polylines(pic[v], m.blob.screen_polygons()[v], true, {0, 200, 0}, 1, cv::LINE_AA);
    for (const auto& c : m.contours.views[v]) cv::polylines(pic[v], c.points, true, {0, 230, 255}, 1);
    for (const auto& t : m.tips.views[v]) {
      cv::circle(pic[v], t.image, 6, {0, 0, 0}, 3, cv::LINE_AA);
      cv::circle(pic[v], t.image, 6, {255, 255, 0}, 2, cv::LINE_AA);
    }
  }
  int y = 18;
  for (const auto& p : m.pointers.pointers) {
    if (p.lost) continue;
    const cv::Scalar col = p.touching ? cv::Scalar(0, 0, 255) : cv::Scalar(255, 200, 0);
    cv::drawMarker(pic[0], p.image, col, cv::MARKER_CROSS, 18, 2);
    const std::string text = fmt::format("#{} screen ({:.0f}, {:.0f}) {:.1f} mm {}", p.track, p.screen.x, p.screen.y,
                                         p.plane_distance_mm, p.touching ? "TOUCH" : "hover");
    cv::putText(pic[0], text, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(pic[0], text, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
    y += 20;
  }
  cv::hconcat(pic[0], pic[1], out);
}

// ----------------------------------------------------------------------------- app

namespace {

class DeskApp final : public App {
 public:
  DeskApp(const DeskAppOptions& opt, const AppContext& ctx) : opt_(opt) {
    if (ctx.calibration.empty())
      throw InputError(
          "desk: needs the stereo rig's calibration (--calibration rig.yml from 'handsight calibrate stereo')");
    cv::FileStorage fs = ctx.calibration.open();
    StereoRig rig = StereoRig::read(fs.root(), "calibration '" + ctx.calibration.origin + "'");
    geometry::ScreenCalibration screen;
    if (geometry::ScreenCalibration::is_screen_document(fs)) {  // --calibration screen.yml (rig + screen)
      screen =
          geometry::ScreenCalibration::from_yaml(ctx.calibration.yaml, "calibration '" + ctx.calibration.origin + "'");
    } else if (!opt.screen.empty()) {
      screen = geometry::ScreenCalibration::load(opt.screen);
    } else {
      throw InputError(
          "desk: no screen calibration for '" + ctx.calibration.origin +
          "'. Make one with 'handsight calibrate screen --source SRC [--rig rig.yml] --out screen.yml' (on the "
          "simulator: --source 'sim:desk?circles=1') and pass --calibration screen.yml (or --set screen=FILE)");
    }
    tracker_ = std::make_unique<DeskTracker>(std::move(rig), std::move(screen), opt);
    if (!opt.graph.empty()) {
      const cv::Size ss = tracker_->screen().screen_size;
      graph::SpringOptions so;
      so.unit_px = opt.graph_unit_px;
      graph_ = std::make_unique<graph::GraphSession>(graph::load_graph(opt.graph, ss, so), ss, so, opt.graph_grab_px,
                                                     opt.graph_steps, opt.graph_drag_px);
      graph_out_ = opt.graph_out;
      if (graph_out_.empty()) {
        std::filesystem::path p(opt.graph);
        graph_out_ = (p.parent_path() / (p.stem().string() + ".layout.json")).string();
      }
      // Fail before the run, not after it: the layout's folder must be writable.
      const auto dir = std::filesystem::path(graph_out_).parent_path();
      if (!dir.empty() && !std::filesystem::is_directory(dir))
        throw InputError("desk: graph_out '" + graph_out_ + "': folder '" + dir.string() + "' does not exist");
    }
  }

  void process(const Frame& f, AppOutput& out) override {
    if (f.right.empty()) throw InputError("desk: needs stereo frames (a stereo source or sim:desk)");
    tracker_->process(f.color, f.right, f.timestamp);
    ++frames_;
    const auto& ptrs = tracker_->pointers();
    const cv::Size ss = tracker_->screen().screen_size;
    auto fill = [&](Event& e, const DeskPointer& p) {
      e.screen = p.screen;
      e.world = p.world;
      e.image = p.image;
      e.data["plane_distance_mm"] = p.plane_distance_mm;
      e.data["screen_size"] = {ss.width, ss.height};
      e.data["track"] = p.track;
    };
    for (const auto& p : ptrs) {
      if (p.lost) continue;  // only its touch_up
      Event e = Event::make(EventType::Fingertip, "desk", f.index, f.timestamp);
      e.id = p.track;
      fill(e, p);
      e.data["touching"] = p.touching;
      out.events.push_back(std::move(e));
    }
    for (const auto& [i, step] : tracker_->steps()) {
      const auto& p = ptrs[static_cast<size_t>(i)];
      const EventType type = step == TouchHysteresis::Step::Down   ? EventType::TouchDown
                             : step == TouchHysteresis::Step::Move ? EventType::TouchMove
                                                                   : EventType::TouchUp;
      Event e = Event::make(type, "desk", f.index, f.timestamp);
      e.id = p.touch_id;
      fill(e, p);
      out.events.push_back(std::move(e));
      if (step == TouchHysteresis::Step::Down) ++touches_;
      if (graph_) {  // seed 003 §5: press grabs a node, moving drags it, lifting releases it
        if (step == TouchHysteresis::Step::Down)
          graph_->touch_down(p.touch_id, p.screen);
        else if (step == TouchHysteresis::Step::Move)
          graph_->touch_move(p.touch_id, p.screen);
        else
          graph_->touch_up(p.touch_id, p.screen);
      }
    }
    if (!tracker_->tracks().empty()) ++fingertip_frames_;
    if (graph_) graph_->relax();
    if (graph_ && opt_.graph_events) {
      Event e = Event::make(EventType::Status, "desk", f.index, f.timestamp);
      e.label = "graph";
      e.data = graph::layout_json(graph_->graph(), tracker_->screen().screen_size, {{"drags", graph_->drags()}});
      out.events.push_back(std::move(e));
    }
    if (opt_.annotate) {
      tracker_->draw(f.color, f.right, out.annotated);
      if (graph_) draw_graph(out.annotated);
    }
  }

  void finish(AppOutput&) override {
    if (!graph_) return;
    const cv::Size ss = tracker_->screen().screen_size;
    write_file_atomic(
        graph_out_,
        graph::layout_json(graph_->graph(), ss, {{"frames", frames_}, {"drags", graph_->drags()}}).dump(2) + "\n");
  }

  nlohmann::json summary() const override {
    nlohmann::json s = {{"frames", frames_},
                        {"fingertip_frames", fingertip_frames_},
                        {"touches", touches_},
                        {"calibration_residual_px", tracker_->screen().residual_px}};
    if (graph_) {
      s["graph_drags"] = graph_->drags();
      s["graph_grabbed"] = graph_->grabbed();
      s["graph_layout"] = graph_out_;
    }
    return s;
  }
  std::vector<const Stage*> stages() const override { return tracker_->stages(); }

 private:
  // The graph where the user sees it: on the screen in the left view (screen px -> plane ->
  // left camera), the left half of the annotated picture.
  void draw_graph(cv::Mat& pic) const {
    const auto& screen = tracker_->screen();
    const CameraModel& cam = tracker_->rig().left;
    graph_->draw(pic, [&](const cv::Point2d& s) { return cam.project(screen.screen_to_world(s)); });
  }

  DeskAppOptions opt_;
  std::unique_ptr<DeskTracker> tracker_;
  std::unique_ptr<graph::GraphSession> graph_;
  std::string graph_out_;
  int64_t frames_ = 0, fingertip_frames_ = 0, touches_ = 0;
};

}  // namespace

AppSpec desk_app_spec() {
  AppSpec s;
  s.name = "desk";
  s.summary = "3-D fingertip pointing and touch on an augmented desk (seed 003)";
  s.default_source = "sim:desk";
  s.demo_frames = 300;
  s.create = [](const AppContext& ctx) -> std::unique_ptr<App> {
    return std::make_unique<DeskApp>(desk_app_schema().read(ctx.config), ctx);
  };
  s.options = [] { return desk_app_schema().rows(); };
  return s;
}

}  // namespace handsight
