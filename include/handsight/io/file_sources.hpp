#pragma once
// Concrete sources. Most callers use open_source("scheme:...") instead.
#include <memory>
#include <string>

#include <opencv2/core.hpp>

#include "handsight/core/source.hpp"

namespace handsight {

std::unique_ptr<Source> open_video_source(const SourceSpec& spec);
std::unique_ptr<Source> open_images_source(const SourceSpec& spec);
std::unique_ptr<Source> open_depth_source(const SourceSpec& spec);
/// The seed 004 text depth format (Fig. 14): one line per row, comma-separated values in mm.
/// Throws InputError naming `origin`, the line and the value for ragged rows or bad numbers.
cv::Mat parse_depth_text(const std::string& text, const std::string& origin);
std::unique_ptr<Source> open_camera_source(const SourceSpec& spec);
std::unique_ptr<Source> open_stereo_source(const SourceSpec& spec);
/// `kinect:N` (libfreenect, optional at build time: without it the scheme throws InputError
/// saying how to get it). Throws SourceError when no Kinect answers.
std::unique_ptr<Source> open_kinect_source(const SourceSpec& spec);
/// Whether this build has the Kinect source (libfreenect-dev was found).
bool kinect_support_built();

}  // namespace handsight
