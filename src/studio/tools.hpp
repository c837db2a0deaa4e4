#pragma once
// The studio's calibration and capture tools behind the pages' commands: the palette from
// boxes on a frozen frame (seed 000 §3.4), library capture (the shown preset pose + the
// glove's live identifier), the preset poses as 3-D keypoints, settings saved to YAML, frame
// captures, and the desk's screen calibration on the simulator. Everything written goes into
// the studio's output folder under a sanitised name; a page never names a path.
//
// Threading: called from the studio's command thread, except observe() (the output thread).
#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "handsight/core/event.hpp"
#include "handsight/core/options.hpp"
#include "handsight/core/sink.hpp"
#include "handsight/geometry/calibration.hpp"
#include "handsight/segment/palette.hpp"
#include "handsight/studio/pipeline_host.hpp"

namespace handsight::studio {

/// "my palette!" -> "my_palette"; throws InputError when nothing usable is left.
std::string safe_file_name(const std::string& name);
/// Standard base64 (RFC 4648) of `bytes`.
std::string base64(const std::vector<uint8_t>& bytes);
/// The image as a JPEG in base64 (for replies that carry one picture).
std::string jpeg_base64(const cv::Mat& bgr, int quality = 85);

class StudioTools {
 public:
  explicit StudioTools(std::filesystem::path out_dir);
  const std::filesystem::path& out_dir() const { return out_; }

  /// Remembers what the tools need from the running app's events (the glove's last pose
  /// with its identifier). Output thread.
  void observe(const FrameEvents& f);

  /// Freezes `frame` for the palette tool; {"width","height","frame","jpeg"}.
  nlohmann::json freeze(const StudioFrame& frame);
  /// Measures the box on the frozen frame as colour `name` (Palette::from_region), adds or
  /// replaces it in the working palette; the colour, the box's mean BGR, and the preview.
  nlohmann::json palette_sample(const cv::Rect& box, const std::string& name);
  /// Starts the working palette from a file (or empty when `path` is "").
  nlohmann::json palette_load(const std::string& path);
  /// Removes a colour from the working palette.
  nlohmann::json palette_remove(const std::string& name);
  /// Saves the working palette as OUT/NAME.yaml; {"path", "colors"}.
  nlohmann::json palette_save(const std::string& name);
  nlohmann::json palette_json() const;

  /// A library entry from the glove's last Pose event labelled `pose` at `rotation` (deg),
  /// appended to OUT/NAME.yaml (made with the palette's colour names when new).
  nlohmann::json library_capture(const std::string& name, const std::string& pose, cv::Vec3d rotation,
                                 const std::vector<std::string>& color_names);

  /// The simulator's preset poses as 3-D keypoints (mm, hand frame) and the bones joining them.
  static nlohmann::json poses();

  /// The overrides as an OpenCV YAML config file OUT/NAME.yaml (`handsight run APP --config`),
  /// with the camera controls set as its `camera` map (runner.hpp's kSourceControlsKey).
  nlohmann::json save_settings(const std::string& name, const RunChoice& run, const std::vector<OptionInfo>& rows,
                               const std::map<std::string, double>& camera = {});

  /// OUT/captures/<app>-<frame>.png (the frame) and ...-shown.png (what the page showed).
  nlohmann::json capture(const StudioFrame& frame, const std::string& app);

  /// The stereo wizard: a new session for `board` (clears the views).
  nlohmann::json stereo_reset(const geometry::BoardSpec& board);
  /// Detects the board in both images of `frame`; keeps the pair when both see it. The reply
  /// has the pair count, each side's reason, and the coverage map (every kept view's corner
  /// area drawn over the left image) as base64 JPEG.
  nlohmann::json stereo_capture(const StudioFrame& frame);
  /// geometry::calibrate_stereo on the kept pairs; writes OUT/stereo.yml; the report (RMS,
  /// epipolar error, per pair) as JSON.
  nlohmann::json stereo_calibrate();

  /// Matcher tuning: `frame`'s stereo pair rectified (with the wizard's last calibration, else
  /// `calibration`, the source's) and matched with `params` (geometry::DisparityMatcher); the
  /// colourised disparity as base64 JPEG, the valid fraction and the time taken.
  nlohmann::json disparity(const StudioFrame& frame, const SourceCalibration& calibration,
                           const std::map<std::string, std::string>& params);

  /// Saves the tuned matcher settings (validated DisparityParams) into the stereo calibration
  /// OUT/NAME.yml as its "disparity" map, which read_stereo_calibration reads back: the file
  /// is updated when it is one already (the wizard's OUT/stereo.yml), else made from the rig
  /// the tuning rectifies with (the wizard's, else `calibration`, the source's). Atomic.
  /// The reply: path, the saved settings as read back, which rig.
  nlohmann::json disparity_save(const SourceCalibration& calibration, const std::map<std::string, std::string>& params,
                                const std::string& name);

  /// The desk's screen calibration on `source` (run_screen_calibration, as `handsight calibrate
  /// screen`): OUT/NAME.yml; `progress` gets {"kind":"screen","slot","slots","text"} after each
  /// circle's frames. The reply: residual_px, plane_rms_mm, circles (each found or why not), path.
  /// `cancel` (may be null) set stops the run before its next frame: Cancelled, nothing written.
  nlohmann::json calibrate_screen(const std::string& source, const std::string& name,
                                  const std::function<void(const nlohmann::json&)>& progress,
                                  const std::atomic<bool>* cancel = nullptr);
  /// The board's corner calibration on `source` (run_corner_calibration, as `handsight calibrate
  /// corners`): OUT/NAME.yml; `progress` gets {"kind":"corners","corner","target","held","marked"}
  /// as a corner is shown and marked. The reply: residual_px (the homography's corner error),
  /// the marks, the screen size, whether a plane was fitted, path.
  nlohmann::json calibrate_corners(const std::string& source, const std::string& name, const std::string& mode,
                                   const std::function<void(const nlohmann::json&)>& progress,
                                   const std::atomic<bool>* cancel = nullptr);

  /// Adds what an app needs on a simulator source that `handsight run` asks the user for:
  /// the desk's screen calibration (made as `handsight calibrate screen` would).
  void prepare(RunChoice& run);

 private:
  cv::Mat preview(const cv::Mat& bgr) const;

  std::filesystem::path out_;
  mutable std::mutex m_;
  std::optional<Event> last_pose_;
  cv::Mat frozen_;
  int64_t frozen_index_ = -1;
  Palette palette_;
  geometry::BoardSpec board_;
  std::vector<geometry::BoardView> left_views_, right_views_;
  cv::Size stereo_size_;
  cv::Mat coverage_;  ///< left image of the last kept pair with every kept view's area drawn
  std::optional<StereoRig> calibrated_rig_;  ///< from the wizard's last calibration
  std::string rectified_for_;                           ///< which rig rect_ belongs to
  geometry::Rectification rect_;
};

}  // namespace handsight::studio
