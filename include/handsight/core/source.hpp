#pragma once
// The source interface. Sources are selected by one string (see README "Source strings");
// io/sources.hpp opens them:
//   camera:N[?k=v&...]   video:PATH   images:DIR   stereo:SRC_LEFT,SRC_RIGHT
//   depth:DIR            sim:SCENE[?k=v&...]
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/frame.hpp"
#include "handsight/core/source_warning.hpp"

namespace handsight {

/// A source's calibration as OpenCV FileStorage YAML text, with the keys of geometry's camera
/// and stereo files (geometry/calibration.hpp reads it): the simulator's camera.yaml content,
/// or a file given with --calibration. Empty when nothing is known.
struct SourceCalibration {
  std::string yaml;    ///< the FileStorage document
  std::string origin;  ///< where it came from ("sim:desk", a path, ...)
  bool empty() const { return yaml.empty(); }
  /// Reads a calibration file (checked to be a FileStorage document). Throws InputError.
  static SourceCalibration load(const std::string& path);
  /// The document opened for reading (FileStorage::MEMORY). Throws InputError when malformed.
  cv::FileStorage open() const;
};

struct SourceInfo {
  std::string spec;               ///< the string it was opened from
  std::string kind;               ///< "camera", "video", "images", "stereo", "depth", "sim", ...
  cv::Size size;                  ///< primary image size (0x0 if unknown)
  double fps = 0.0;               ///< nominal rate (0 if unknown)
  bool live = false;              ///< true: frames arrive in real time and may be dropped
  int64_t frame_count = -1;       ///< known length, -1 if unknown or endless
  std::string details;            ///< what the device/file actually gave, human readable
  SourceCalibration calibration;  ///< empty for uncalibrated sources
};

/// One setting a source reports and takes while it runs (a camera's exposure, gain, white
/// balance, focus, ...): what the studio's Settings page draws a slider or checkbox for.
struct SourceControl {
  enum class Kind { Range, Toggle };  ///< Toggle: 0 = off, 1 = on
  std::string name;   ///< what set_control takes: "exposure", "gain", "auto_exposure", ...
  std::string label;  ///< for people: "Exposure"
  Kind kind = Kind::Range;
  double min = 0, max = 1;
  double step = 0;  ///< 0 = any value in [min, max]
  double value = 0;  ///< what the source holds now (a device's read-back)
  double default_value = 0;
  std::string unit;  ///< "EV", "K", "" ...
  std::string kind_name() const { return kind == Kind::Toggle ? "toggle" : "range"; }
};

/// The control `name` of `list` after checking `value` against it: throws InputError naming
/// `who`, the control and the reason (unknown name with the known ones, NaN, outside [min, max],
/// a toggle given anything but 0 or 1).
SourceControl check_control(const std::vector<SourceControl>& list, const std::string& name, double value,
                            const std::string& who);

/// Yields frames. Ownership: the caller owns the Source (unique_ptr); frames returned by
/// read() own their pixels (safe to keep after the next read).
/// Threading: read() and info() from one thread at a time; controls() and set_control() may be
/// called from any other thread while read() runs (a source that has controls locks).
class Source {
 public:
  virtual ~Source() = default;
  /// Fills `out` with the next frame. Returns false at the end of a finite stream.
  /// Throws SourceError when the source fails (corrupt file, camera vanished).
  virtual bool read(Frame& out) = 0;
  virtual SourceInfo info() const = 0;
  /// The controls this source reports, with their current values (none by default).
  virtual std::vector<SourceControl> controls() const { return {}; }
  /// Sets control `name` (check_control's rules); frames read after it returns show it.
  /// Returns the value now held (a device may round it). Throws InputError for a bad name or
  /// value (nothing changes), SourceError when a device refuses.
  virtual double set_control(const std::string& name, double value);
  /// The non-fatal faults met since the last call (a frame skipped, a camera reopened), in
  /// order; the pipeline calls it after every read(), also one that returned false or threw.
  /// Same thread as read(). None by default.
  virtual std::vector<SourceWarning> take_warnings() { return {}; }
  /// `interrupted` is polled by a read() that waits on purpose (a camera reconnecting with
  /// back-off): once it returns true, read() gives up and returns false, so a run can end
  /// (cancelled, a stage failed) while a camera is away. Empty: never interrupted. Wrappers
  /// pass it on. Same thread as read().
  virtual void set_interrupt(std::function<bool()> interrupted) { (void)interrupted; }
};

/// "scheme:rest?key=value&key2=value2" split into its parts.
struct SourceSpec {
  std::string scheme;
  std::string arg;
  std::map<std::string, std::string> options;
  static SourceSpec parse(const std::string& spec);  ///< throws InputError
  std::string option(const std::string& key, const std::string& fallback) const;
  double option_number(const std::string& key, double fallback) const;  ///< throws InputError
};

}  // namespace handsight
