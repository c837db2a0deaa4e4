// sim:testpattern — a moving white disc over a gradient: the smoke test for every pipeline,
// with a trivially checkable truth.
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "factories.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/sim/engine/imaging.hpp"

namespace handsight::sim {

namespace {
class TestPatternScene final : public Scene {
 public:
  explicit TestPatternScene(const SceneOptions& o) : opt_(o), cam_(CameraModel::from_hfov(o.size, 60)) {}
  FrameKind kind() const override { return FrameKind::Color; }
  void render(int64_t index, Frame& out) override {
    out.kind = FrameKind::Color;
    out.color.create(opt_.size, CV_8UC3);
    for (int y = 0; y < opt_.size.height; ++y) {
      auto* row = out.color.ptr<cv::Vec3b>(y);
      for (int x = 0; x < opt_.size.width; ++x)
        row[x] = cv::Vec3b(static_cast<uchar>(x + index), static_cast<uchar>(y), 128);
    }
    const cv::Point c(static_cast<int>(opt_.size.width / 2 + opt_.size.width / 3 * std::sin(index * 0.05)),
                      opt_.size.height / 2);
    cv::circle(out.color, c, 30, cv::Scalar(255, 255, 255), cv::FILLED);
    // A clean camera: only the user's controls (exposure, gain, white balance) touch the picture.
    if (controls() != SensorControls{}) {
      if (!imager_) imager_.emplace(opt_.seed);  // its noise table only when first needed
      imager_->apply(out.color, with_controls(ImagingParams{}, controls()), 0);
    }
    out.truth = {{"scene", "testpattern"}, {"circle", {c.x, c.y}}, {"radius", 30}};
  }
  void write_camera(cv::FileStorage& fs) const override { cam_.write(fs); }

 private:
  SceneOptions opt_;
  CameraModel cam_;
  std::optional<Imager> imager_;
};
}  // namespace

std::unique_ptr<Scene> make_testpattern_scene(const SceneOptions& o) { return std::make_unique<TestPatternScene>(o); }

}  // namespace handsight::sim
