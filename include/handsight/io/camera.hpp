#pragma once
// V4L2 cameras through OpenCV, with their settings set, read back and saved.
#include <string>

#include <opencv2/core.hpp>

namespace handsight {

/// Camera controls. Negative numbers mean "leave as the device has it".
/// Auto white balance is OFF by default: every seed needs stable colours (seed 000 §5 lists
/// white-balance drift as the first open problem).
struct CameraSettings {
  int width = 640;
  int height = 480;
  double fps = 30;
  bool auto_exposure = false;
  double exposure = -1;  ///< device units (V4L2 exposure_absolute, 100 µs)
  double gain = -1;
  bool auto_white_balance = false;
  double white_balance = 4600;  ///< kelvin
  double brightness = -1, contrast = -1, saturation = -1;
  bool flip_horizontal = false, flip_vertical = false;

  void write(cv::FileStorage& fs) const;
  /// Throws InputError naming `path` for a malformed file.
  static CameraSettings read(const cv::FileNode& n, const std::string& path);
  /// Atomic write of an OpenCV FileStorage YAML file.
  void save(const std::string& path) const;
  static CameraSettings load(const std::string& path);
};

/// Default per-camera settings file: $HANDSIGHT_HOME or ~/.config/handsight, "camera-N.yaml".
std::string default_camera_settings_path(int index);

}  // namespace handsight
