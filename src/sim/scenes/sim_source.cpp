// sim:SCENE[?frames=N&seed=S&width=W&height=H&...] — the synthetic camera.
#include "handsight/sim/sim_source.hpp"

#include <mutex>

#include "handsight/core/error.hpp"
#include "handsight/sim/scene.hpp"

namespace handsight {
namespace {

class SimSource final : public Source {
 public:
  explicit SimSource(const SourceSpec& spec) : spec_(spec) {
    const auto& info = sim::find_scene(spec.arg);
    opt_.spec = spec;
    opt_.frames = static_cast<int64_t>(spec.option_number("frames", 300));
    const double seed = spec.option_number("seed", 1);
    if (seed < 0) throw InputError("sim: seed must be >= 0");
    opt_.seed = static_cast<uint64_t>(seed);
    opt_.size = {static_cast<int>(spec.option_number("width", 640)),
                 static_cast<int>(spec.option_number("height", 480))};
    if (opt_.frames == 0 || opt_.frames < -1) throw InputError("sim: frames must be positive (or -1 for endless)");
    if (opt_.size.width < 16 || opt_.size.height < 16 || opt_.size.width > 8192 || opt_.size.height > 8192)
      throw InputError("sim: width and height must be within 16..8192");
    scene_ = info.create(opt_);
    // The stream's calibration: the camera.yaml `handsight sim` writes, kept as text.
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    scene_->write_camera(fs);
    calibration_ = {fs.releaseAndGetString(), "sim:" + spec.arg};
  }
  bool read(Frame& out) override {
    if (opt_.frames >= 0 && index_ >= opt_.frames) return false;
    {
      std::lock_guard<std::mutex> lock(controls_m_);
      scene_->set_controls(controls_);
    }
    out = Frame{};
    scene_->render(index_, out);
    out.index = index_;
    out.timestamp = index_ / scene_->fps();
    ++index_;
    return true;
  }
  SourceInfo info() const override {
    return {"sim:" + spec_.arg,
            "sim",
            opt_.size,
            scene_->fps(),
            false,
            opt_.frames,
            "simulated scene '" + spec_.arg + "', seed " + std::to_string(opt_.seed),
            calibration_};
  }
  const sim::Scene& scene() const { return *scene_; }

  // The simulated camera's controls, taken by the scene's imaging chain from the next frame on.
  std::vector<SourceControl> controls() const override {
    sim::SensorControls c;
    {
      std::lock_guard<std::mutex> lock(controls_m_);
      c = controls_;
    }
    const sim::SensorControls d;
    using K = SourceControl::Kind;
    return {{"exposure", "Exposure", K::Range, -3, 3, 0.1, c.exposure_ev, d.exposure_ev, "EV"},
            {"gain", "Gain", K::Range, 0, 24, 0.5, c.gain_db, d.gain_db, "dB"},
            {"white_balance", "White balance", K::Range, 2800, 10000, 100, c.white_balance_k, d.white_balance_k, "K"}};
  }
  double set_control(const std::string& name, double value) override {
    check_control(controls(), name, value, "sim:" + spec_.arg);
    std::lock_guard<std::mutex> lock(controls_m_);
    (name == "exposure" ? controls_.exposure_ev : name == "gain" ? controls_.gain_db : controls_.white_balance_k) = value;
    return value;
  }

 private:
  SourceSpec spec_;
  sim::SceneOptions opt_;
  std::unique_ptr<sim::Scene> scene_;
  SourceCalibration calibration_;
  int64_t index_ = 0;
  mutable std::mutex controls_m_;
  sim::SensorControls controls_;  ///< guarded by controls_m_ (set from another thread)
};

}  // namespace

std::unique_ptr<Source> open_sim_source(const SourceSpec& spec) { return std::make_unique<SimSource>(spec); }

}  // namespace handsight
