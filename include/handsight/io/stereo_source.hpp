#pragma once
// stereo:LEFT,RIGHT — two sources read together as one stereo pair, kept in step: when the
// views' timestamps drift apart (one camera dropped a frame, a side was reopened) the older
// view's frame is dropped until they match again, with a `stereo_drift` warning.
#include <memory>
#include <string>

#include "handsight/core/source.hpp"

namespace handsight {

struct StereoConfig {
  /// Two frames pair when their timestamps differ from the first pair's difference by at most
  /// this. 0: half the left view's frame period (1/60 s when its fps is unknown); < 0: never
  /// resynchronise, pair by order.
  double tolerance_seconds = 0;
  /// Frames one resynchronisation may drop (both views together); when that does not bring
  /// them within tolerance the offset they now have is taken as the new normal.
  int max_skip = 30;
};

/// A pair of the two sources; `name` is the source string it reports ("stereo:L,R").
/// Throws SourceError at read() when the views are not both colour or differ in size.
std::unique_ptr<Source> make_stereo_source(std::string name, std::unique_ptr<Source> left,
                                           std::unique_ptr<Source> right, StereoConfig config = {});

}  // namespace handsight
