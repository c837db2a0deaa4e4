// `kinect:N`: a live Kinect v1 (Xbox 360) through libfreenect's synchronous wrapper — depth
// in mm registered to the colour camera (FREENECT_DEPTH_REGISTERED) and the 640x480 RGB
// image, the seed 004 sensor. Built only when libfreenect-dev is present (CMake prints
// whether it is in); otherwise the scheme says how to get it.
#include "handsight/io/file_sources.hpp"

#include <chrono>
#include <string>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

#ifdef HANDSIGHT_HAVE_FREENECT
#include <libfreenect_sync.h>
#endif

namespace handsight {

bool kinect_support_built() {
#ifdef HANDSIGHT_HAVE_FREENECT
  return true;
#else
  return false;
#endif
}

#ifdef HANDSIGHT_HAVE_FREENECT
namespace {

class KinectSource final : public Source {
 public:
  explicit KinectSource(const SourceSpec& spec) : spec_(spec) {
    try {
      index_ = spec.arg.empty() ? 0 : std::stoi(spec.arg);
    } catch (const std::exception&) {
      throw InputError("kinect: '" + spec.arg + "' is not a device number (kinect:0 is the first Kinect)");
    }
    if (index_ < 0) throw InputError("kinect: device number must be >= 0, got " + spec.arg);
    // The first grab opens the device: fail here, in words, rather than at the first frame.
    if (!grab(probe_)) {
      // No destructor runs for a constructor that throws: release what libfreenect's sync
      // wrapper set up for the attempt here (its libusb context and device list).
      freenect_sync_stop();
      throw SourceError("kinect:" + std::to_string(index_) +
                        ": no Kinect v1 answered (is it plugged in and powered, and may this user open it? "
                        "see /etc/udev/rules.d for libfreenect's rules)");
    }
    have_probe_ = true;
  }
  ~KinectSource() override { freenect_sync_stop(); }

  bool read(Frame& out) override {
    if (have_probe_) {
      out = probe_;
      have_probe_ = false;
    } else if (!grab(out)) {
      throw SourceError("kinect:" + std::to_string(index_) + ": the Kinect stopped answering (unplugged?)");
    }
    out.index = frames_++;
    return true;
  }

  SourceInfo info() const override {
    SourceInfo i;
    i.spec = "kinect:" + spec_.arg;
    i.kind = "kinect";
    i.size = {640, 480};
    i.fps = 30;
    i.live = true;
    i.details = "Kinect v1 via libfreenect: registered depth in mm + RGB, 640x480";
    return i;
  }

 private:
  bool grab(Frame& out) {
    void* depth = nullptr;
    void* video = nullptr;
    uint32_t t_depth = 0, t_video = 0;
    if (freenect_sync_get_depth(&depth, &t_depth, index_, FREENECT_DEPTH_REGISTERED) != 0 || !depth) return false;
    if (freenect_sync_get_video(&video, &t_video, index_, FREENECT_VIDEO_RGB) != 0 || !video) return false;
    // The wrapper owns both buffers until the next call: copy them out.
    cv::Mat(480, 640, CV_16UC1, depth).copyTo(out.depth);
    cv::cvtColor(cv::Mat(480, 640, CV_8UC3, video), out.color, cv::COLOR_RGB2BGR);
    // Seconds since the source opened, on this machine's clock (the device's own counter has
    // no documented unit).
    out.timestamp = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return true;
  }

  SourceSpec spec_;
  int index_ = 0;
  int64_t frames_ = 0;
  Frame probe_;
  bool have_probe_ = false;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace
#endif

std::unique_ptr<Source> open_kinect_source(const SourceSpec& s) {
#ifdef HANDSIGHT_HAVE_FREENECT
  return std::make_unique<KinectSource>(s);
#else
  throw InputError("source 'kinect:" + s.arg +
                   "': this build has no Kinect support (install the Debian package libfreenect-dev and rebuild)");
#endif
}

}  // namespace handsight
