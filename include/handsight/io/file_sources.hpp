#pragma once
// Concrete sources. Most callers use open_source("scheme:...") instead.
#include <memory>

#include "handsight/core/source.hpp"

namespace handsight {

std::unique_ptr<Source> open_video_source(const SourceSpec& spec);
std::unique_ptr<Source> open_images_source(const SourceSpec& spec);
std::unique_ptr<Source> open_depth_source(const SourceSpec& spec);
std::unique_ptr<Source> open_camera_source(const SourceSpec& spec);
std::unique_ptr<Source> open_stereo_source(const SourceSpec& spec);

}  // namespace handsight
