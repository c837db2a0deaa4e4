// sim:chessboard — see handsight/sim/scenes/chessboard.hpp.
#include "handsight/sim/scenes/chessboard.hpp"

#include <cmath>
#include <optional>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "../engine/random.hpp"
#include "factories.hpp"
#include "handsight/core/error.hpp"
#include "handsight/geometry/chessboard.hpp"
#include "handsight/sim/engine/imaging.hpp"

namespace handsight::sim {

StereoRig chessboard_scene_rig(cv::Size size, double baseline_mm) {
  const double w = size.width, h = size.height;
  const double f = 0.5 * w / std::tan(0.5 * 60.0 * CV_PI / 180.0);  // 60 degree horizontal field
  StereoRig rig;
  rig.left.size = rig.right.size = size;
  rig.left.K = cv::Matx33d(f, 0, (w - 1) * 0.5 + 0.012 * w, 0, f * 0.996, (h - 1) * 0.5 - 0.01 * h, 0, 0, 1);
  rig.left.dist = {-0.12, 0.06, 0.0008, -0.0006, 0.0};
  rig.right.K = cv::Matx33d(f * 1.01, 0, (w - 1) * 0.5 - 0.008 * w, 0, f * 1.006, (h - 1) * 0.5 + 0.006 * h, 0, 0, 1);
  rig.right.dist = {-0.10, 0.04, -0.0005, 0.0004, 0.0};
  cv::Matx33d R;
  cv::Rodrigues(cv::Vec3d(0.01, -0.03, 0.005), R);  // slightly toed-in, as seed 003's rig
  rig.R = R;
  const cv::Vec3d dir(-1.0, 0.01, -0.008);
  rig.T = dir * (baseline_mm / cv::norm(dir));
  return rig;
}

namespace {

/// Undistorted normalised rays of every sub-sample of every pixel (the per-pixel work is a
/// look-up table computed once per camera).
std::vector<cv::Vec2f> sample_rays(const CameraModel& cam, int s) {
  const int W = cam.size.width * s, H = cam.size.height * s;
  std::vector<cv::Point2f> px(static_cast<size_t>(W) * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      px[static_cast<size_t>(y) * W + x] = {static_cast<float>((x + 0.5) / s - 0.5),
                                            static_cast<float>((y + 0.5) / s - 0.5)};
  std::vector<cv::Point2f> und;
  cv::undistortPoints(px, und, cv::Mat(cam.K), cv::Mat(cam.dist), cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  std::vector<cv::Vec2f> rays(und.size());
  for (size_t i = 0; i < und.size(); ++i) rays[i] = {und[i].x, und[i].y};
  return rays;
}

class ChessboardScene final : public Scene {
 public:
  explicit ChessboardScene(const SceneOptions& o) : opt_(o) {
    board_ = geometry::BoardSpec::parse(o.spec.option("board", "9x6"), o.spec.option_number("square", 25));
    stereo_ = o.spec.option_number("stereo", 0) != 0;
    hold_ = static_cast<int>(o.spec.option_number("hold", 1));
    noise_ = o.spec.option_number("noise", 2);
    samples_ = static_cast<int>(o.spec.option_number("samples", 3));
    const double baseline = o.spec.option_number("baseline", 60);
    if (hold_ < 1) throw InputError("sim:chessboard: hold must be >= 1");
    if (samples_ < 1 || samples_ > 8) throw InputError("sim:chessboard: samples must be 1..8");
    if (noise_ < 0) throw InputError("sim:chessboard: noise must be >= 0");
    if (!(baseline > 0)) throw InputError("sim:chessboard: baseline must be positive (mm)");
    rig_ = chessboard_scene_rig(o.size, baseline);
    imager_.emplace(o.seed ^ 0xC4E55ull);
    rays_left_ = sample_rays(rig_.left, samples_);
    if (stereo_) rays_right_ = sample_rays(rig_.right, samples_);
  }
  FrameKind kind() const override { return stereo_ ? FrameKind::Stereo : FrameKind::Color; }

  void render(int64_t index, Frame& out) override {
    cv::Matx33d R;
    cv::Vec3d rvec, t;
    choose_pose(index / hold_, R, rvec, t);
    const uint64_t noise_seed = frame_seed(opt_.seed, index) ^ 0x5bd1e995ull;
    out.kind = kind();
    draw(rig_.left, rays_left_, R, t, noise_seed, out.color);
    nlohmann::json corners_l = corners_json(rig_.left, R, t);
    out.truth = {{"scene", "chessboard"},
                 {"board", {board_.inner.width, board_.inner.height}},
                 {"square_mm", board_.square_mm},
                 {"pose", {{"rvec", {rvec[0], rvec[1], rvec[2]}}, {"tvec", {t[0], t[1], t[2]}}}},
                 {"corners", corners_l}};
    if (stereo_) {
      const cv::Matx33d Rr = rig_.R * R;
      const cv::Vec3d tr = rig_.R * t + rig_.T;
      draw(rig_.right, rays_right_, Rr, tr, rnd::mix64(noise_seed), out.right);
      out.truth["corners_right"] = corners_json(rig_.right, Rr, tr);
    }
  }

  void write_camera(cv::FileStorage& fs) const override {
    if (stereo_)
      rig_.write(fs);
    else
      rig_.left.write(fs);
    fs << "board_width" << board_.inner.width << "board_height" << board_.inner.height << "square_size"
       << board_.square_mm;
  }

 private:
  /// Board corners (with its white margin) in board coordinates.
  std::vector<cv::Vec3d> outline() const {
    const double s = board_.square_mm, m = 1.6 * s;
    const double x1 = (board_.inner.width - 1) * s + m, y1 = (board_.inner.height - 1) * s + m;
    return {{-m, -m, 0}, {x1, -m, 0}, {x1, y1, 0}, {-m, y1, 0}};
  }

  bool visible(const CameraModel& cam, const cv::Matx33d& R, const cv::Vec3d& t) const {
    const double margin = 6;
    for (const auto& c : outline()) {
      const cv::Vec3d p = R * c + t;
      if (p[2] < 50) return false;
      const cv::Point2d q = cam.project({p[0], p[1], p[2]});
      if (q.x < margin || q.y < margin || q.x > cam.size.width - 1 - margin || q.y > cam.size.height - 1 - margin)
        return false;
    }
    return true;
  }

  void choose_pose(int64_t pose_index, cv::Matx33d& R, cv::Vec3d& rvec, cv::Vec3d& t) const {
    // OpenCV's generator (portable too): the calibration tests and figures measured on this
    // stream (docs/geometry.md) rely on exactly these poses.
    cv::RNG rng(frame_seed(opt_.seed, pose_index));
    const double W = opt_.size.width, H = opt_.size.height, f = rig_.left.fx();
    const double s = board_.square_mm;
    const cv::Vec3d centre((board_.inner.width - 1) * s * 0.5, (board_.inner.height - 1) * s * 0.5, 0);
    const double board_w = (board_.inner.width + 2.2) * s;
    for (int attempt = 0; attempt < 400; ++attempt) {
      const double shrink = 1.0 - 0.002 * attempt;
      const double frac = rng.uniform(0.4, 0.75) * shrink;  // board width / image width
      const double z = f * board_w / (frac * W);
      const double rz = rng.uniform(-0.35, 0.35), ry = rng.uniform(-0.6, 0.6), rx = rng.uniform(-0.6, 0.6);
      rvec = cv::Vec3d(rx, ry, rz) * shrink;
      cv::Rodrigues(rvec, R);
      const double u = rng.uniform(0.15, 0.85) * W, v = rng.uniform(0.15, 0.85) * H;
      const cv::Vec3d ray((u - rig_.left.K(0, 2)) / f, (v - rig_.left.K(1, 2)) / rig_.left.fy(), 1.0);
      t = z * ray - R * centre;
      if (visible(rig_.left, R, t) && (!stereo_ || visible(rig_.right, rig_.R * R, rig_.R * t + rig_.T))) return;
    }
    // Fallback: fronto-parallel, centred, far enough.
    rvec = {0, 0, 0};
    R = cv::Matx33d::eye();
    t = cv::Vec3d(0, 0, f * board_w / (0.4 * W)) - centre;
  }

  nlohmann::json corners_json(const CameraModel& cam, const cv::Matx33d& R, const cv::Vec3d& t) const {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& p : board_.object_points()) {
      const cv::Vec3d c = R * cv::Vec3d(p.x, p.y, p.z) + t;
      const cv::Point2d q = cam.project({c[0], c[1], c[2]});
      a.push_back({q.x, q.y});
    }
    return a;
  }

  void draw(const CameraModel& cam, const std::vector<cv::Vec2f>& rays, const cv::Matx33d& R, const cv::Vec3d& t,
            uint64_t noise_seed, cv::Mat& out) {
    const int s = samples_, W = cam.size.width, H = cam.size.height, SW = W * s;
    const cv::Vec3d n(R(0, 2), R(1, 2), R(2, 2));  // board normal in the camera frame
    const double nt = n.dot(t);
    const cv::Matx33d Rt = R.t();
    const double sq = board_.square_mm, inv_sq = 1.0 / sq, margin = 1.6 * sq;
    const int cols = board_.inner.width, rows = board_.inner.height;
    const double u_lo = -margin, u_hi = (cols - 1) * sq + margin, v_lo = -margin, v_hi = (rows - 1) * sq + margin;
    const float inv_n = 1.0f / static_cast<float>(s * s);
    grey_.create(H, W, CV_32FC1);
    for (int y = 0; y < H; ++y) {
      float* row = grey_.ptr<float>(y);
      for (int x = 0; x < W; ++x) {
        float acc = 0;
        for (int sy = 0; sy < s; ++sy) {
          const cv::Vec2f* r = &rays[static_cast<size_t>(y * s + sy) * SW + static_cast<size_t>(x) * s];
          for (int sx = 0; sx < s; ++sx) {
            const cv::Vec3d ray(r[sx][0], r[sx][1], 1.0);
            const double den = n.dot(ray);
            double value;
            const double depth = den != 0 ? nt / den : -1;
            if (depth <= 0) {
              value = 100;
            } else {
              const cv::Vec3d b = Rt * (depth * ray - t);  // point on the board, board coordinates
              if (b[0] < u_lo || b[0] > u_hi || b[1] < v_lo || b[1] > v_hi) {
                // Background: a soft, low-contrast pattern (nothing chessboard-like).
                value = 105 + 25 * std::sin(0.021 * (x + 0.3 * y)) * std::cos(0.017 * y);
              } else {
                const int iu = static_cast<int>(std::floor(b[0] * inv_sq)) + 1;
                const int jv = static_cast<int>(std::floor(b[1] * inv_sq)) + 1;
                const bool inside = iu >= 0 && iu <= cols && jv >= 0 && jv <= rows;
                value = (inside && ((iu + jv) % 2 == 0)) ? 25 : 225;
              }
            }
            acc += static_cast<float>(value);
          }
        }
        row[x] = acc * inv_n;
      }
    }
    grey_.convertTo(grey8_, CV_8UC1);
    cv::cvtColor(grey8_, out, cv::COLOR_GRAY2BGR);
    ImagingParams p;
    p.noise_sigma = noise_;
    imager_->apply(out, with_controls(p, controls()), noise_seed);
  }

  SceneOptions opt_;
  geometry::BoardSpec board_;
  bool stereo_ = false;
  int hold_ = 1, samples_ = 3;
  double noise_ = 2;
  StereoRig rig_;
  std::vector<cv::Vec2f> rays_left_, rays_right_;
  std::optional<Imager> imager_;
  cv::Mat grey_, grey8_;
};

}  // namespace

std::unique_ptr<Scene> make_chessboard_scene(const SceneOptions& options) {
  return std::make_unique<ChessboardScene>(options);
}

}  // namespace handsight::sim
