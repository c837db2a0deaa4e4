#pragma once
// Opening sources by their string (see README "Source strings"):
//   camera:N[?k=v&...]   video:PATH   images:DIR   stereo:SRC_LEFT,SRC_RIGHT
//   depth:DIR            sim:SCENE[?k=v&...]
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/source.hpp"

namespace handsight {

using SourceFactory = std::function<std::unique_ptr<Source>(const SourceSpec&)>;

struct SourceScheme {
  std::string scheme;
  std::string usage;  ///< e.g. "video:PATH"
  std::string help;
  SourceFactory open;
};

/// All schemes known to open_source(), in display order.
const std::vector<SourceScheme>& source_schemes();

/// Opens a source from its string. Throws InputError for an unknown or malformed string,
/// SourceError when the thing named cannot be opened.
std::unique_ptr<Source> open_source(const std::string& spec);

}  // namespace handsight
