// The one table of source schemes.
#include "handsight/io/sources.hpp"
#include "handsight/core/error.hpp"
#include "handsight/io/file_sources.hpp"
#include "handsight/io/resilient_source.hpp"
#include "handsight/sim/sim_source.hpp"

namespace handsight {
namespace {

/// A live device inside a ResilientSource (an unattended rig survives an unplugged camera);
/// resilient=0 gives the bare device, which fails the run when it is lost.
std::unique_ptr<Source> open_resilient(const SourceSpec& s, std::unique_ptr<Source> (*open)(const SourceSpec&)) {
  const std::string name = s.scheme + ":" + s.arg;
  const std::string r = s.option("resilient", "1");
  if (r != "0" && r != "1") throw InputError(name + ": option resilient=" + r + " must be 0 or 1");
  if (r == "0") return open(s);
  const ResilienceConfig cfg = ResilienceConfig::from_spec(s);
  return std::make_unique<ResilientSource>(name, [s, open] { return open(s); }, cfg);
}

}  // namespace

const std::vector<SourceScheme>& source_schemes() {
  static const std::vector<SourceScheme> schemes = {
      {"camera", "camera:N[?width=W&height=H&fps=F&exposure=E&gain=G&settings=FILE]",
       "V4L2 camera N; settings loaded from/saved to a per-camera YAML file, auto white balance off; reopened "
       "with back-off when lost (resilient=0: fail instead; reconnect_initial, reconnect_factor, reconnect_max, "
       "reconnect_attempts, stall, on_resize=resize|drop|fail)",
       [](const SourceSpec& s) { return open_resilient(s, open_camera_source); }},
      {"video", "video:PATH", "a video file (any format FFmpeg decodes)", open_video_source},
      {"images", "images:DIR[?fps=F]", "the images in DIR, in sorted name order", open_images_source},
      {"stereo", "stereo:LEFT,RIGHT", "two sources grabbed together as a stereo pair", open_stereo_source},
      {"depth", "depth:DIR[?fps=F&format=png|text]",
       "16-bit PNG depth maps in mm (*depth*.png), or seed 004's text matrices (format=text: *.txt, one line per "
       "row, comma-separated mm); registered colour beside them (*color*.png)",
       open_depth_source},
      {"kinect", "kinect:N",
       "a live Kinect v1 through libfreenect: registered depth in mm + RGB, 640x480 (optional at build time); reopened "
       "with back-off when lost, as camera:N",
       [](const SourceSpec& s) { return open_resilient(s, open_kinect_source); }},
      {"sim", "sim:SCENE[?frames=N&seed=S]", "the synthetic camera: a rendered scene with exact ground truth",
       open_sim_source},
  };
  return schemes;
}

std::unique_ptr<Source> open_source(const std::string& spec) {
  const SourceSpec s = SourceSpec::parse(spec);
  std::string known;
  for (const auto& sc : source_schemes()) {
    if (sc.scheme == s.scheme) return sc.open(s);
    known += (known.empty() ? "" : ", ") + sc.scheme;
  }
  throw InputError("source '" + spec + "': unknown scheme '" + s.scheme + "' (known: " + known + ")");
}

}  // namespace handsight
