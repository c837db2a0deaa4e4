// `handsight run board --set mode=mono|stereo|ir` (seed 002): the board's tracker, its events
// (fingertip = cursor, click = a left/right click gesture or an IR switch, touch_down/up = the
// IR glove's left switch held, so it drags) and the annotated picture. The corner calibration
// comes from --calibration corners.yml (from `handsight calibrate corners`, which copies the
// camera / rig into it) or --set corners=FILE; without one the app refuses to start.
#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <mutex>

#include <fmt/format.h>
#include <libevdev/libevdev.h>

#include "handsight/apps/board/board.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"

namespace handsight {

namespace {

/// The glove's switches from a Linux input device: BTN_LEFT/BTN_RIGHT (or KEY_A/KEY_B, the
/// keys a cheap wireless keyfob sends) pressed and released.
class EvdevSwitches {
 public:
  explicit EvdevSwitches(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK);
    if (fd_ < 0)
      throw InputError(fmt::format("board: switches '{}': {} (is it an input device? read access: the 'input' group)",
                                   path, std::strerror(errno)));
    if (libevdev_new_from_fd(fd_, &dev_) < 0) {
      ::close(fd_);
      throw InputError("board: switches '" + path + "': not an evdev input device");
    }
  }
  ~EvdevSwitches() {
    if (dev_) libevdev_free(dev_);
    if (fd_ >= 0) ::close(fd_);
  }
  EvdevSwitches(const EvdevSwitches&) = delete;
  EvdevSwitches& operator=(const EvdevSwitches&) = delete;
  /// Applies pending presses/releases to `left`/`right`.
  void poll(bool& left, bool& right) {
    input_event ev{};
    int rc;
    while ((rc = libevdev_next_event(dev_, LIBEVDEV_READ_FLAG_NORMAL, &ev)) >= 0) {
      if (rc != LIBEVDEV_READ_STATUS_SUCCESS || ev.type != EV_KEY) continue;
      if (ev.code == BTN_LEFT || ev.code == KEY_A) left = ev.value != 0;
      if (ev.code == BTN_RIGHT || ev.code == KEY_B) right = ev.value != 0;
    }
  }

 private:
  std::string path_;
  int fd_ = -1;
  libevdev* dev_ = nullptr;
};

class BoardApp final : public App {
 public:
  BoardApp(const BoardAppOptions& opt, const AppContext& ctx) : opt_(opt) {
    geometry::CornerCalibration corners;
    std::optional<StereoRig> rig;
    const std::string origin = "calibration '" + ctx.calibration.origin + "'";
    if (!ctx.calibration.empty() && geometry::CornerCalibration::is_corner_document(ctx.calibration.yaml)) {
      corners = geometry::CornerCalibration::from_yaml(ctx.calibration.yaml, origin);
    } else if (!opt.corners.empty()) {
      corners = geometry::CornerCalibration::load(opt.corners);
    } else {
      throw InputError(
          "board: no corner calibration. Make one with 'handsight calibrate corners --source SRC --out corners.yml' "
          "(on the simulator: --source sim:board) and pass --calibration corners.yml (or --set corners=FILE)");
    }
    if (opt.mode == BoardMode::Stereo) {
      if (ctx.calibration.empty())
        throw InputError("board: stereo mode needs the rig's calibration (--calibration corners.yml made on the rig)");
      cv::FileStorage fs = ctx.calibration.open();
      rig = StereoRig::read(fs.root(), origin);
    }
    std::shared_ptr<const SkinLut> skin;
    std::shared_ptr<const board::Models> models;
    if (opt.mode != BoardMode::Ir) skin = load_board_skin(opt), models = load_board_models(opt);
    tracker_ = std::make_unique<BoardTracker>(opt, std::move(corners), rig, skin, models);
    if (opt.mode == BoardMode::Ir) {
      if (opt.switches != "sim" && opt.switches != "none" && !opt.switches.empty())
        evdev_ = std::make_unique<EvdevSwitches>(opt.switches);
      if (ctx.control) {
        ctx.control->add_handler("switch", [this](const nlohmann::json& c, const std::string&) {
          const std::string which = c.value("switch", std::string());
          const std::string state = c.value("state", std::string("click"));
          if (which != "left" && which != "right")
            throw InputError("switch: expected {\"switch\":\"left|right\",\"state\":\"down|up|click\"}");
          if (state != "down" && state != "up" && state != "click")
            throw InputError("switch: state must be down, up or click");
          std::lock_guard<std::mutex> lock(mutex_);
          // Bounded: a client that sends faster than frames arrive must not grow memory.
          if (commands_.size() >= kMaxQueuedSwitches)
            throw InputError("switch: " + std::to_string(kMaxQueuedSwitches) +
                             " switch commands already wait for the next frame; send fewer");
          commands_.emplace_back(which, state);
          return nlohmann::json{{"ack", "switch"}, {"ok", true}};
        });
        if (opt.control_port > 0 && ctx.serve_control) ctx.serve_control(opt.control_port);
      }
    }
  }

  void process(const Frame& f, AppOutput& out) override {
    if (opt_.mode == BoardMode::Stereo && f.right.empty())
      throw InputError("board: stereo mode needs stereo frames (a stereo source or sim:board?variant=stereo)");
    const BoardResult& r = tracker_->process(f.color, f.right);
    ++frames_;
    hand_frames_ += r.hand;
    const cv::Size ss = tracker_->corners().screen_size;
    auto make = [&](EventType t) {
      Event e = Event::make(t, "board", f.index, f.timestamp);
      e.id = 0;
      e.image = r.image;
      e.screen = r.screen;
      e.data["screen_size"] = {ss.width, ss.height};
      if (r.digit >= 0) e.data["digit"] = r.digit;
      e.data["action"] = to_string(r.action);
      if (r.distance_mm) e.data["distance_mm"] = *r.distance_mm;
      if (r.world) e.world = *r.world;
      return e;
    };
    if (opt_.mode == BoardMode::Ir) {
      ir_switches(f, r, make, out);
    } else if (r.hand && r.touching) {
      out.events.push_back(make(EventType::Fingertip));
      if (r.action_changed && (r.action == board::Action::LeftClick || r.action == board::Action::RightClick)) {
        Event e = make(EventType::Click);
        e.label = r.action == board::Action::LeftClick ? "left" : "right";
        out.events.push_back(std::move(e));
        ++(r.action == board::Action::LeftClick ? left_clicks_ : right_clicks_);
      }
    }
    if (opt_.annotate) tracker_->draw(f.color, out.annotated);
  }

  void finish(AppOutput& out) override {
    if (left_down_) {  // never leave the button held
      Event e = Event::make(EventType::TouchUp, "board", frames_, 0);
      e.id = 0;
      out.events.push_back(std::move(e));
      left_down_ = false;
    }
  }

  nlohmann::json summary() const override {
    return {{"frames", frames_},
            {"hand_frames", hand_frames_},
            {"left_clicks", left_clicks_},
            {"right_clicks", right_clicks_},
            {"calibration_residual_px", tracker_->corners().residual_px}};
  }

 private:
  template <class Make>
  void ir_switches(const Frame& f, const BoardResult& r, Make&& make, AppOutput& out) {
    bool left = left_state_, right = right_state_;
    std::vector<std::pair<std::string, std::string>> cmds;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cmds.swap(commands_);
    }
    bool right_click = false, left_click = false;
    for (const auto& [which, state] : cmds) {
      bool& s = which == "left" ? left : right;
      if (state == "click") (which == "left" ? left_click : right_click) = true;
      else s = state == "down";
    }
    if (evdev_) evdev_->poll(left, right);
    if (opt_.switches == "sim" && f.truth.is_object() && f.truth.contains("led")) {
      const std::string sw = f.truth["led"].value("switch", std::string("none"));
      left = sw == "left", right = sw == "right";
    }
    if (!r.hand) {
      left_state_ = left, right_state_ = right;
      return;
    }
    if (right && !right_state_) right_click = true;
    if (left_down_ && !left) {
      out.events.push_back(make(EventType::TouchUp));
      left_down_ = false;
    }
    if (left && !left_down_) {
      out.events.push_back(make(EventType::TouchDown));
      left_down_ = true;
      ++left_clicks_;
    } else if (left_down_) {
      out.events.push_back(make(EventType::TouchMove));
    } else {
      out.events.push_back(make(EventType::Fingertip));
    }
    if (left_click && !left_down_) {
      Event e = make(EventType::Click);
      e.label = "left";
      out.events.push_back(std::move(e));
      ++left_clicks_;
    }
    if (right_click && !left_down_) {
      Event e = make(EventType::Click);
      e.label = "right";
      out.events.push_back(std::move(e));
      ++right_clicks_;
    }
    left_state_ = left, right_state_ = right;
  }

  BoardAppOptions opt_;
  std::unique_ptr<BoardTracker> tracker_;
  std::unique_ptr<EvdevSwitches> evdev_;
  std::mutex mutex_;
  static constexpr size_t kMaxQueuedSwitches = 256;
  std::vector<std::pair<std::string, std::string>> commands_;
  bool left_state_ = false, right_state_ = false, left_down_ = false;
  int64_t frames_ = 0, hand_frames_ = 0, left_clicks_ = 0, right_clicks_ = 0;
};

}  // namespace

const OptionSchema<BoardAppOptions>& board_app_schema() {
  using O = BoardAppOptions;
  static const auto s =
      OptionSchema<O>("board")
          .add_choice("mode", &O::mode, {{"mono", BoardMode::Mono}, {"stereo", BoardMode::Stereo}, {"ir", BoardMode::Ir}},
                      "one colour camera (seed 002 approach 1), a stereo pair that acts on touch (2), an IR LED (3)")
          .add("corners", &O::corners, "corner calibration file (handsight calibrate corners) when --calibration is not one")
          .add("skin", &O::skin, "skin model (handsight board train-skin)")
          .add("model", &O::model, "hand and digit classifiers: default, seed, or a file (handsight board train)")
          .add("model_dir", &O::model_dir, "folder of the default and seed model files")
          .add("min_area", &O::min_area, 1, 1 << 26, "px", "smaller skin regions are ignored")
          .add("max_regions", &O::max_regions, 1, 64, "", "largest regions given to the hand classifier per frame")
          .add("hand_threshold", &O::hand_threshold, 0.0, 1.0, "", "hand classifier score to accept a region")
          .add("debounce_frames", &O::debounce_frames, 1, 1000, "frames", "a gesture acts after this many frames in a row")
          .add("gesture_move", &O::gesture_move, "digits (comma list) that move the cursor")
          .add("gesture_left", &O::gesture_left, "digits that left-click")
          .add("gesture_right", &O::gesture_right, "digits that right-click")
          .add("touch_mm", &O::touch_mm, 0.0, 1000.0, "mm", "stereo: a fingertip nearer the picture's plane touches")
          .add("ir_threshold", &O::ir_threshold, 1, 255, "grey", "ir: the LED is brighter than this")
          .add("ir_min_area", &O::ir_min_area, 1, 1 << 20, "px", "ir: smaller bright spots are noise")
          .add("switches", &O::switches,
               "ir: the glove's switches: sim (the simulator's truth), none, or an evdev device /dev/input/eventN; "
               "{\"switch\":\"left|right\",\"state\":\"down|up|click\"} on the control channel always works")
          .add("control_port", &O::control_port, 0, 65535, "", "ir: serve the control channel on 127.0.0.1:PORT (0 = off)")
          .add("roi", &O::roi, "look only inside the calibrated picture (and a margin)")
          .add("scale", &O::scale, 0, 8, "px",
               "skin and components on every N-th pixel, regions and fingertip scaled back (0 = 2 for a picture >= 360 px "
               "wide, else 1)")
          .add("annotate", &O::annotate, "draw the annotated picture");
  return s;
}

AppSpec board_app_spec() {
  AppSpec s;
  s.name = "board";
  s.summary = "virtual smart board: hand over a projected screen drives the mouse (seed 002), mono|stereo|ir";
  s.default_source = "sim:board";
  s.demo_frames = 240;
  s.create = [](const AppContext& ctx) -> std::unique_ptr<App> {
    return std::make_unique<BoardApp>(board_app_schema().read(ctx.config), ctx);
  };
  s.options = [] { return board_app_schema().rows(); };
  return s;
}

}  // namespace handsight
