// camera:N — V4L2 through OpenCV. Settings come from the per-camera YAML file, then the
// source options (camera:0?width=1280&height=720&exposure=150&settings=FILE); they are
// applied, read back from the device, reported and saved (what the device gave).
#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include <fmt/format.h>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/filestorage_guard.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/log.hpp"
#include "handsight/io/camera.hpp"
#include "handsight/io/file_sources.hpp"

namespace fs = std::filesystem;

namespace handsight {

void CameraSettings::write(cv::FileStorage& f) const {
  f << "width" << width << "height" << height << "fps" << fps;
  f << "auto_exposure" << static_cast<int>(auto_exposure) << "exposure" << exposure << "gain" << gain;
  f << "auto_white_balance" << static_cast<int>(auto_white_balance) << "white_balance" << white_balance;
  f << "brightness" << brightness << "contrast" << contrast << "saturation" << saturation;
  f << "flip_horizontal" << static_cast<int>(flip_horizontal) << "flip_vertical" << static_cast<int>(flip_vertical);
}

CameraSettings CameraSettings::read(const cv::FileNode& n, const std::string& path) {
  CameraSettings s;
  auto num = [&](const char* key, double& v) {
    const auto k = n[key];
    if (k.empty()) return;
    if (!k.isReal() && !k.isInt()) throw InputError("camera settings '" + path + "': '" + key + "' must be a number");
    v = static_cast<double>(k);
  };
  auto integer = [&](const char* key, int& v) {
    double d = v;
    num(key, d);
    v = static_cast<int>(d);
  };
  auto flag = [&](const char* key, bool& v) {
    double d = v;
    num(key, d);
    v = d != 0;
  };
  integer("width", s.width);
  integer("height", s.height);
  num("fps", s.fps);
  flag("auto_exposure", s.auto_exposure);
  num("exposure", s.exposure);
  num("gain", s.gain);
  flag("auto_white_balance", s.auto_white_balance);
  num("white_balance", s.white_balance);
  num("brightness", s.brightness);
  num("contrast", s.contrast);
  num("saturation", s.saturation);
  flag("flip_horizontal", s.flip_horizontal);
  flag("flip_vertical", s.flip_vertical);
  if (s.width <= 0 || s.height <= 0 || s.fps <= 0)
    throw InputError("camera settings '" + path + "': width, height and fps must be positive");
  return s;
}

void CameraSettings::save(const std::string& path) const {
  cv::FileStorage f(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  write(f);
  write_file_atomic(path, f.releaseAndGetString());
}

CameraSettings CameraSettings::load(const std::string& path) {
  const cv::FileStorage f = open_filestorage_file(path, "camera settings");
  try {
    return read(f.root(), path);
  } catch (const cv::Exception& e) {
    throw InputError("camera settings '" + path + "': malformed YAML (" + e.err + ")");
  }
}

std::string default_camera_settings_path(int index) {
  fs::path base;
  if (const char* h = std::getenv("HANDSIGHT_HOME"))
    base = h;
  else if (const char* home = std::getenv("HOME"))
    base = fs::path(home) / ".config" / "handsight";
  else
    base = ".";
  return (base / ("camera-" + std::to_string(index) + ".yaml")).string();
}

namespace {

/// The camera controls the studio offers: the OpenCV property set and read back, and the V4L2
/// control its range, step and default come from (VIDIOC_QUERYCTRL).
struct CameraControlDef {
  const char* name;
  const char* label;
  int prop;
  uint32_t cid;
  SourceControl::Kind kind;
  const char* unit;
};
constexpr SourceControl::Kind kRange = SourceControl::Kind::Range, kToggle = SourceControl::Kind::Toggle;
const CameraControlDef kCameraControls[] = {
    {"brightness", "Brightness", cv::CAP_PROP_BRIGHTNESS, V4L2_CID_BRIGHTNESS, kRange, ""},
    {"contrast", "Contrast", cv::CAP_PROP_CONTRAST, V4L2_CID_CONTRAST, kRange, ""},
    {"saturation", "Saturation", cv::CAP_PROP_SATURATION, V4L2_CID_SATURATION, kRange, ""},
    {"hue", "Hue", cv::CAP_PROP_HUE, V4L2_CID_HUE, kRange, ""},
    {"gamma", "Gamma", cv::CAP_PROP_GAMMA, V4L2_CID_GAMMA, kRange, ""},
    {"sharpness", "Sharpness", cv::CAP_PROP_SHARPNESS, V4L2_CID_SHARPNESS, kRange, ""},
    {"gain", "Gain", cv::CAP_PROP_GAIN, V4L2_CID_GAIN, kRange, ""},
    // V4L2's exposure mode is a menu (1 = manual, 3 = aperture priority): offered as a toggle.
    {"auto_exposure", "Auto exposure", cv::CAP_PROP_AUTO_EXPOSURE, V4L2_CID_EXPOSURE_AUTO, kToggle, ""},
    {"exposure", "Exposure", cv::CAP_PROP_EXPOSURE, V4L2_CID_EXPOSURE_ABSOLUTE, kRange, "100 us"},
    {"auto_white_balance", "Auto white balance", cv::CAP_PROP_AUTO_WB, V4L2_CID_AUTO_WHITE_BALANCE, kToggle, ""},
    {"white_balance", "White balance", cv::CAP_PROP_WB_TEMPERATURE, V4L2_CID_WHITE_BALANCE_TEMPERATURE, kRange, "K"},
    {"autofocus", "Autofocus", cv::CAP_PROP_AUTOFOCUS, V4L2_CID_FOCUS_AUTO, kToggle, ""},
    {"focus", "Focus", cv::CAP_PROP_FOCUS, V4L2_CID_FOCUS_ABSOLUTE, kRange, ""},
    {"zoom", "Zoom", cv::CAP_PROP_ZOOM, V4L2_CID_ZOOM_ABSOLUTE, kRange, ""},
    {"backlight", "Backlight compensation", cv::CAP_PROP_BACKLIGHT, V4L2_CID_BACKLIGHT_COMPENSATION, kRange, ""},
};

/// The controls of `dev` that answer VIDIOC_QUERYCTRL and are not disabled (ranges, steps,
/// defaults); empty when the device cannot be opened for the query.
std::vector<std::pair<const CameraControlDef*, SourceControl>> query_v4l2_controls(const std::string& dev) {
  std::vector<std::pair<const CameraControlDef*, SourceControl>> out;
  const int fd = ::open(dev.c_str(), O_RDWR | O_NONBLOCK);
  if (fd < 0) return out;
  for (const auto& d : kCameraControls) {
    v4l2_queryctrl q{};
    q.id = d.cid;
    if (::ioctl(fd, VIDIOC_QUERYCTRL, &q) != 0 || (q.flags & V4L2_CTRL_FLAG_DISABLED)) continue;
    SourceControl c;
    c.name = d.name;
    c.label = d.label;
    c.kind = d.kind;
    c.unit = d.unit;
    if (d.kind == kToggle) {
      c.min = 0, c.max = 1, c.step = 1;
      c.default_value = d.cid == V4L2_CID_EXPOSURE_AUTO ? (q.default_value != static_cast<int>(V4L2_EXPOSURE_MANUAL))
                                                        : (q.default_value != 0);
    } else {
      c.min = q.minimum, c.max = q.maximum, c.step = q.step > 0 ? q.step : 1;
      c.default_value = q.default_value;
    }
    out.emplace_back(&d, c);
  }
  ::close(fd);
  return out;
}

class CameraSource final : public Source {
 public:
  explicit CameraSource(const SourceSpec& spec) : spec_(spec) {
    char* end = nullptr;
    index_ = static_cast<int>(std::strtol(spec.arg.c_str(), &end, 10));
    if (spec.arg.empty() || *end != '\0' || index_ < 0)
      throw InputError("camera '" + spec.arg + "': expected a device number, e.g. camera:0");
    settings_path_ = spec.option("settings", default_camera_settings_path(index_));
    if (fs::exists(settings_path_)) settings_ = CameraSettings::load(settings_path_);
    settings_.width = static_cast<int>(spec.option_number("width", settings_.width));
    settings_.height = static_cast<int>(spec.option_number("height", settings_.height));
    settings_.fps = spec.option_number("fps", settings_.fps);
    settings_.exposure = spec.option_number("exposure", settings_.exposure);
    settings_.gain = spec.option_number("gain", settings_.gain);
    settings_.white_balance = spec.option_number("white_balance", settings_.white_balance);
    settings_.auto_exposure = spec.option_number("auto_exposure", settings_.auto_exposure) != 0;
    settings_.auto_white_balance = spec.option_number("auto_white_balance", settings_.auto_white_balance) != 0;

    const std::string dev = "/dev/video" + std::to_string(index_);
    if (!fs::exists(dev))
      throw SourceError("camera " + std::to_string(index_) + ": " + dev + " does not exist (no camera attached?)");
    if (!cap_.open(index_, cv::CAP_V4L2) || !cap_.isOpened())
      throw SourceError("camera " + std::to_string(index_) + ": " + dev +
                        " could not be opened (busy or not a capture device)");
    apply();
    read_back();
    save_settings();
    controls_ = query_v4l2_controls(dev);
    spdlog::info("camera {}: {} controls ({})", index_, controls_.size(), [&] {
      std::string names;
      for (const auto& [d, c] : controls_) names += (names.empty() ? "" : " ") + c.name;
      return names;
    }());
  }

  bool read(Frame& out) override {
    std::lock_guard<std::mutex> lock(cap_m_);  // set_control() talks to the same device
    cv::Mat img;
    while (!cap_.read(img) || img.empty())
      if (++failures_ >= 10)
        throw SourceError("camera " + std::to_string(index_) + " stopped delivering frames (unplugged?)");
    failures_ = 0;
    if (settings_.flip_horizontal || settings_.flip_vertical)
      cv::flip(img, img, settings_.flip_horizontal && settings_.flip_vertical ? -1 : settings_.flip_horizontal ? 1 : 0);
    const double now = static_cast<double>(cv::getTickCount()) / cv::getTickFrequency();
    if (index_counter_ == 0) t0_ = now;
    out = Frame{};
    out.kind = FrameKind::Color;
    out.index = index_counter_++;
    out.timestamp = now - t0_;
    out.color = img;
    return true;
  }

  SourceInfo info() const override {
    return {
        "camera:" + spec_.arg, "camera", {settings_.width, settings_.height}, settings_.fps, true, -1, details_, {}};
  }

  /// The V4L2 controls found at open, each with the value the device reports now.
  std::vector<SourceControl> controls() const override {
    std::lock_guard<std::mutex> lock(cap_m_);
    std::vector<SourceControl> out;
    for (const auto& [d, c] : controls_) {
      SourceControl now = c;
      now.value = device_value(*d);
      out.push_back(now);
    }
    return out;
  }

  double set_control(const std::string& name, double value) override {
    check_control(controls(), name, value, "camera " + std::to_string(index_));
    std::lock_guard<std::mutex> lock(cap_m_);
    const auto it =
        std::find_if(controls_.begin(), controls_.end(), [&](const auto& e) { return e.second.name == name; });
    const CameraControlDef& d = *it->first;
    const double raw = d.cid == V4L2_CID_EXPOSURE_AUTO ? (value != 0 ? 3 : 1) : value;
    if (!cap_.set(d.prop, raw))
      throw SourceError("camera " + std::to_string(index_) + ": the device refused " + name + " = " +
                        fmt::format("{}", value));
    const double now = device_value(d);
    // Remembered in the per-camera file, so the next start comes up the same.
    if (name == "exposure") settings_.exposure = now;
    if (name == "auto_exposure") settings_.auto_exposure = now != 0;
    if (name == "gain") settings_.gain = now;
    if (name == "white_balance") settings_.white_balance = now;
    if (name == "auto_white_balance") settings_.auto_white_balance = now != 0;
    if (name == "brightness") settings_.brightness = now;
    if (name == "contrast") settings_.contrast = now;
    if (name == "saturation") settings_.saturation = now;
    save_settings();
    return now;
  }

 private:
  /// What the device reports for `d` (a toggle as 0 / 1). cap_m_ held (or not yet shared).
  double device_value(const CameraControlDef& d) const {
    const double v = cap_.get(d.prop);
    if (d.kind != kToggle) return v;
    return d.cid == V4L2_CID_EXPOSURE_AUTO ? (v != static_cast<int>(V4L2_EXPOSURE_MANUAL) ? 1 : 0) : (v != 0 ? 1 : 0);
  }
  void save_settings() {
    try {
      settings_.save(settings_path_);
    } catch (const Error& e) {
      spdlog::warn("camera {}: settings not saved: {}", index_, e.what());
    }
  }
  void apply() {
    cap_.set(cv::CAP_PROP_FRAME_WIDTH, settings_.width);
    cap_.set(cv::CAP_PROP_FRAME_HEIGHT, settings_.height);
    cap_.set(cv::CAP_PROP_FPS, settings_.fps);
    // V4L2: 1 = manual, 3 = aperture priority (auto).
    cap_.set(cv::CAP_PROP_AUTO_EXPOSURE, settings_.auto_exposure ? 3 : 1);
    if (!settings_.auto_exposure && settings_.exposure >= 0) cap_.set(cv::CAP_PROP_EXPOSURE, settings_.exposure);
    if (settings_.gain >= 0) cap_.set(cv::CAP_PROP_GAIN, settings_.gain);
    cap_.set(cv::CAP_PROP_AUTO_WB, settings_.auto_white_balance ? 1 : 0);
    if (!settings_.auto_white_balance) cap_.set(cv::CAP_PROP_WB_TEMPERATURE, settings_.white_balance);
    if (settings_.brightness >= 0) cap_.set(cv::CAP_PROP_BRIGHTNESS, settings_.brightness);
    if (settings_.contrast >= 0) cap_.set(cv::CAP_PROP_CONTRAST, settings_.contrast);
    if (settings_.saturation >= 0) cap_.set(cv::CAP_PROP_SATURATION, settings_.saturation);
  }
  void read_back() {
    const CameraSettings asked = settings_;
    settings_.width = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH));
    settings_.height = static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
    const double fps = cap_.get(cv::CAP_PROP_FPS);
    if (fps > 0) settings_.fps = fps;
    const double wb_auto = cap_.get(cv::CAP_PROP_AUTO_WB);
    settings_.auto_white_balance = wb_auto > 0;
    settings_.exposure = cap_.get(cv::CAP_PROP_EXPOSURE);
    settings_.gain = cap_.get(cv::CAP_PROP_GAIN);
    settings_.white_balance = cap_.get(cv::CAP_PROP_WB_TEMPERATURE);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%dx%d @ %.1f fps (asked %dx%d @ %.1f), exposure %.0f%s, gain %.0f, WB %.0f K%s",
                  settings_.width, settings_.height, settings_.fps, asked.width, asked.height, asked.fps,
                  settings_.exposure, settings_.auto_exposure ? " auto" : " locked", settings_.gain,
                  settings_.white_balance, settings_.auto_white_balance ? " auto" : " locked");
    details_ = buf;
    spdlog::info("camera {}: {}", index_, details_);
  }

  SourceSpec spec_;
  int index_ = 0;
  std::string settings_path_, details_;
  CameraSettings settings_;
  mutable std::mutex cap_m_;  ///< read() and the controls share the device
  cv::VideoCapture cap_;
  std::vector<std::pair<const CameraControlDef*, SourceControl>> controls_;
  int failures_ = 0;
  int64_t index_counter_ = 0;
  double t0_ = 0;
};

}  // namespace

std::unique_ptr<Source> open_camera_source(const SourceSpec& s) { return std::make_unique<CameraSource>(s); }

}  // namespace handsight
