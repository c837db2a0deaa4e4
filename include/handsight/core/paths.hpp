#pragma once
// Where Handsight finds the data files it ships (config/, calibration defaults).
#include <filesystem>
#include <string>

namespace handsight {

/// The source checkout this build was configured from.
std::filesystem::path source_dir();

/// A project data file such as "config/glove/sim_palette.yaml": the path itself when it
/// exists or is absolute, else under $HANDSIGHT_DATA, else under source_dir(); the path as
/// given when none of these exists (so the caller's error names what the user asked for).
std::string resolve_data_path(const std::string& path);

/// Folder of OpenCV's sample data (left01.jpg..., aloeL.jpg ...), installed by opencv-doc;
/// $HANDSIGHT_OPENCV_DATA overrides it.
std::string opencv_sample_data_dir();

}  // namespace handsight
