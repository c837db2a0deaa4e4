#pragma once
// Sources, selected by one string (see README "Source strings"):
//   camera:N[?k=v&...]   video:PATH   images:DIR   stereo:SRC_LEFT,SRC_RIGHT
//   depth:DIR            sim:SCENE[?k=v&...]
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/frame.hpp"

namespace handsight {

struct SourceInfo {
  std::string spec;        ///< the string it was opened from
  std::string kind;        ///< "camera", "video", "images", "stereo", "depth", "sim", ...
  cv::Size size;           ///< primary image size (0x0 if unknown)
  double fps = 0.0;        ///< nominal rate (0 if unknown)
  bool live = false;       ///< true: frames arrive in real time and may be dropped
  int64_t frame_count = -1;  ///< known length, -1 if unknown or endless
  std::string details;     ///< what the device/file actually gave, human readable
};

/// Yields frames. Ownership: the caller owns the Source (unique_ptr); frames returned by
/// read() own their pixels (safe to keep after the next read).
/// Threading: a Source is used from one thread at a time.
class Source {
 public:
  virtual ~Source() = default;
  /// Fills `out` with the next frame. Returns false at the end of a finite stream.
  /// Throws SourceError when the source fails (corrupt file, camera vanished).
  virtual bool read(Frame& out) = 0;
  virtual SourceInfo info() const = 0;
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
