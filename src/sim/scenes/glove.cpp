// sim:glove — a white glove with coloured patches (seed 000) moving and posing in front of a
// cluttered photo background that contains glove-like colours, seen by a drifting webcam.
#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

#include "../engine/random.hpp"
#include "factories.hpp"
#include "handsight/core/error.hpp"
#include "handsight/sim/engine/backgrounds.hpp"
#include "handsight/sim/engine/imaging.hpp"
#include "handsight/sim/engine/render.hpp"
#include "handsight/sim/engine/rig.hpp"
#include "handsight/sim/glove.hpp"
#include "handsight/sim/scene.hpp"
#include "scene_util.hpp"

namespace handsight::sim {

const std::vector<std::string>& glove_default_poses() {
  static const std::vector<std::string> p{"open_palm", "fist",  "point", "victory", "three", "four", "ok",
                                          "thumbs_up", "pinch", "call",  "rock",    "ily",   "gun",  "claw",
                                          "flat",      "sl_0",  "sl_3",  "sl_6",    "sl_7",  "sl_8"};
  return p;
}

namespace {
constexpr double kTwoPi = 6.283185307179586;
constexpr const char* kScene = "glove";

class GloveScene final : public Scene {
 public:
  explicit GloveScene(const SceneOptions& o) : opt_(o), cam_(util::webcam(o.size)) {
    const SourceSpec& s = o.spec;
    util::check_options(s, {"pose", "rotation", "poses", "rotations", "clutter", "drift", "noise", "blur", "palette",
                            "jpeg", "subject", "side", "hold", "transition"});
    palette_ = s.options.count("palette") ? read_glove_palette(s.option("palette", "")) : default_glove_palette();
    look_ = HandAppearance::gloved(palette_);
    if (s.options.count("pose") && s.options.count("poses"))
      throw InputError("sim:glove: give either pose=NAME or poses=a,b,c, not both");
    if (s.options.count("rotation") && s.options.count("rotations"))
      throw InputError("sim:glove: give either rotation=rx,ry,rz or rotations=..., not both");
    if (s.options.count("pose")) {
      poses_.push_back(hand_pose(s.option("pose", "")));
    } else {
      const std::vector<std::string> names =
          s.options.count("poses") ? util::split(s.option("poses", ""), ',') : glove_default_poses();
      for (const auto& n : names) poses_.push_back(hand_pose(n));
    }
    if (s.options.count("rotation")) {
      rotations_.push_back(parse_rotation(s.option("rotation", ""), "sim:glove rotation"));
    } else if (s.options.count("rotations")) {
      const std::string r = s.option("rotations", "");
      if (r == "default")
        rotations_ = glove_rotation_set();
      else
        for (const auto& item : util::split(r, ';')) rotations_.push_back(parse_rotation(item, "sim:glove rotations"));
    } else if (s.options.count("pose")) {
      rotations_.push_back({0, 0, 0});
    } else {
      rotations_ = glove_rotation_set();
    }
    static_ = poses_.size() == 1 && rotations_.size() == 1;
    sw_ = util::imaging_switches(s);
    hold_ = util::integer(s, "hold", 8, 1, 10000);
    transition_ = util::integer(s, "transition", 4, 0, 10000);
    subject_id_ = util::integer(s, "subject", static_cast<int>(1 + o.seed % 9), 0, 1000000);
    const std::string side = s.option("side", "right");
    if (side != "right" && side != "left")
      throw InputError("sim:glove: side must be right or left, got '" + side + "'");
    model_ = HandModel(HandSubject::make(subject_id_, side == "right" ? HandSide::Right : HandSide::Left));
    build_backdrop();
    raster_.emplace(cam_);
    imager_.emplace(o.seed);
  }

  FrameKind kind() const override { return FrameKind::Color; }

  void write_camera(cv::FileStorage& fs) const override {
    cam_.write(fs);
    fs << "glove_palette"
       << "[";
    for (const auto& c : palette_)
      fs << "{"
         << "name" << c.name << "bgr" << std::vector<int>{c.bgr[0], c.bgr[1], c.bgr[2]} << "}";
    fs << "]";
    fs << "patch_sites"
       << "[";
    for (size_t i = 0; i < palette_.size(); ++i) fs << glove_patch_sites()[i];
    fs << "]";
    fs << "subject" << subject_id_ << "hand_length_mm" << model_.subject().hand_length();
  }

  void render(int64_t index, Frame& out) override {
    std::mt19937_64 rng(frame_seed(opt_.seed, index));
    const double tsec = index / fps();

    // Which pose and rotation: holds of (pose, rotation) with smooth transitions in between.
    HandPose pose;
    cv::Vec3d rot, render_rot;
    int rot_index = 0;
    bool transition = false;
    const int P = static_cast<int>(poses_.size()), Rn = static_cast<int>(rotations_.size());
    auto combo = [&](int64_t h) {
      return std::pair<int, int>(static_cast<int>(h % P), static_cast<int>((h + h / P) % Rn));
    };
    if (static_) {
      pose = poses_[0];
      rot = render_rot = rotations_[0];
    } else {
      const int period = hold_ + transition_;
      const int64_t h = index / period;
      const int ph = static_cast<int>(index % period);
      const auto [pa, ra] = combo(h);
      if (ph < hold_) {
        pose = poses_[pa];
        rot = render_rot = rotations_[ra];
        rot_index = ra;
      } else {
        const auto [pb, rb] = combo(h + 1);
        const double s = util::smoothstep((ph - hold_ + 1.0) / (transition_ + 1.0));
        pose = interpolate(poses_[pa], poses_[pb], s);
        render_rot = rotations_[ra] * (1 - s) + rotations_[rb] * s;
        rot_index = s < 0.5 ? ra : rb;
        rot = rotations_[rot_index];  // nominal rotation reported; the rendered one is interpolated
        transition = true;
      }
    }

    // Tremor: small joint-angle and orientation jitter every frame.
    const HandPose jittered = util::with_tremor(pose, rng);
    const cv::Vec4d m = motion(tsec);
    const cv::Vec3d wob = wobble(tsec);
    double jit[6];
    for (double& j : jit) j = rnd::normal(rng);  // drawn in a fixed order
    HandTransform where;
    where.R = rotation_xyz_deg(render_rot[0] + wob[0] + 0.4 * jit[0], render_rot[1] + wob[1] + 0.4 * jit[1],
                               render_rot[2] + wob[2] + 0.4 * jit[2]);
    where.t = place(m) + cv::Vec3d(0.6 * jit[3], 0.6 * jit[4], 0.8 * jit[5]);

    // Lighting.
    Lighting light;
    if (sw_.drift) {
      light.direction = {-0.35 + 0.3 * std::sin(kTwoPi * tsec / 23 + 1.0),
                         -0.55 + 0.2 * std::sin(kTwoPi * tsec / 17 + 2.0), -0.75};
      const double warm = 0.07 * std::sin(kTwoPi * tsec / 29 + 0.5);
      light.tint = {1 - warm, 1, 1 + warm};
      light.ambient = 0.38 + 0.06 * std::sin(kTwoPi * tsec / 13 + 0.3);
    }
    raster_->set_lighting(light);

    // Background: the backdrop canvas panned slowly (the camera is hand-held-steady).
    const int mx = (canvas_.cols - opt_.size.width) / 2, my = (canvas_.rows - opt_.size.height) / 2;
    const int ox = mx + static_cast<int>(std::lround(mx * 0.8 * std::sin(kTwoPi * tsec / 31)));
    const int oy = my + static_cast<int>(std::lround(my * 0.8 * std::sin(kTwoPi * tsec / 37 + 1)));
    raster_->clear(target_, canvas_(cv::Rect(ox, oy, opt_.size.width, opt_.size.height)));
    if (sw_.blur) target_.color.copyTo(still_);

    const PosedHand hand = model_.pose(jittered, where, true);
    draw_hand(*raster_, target_, hand, look_, 1);

    // Truth from the geometry and the label buffer (before blur and noise).
    nlohmann::json truth = make_truth(hand, pose, rot, rot_index, transition);

    // Motion blur from the palm's image velocity (shutter open ~60% of the frame time).
    double blur_px = 0;
    if (sw_.blur) {
      const cv::Point2d now = cam_.project(cv::Point3d(place(m))),
                        before = cam_.project(cv::Point3d(place(motion(tsec - 1 / fps()))));
      const cv::Point2d v = now - before;
      blur_px = 0.6 * std::hypot(v.x, v.y);
      motion_blur(target_.color, still_, target_.label, v, blur_px);
    }
    ImagingParams img = drifting_imaging(opt_.seed, tsec, sw_.drift_level, sw_.noise);
    img.jpeg_quality = sw_.jpeg;
    imager_->apply(target_.color, with_controls(img, controls()), rng());
    nlohmann::json lighting = img.to_json();
    lighting["light_direction"] = {light.direction[0], light.direction[1], light.direction[2]};
    lighting["ambient"] = light.ambient;
    lighting["tint"] = {light.tint[0], light.tint[1], light.tint[2]};
    lighting["motion_blur_px"] = blur_px;
    if (sw_.drift_level >= 2) {
      lighting["kelvin"] = drift2_kelvin(opt_.seed, tsec);
      lighting["ev_step"] = drift2_ev(opt_.seed, tsec);
    }
    truth["lighting"] = lighting;

    out.kind = FrameKind::Color;
    out.color = target_.color.clone();
    out.truth = std::move(truth);
  }

 private:
  // Smooth hand path: image position (u, v) of the palm centre, distance z, as sums of sines
  // with seed-dependent phases; wide enough that the hand now and then reaches the edge.
  cv::Vec4d motion(double t) const {
    const double W = opt_.size.width, H = opt_.size.height;
    const double k = static_ ? 0.6 : 1.0;
    const double u =
        0.5 * W + k * W * (0.29 * std::sin(kTwoPi * t / 7.3 + ph_[0]) + 0.13 * std::sin(kTwoPi * t / 3.1 + ph_[1]));
    const double v =
        0.5 * H + k * H * (0.22 * std::sin(kTwoPi * t / 6.1 + ph_[2]) + 0.10 * std::sin(kTwoPi * t / 2.7 + ph_[3]));
    const double z = 500 + 150 * std::sin(kTwoPi * t / 9.7 + ph_[4]);
    return {u, v, z, 0};
  }
  cv::Vec3d wobble(double t) const {
    return {5 * std::sin(kTwoPi * t / 4.3 + ph_[5]), 6 * std::sin(kTwoPi * t / 5.9 + ph_[6]),
            6 * std::sin(kTwoPi * t / 6.7 + ph_[7])};
  }
  cv::Vec3d place(const cv::Vec4d& m) const {
    const double x = (m[0] - cam_.K(0, 2)) / cam_.fx(), y = (m[1] - cam_.K(1, 2)) / cam_.fy();
    return {x * m[2], y * m[2], m[2]};
  }

  void build_backdrop() {
    std::mt19937_64 g(opt_.seed * 0x2545F4914F6CDD1Dull + 0xB00);
    for (double& p : ph_) p = kTwoPi * rnd::u01(g);
    const auto& photos = glove_background_photos();
    const cv::Mat photo = load_photo(photos[static_cast<size_t>(g() % photos.size())]);
    const cv::Size canvas_size(opt_.size.width + opt_.size.width / 8, opt_.size.height + opt_.size.height / 8);
    canvas_ = photo_backdrop(photo, canvas_size, g);
    if (sw_.clutter) {
      std::vector<cv::Vec3b> glove_like;
      for (const auto& c : palette_) glove_like.push_back(c.bgr);
      // The same clutter in the field of view at every resolution (a sharper camera sees the
      // same desk): as many objects, at the same places, as the canvas of a 640-px-wide frame
      // of this aspect would hold; their sizes follow the width.
      const double to640 = 640.0 / opt_.size.width;
      const cv::Size grid(std::max(1, static_cast<int>(std::lround(canvas_size.width * to640))),
                          std::max(1, static_cast<int>(std::lround(canvas_size.height * to640))));
      const double area = grid.area() / (640.0 * 480.0);
      add_colour_clutter(canvas_, glove_like, static_cast<int>(std::lround(12 * area)), g, grid);
      add_colour_clutter(canvas_, {{235, 238, 240}, {205, 210, 212}}, static_cast<int>(std::lround(3 * area)), g,
                         grid);  // paper, cloth
      add_colour_clutter(canvas_, {{60, 60, 60}, {120, 110, 100}, {40, 70, 110}},
                         static_cast<int>(std::lround(4 * area)), g, grid);
    }
  }

  nlohmann::json make_truth(const PosedHand& hand, const HandPose& pose, const cv::Vec3d& rot, int rot_index,
                            bool transition) {
    const int W = opt_.size.width, H = opt_.size.height;
    const int n = static_cast<int>(palette_.size());
    std::vector<double> sx(n, 0), sy(n, 0), sxx(n, 0), sxy(n, 0), syy(n, 0);
    std::vector<int64_t> cnt(n, 0);
    int64_t hand_pixels = 0;
    bool edge = false;
    int x0 = W, y0 = H, x1 = -1, y1 = -1;
    for (int y = 0; y < H; ++y) {
      const auto* l = target_.label.ptr<uint8_t>(y);
      for (int x = 0; x < W; ++x) {
        if (!l[x] || l[x] == 1 + kPartForearm) continue;  // the hand proper: glove, not sleeve/forearm
        ++hand_pixels;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        if (x == 0 || y == 0 || x == W - 1 || y == H - 1) edge = true;  // (the forearm may leave the image)
        const int p = l[x] - 1 - kLabelPatch;
        if (p >= 0 && p < n) {
          ++cnt[p], sx[p] += x, sy[p] += y;
          sxx[p] += double(x) * x, sxy[p] += double(x) * y, syy[p] += double(y) * y;
        }
      }
    }
    bool in_frame = true;
    nlohmann::json h = util::hand_truth(cam_, opt_.size, hand, in_frame);
    nlohmann::json patches = nlohmann::json::array();
    for (int i = 0; i < n; ++i) {
      nlohmann::json p = {
          {"color", i}, {"name", palette_[i].name}, {"site", glove_patch_sites()[i]}, {"pixels", cnt[i]}};
      p["centroid"] = cnt[i] ? nlohmann::json{sx[i] / cnt[i], sy[i] / cnt[i]} : nlohmann::json(nullptr);
      // The patch's covariance [xx, xy, yy] (px^2): its shape, which a turned surface flattens.
      if (cnt[i]) {
        const double mx = sx[i] / cnt[i], my = sy[i] / cnt[i];
        p["covariance"] = {sxx[i] / cnt[i] - mx * mx, sxy[i] / cnt[i] - mx * my, syy[i] / cnt[i] - my * my};
      } else {
        p["covariance"] = nullptr;
      }
      patches.push_back(p);
    }
    const cv::Point2d up = cam_.project(hand.keypoints[9]) - cam_.project(hand.keypoints[0]);
    h["angle"] = std::atan2(up.x, -up.y) * 180.0 / CV_PI;
    h["patches"] = patches;
    h["pixels"] = hand_pixels;
    h["bbox"] = hand_pixels ? nlohmann::json{x0, y0, x1 - x0 + 1, y1 - y0 + 1} : nlohmann::json(nullptr);
    return {{"scene", kScene},
            {"pose", pose.name},
            {"rotation", {rot[0], rot[1], rot[2]}},
            {"rotation_index", rot_index},
            {"transition", transition},
            {"subject", subject_id_},
            {"hand", h},
            {"in_frame", in_frame},
            {"touches_edge", edge || !in_frame}};
  }

  SceneOptions opt_;
  CameraModel cam_;
  std::optional<Rasterizer> raster_;  // built after the options are checked (bad options fail fast)
  std::optional<Imager> imager_;
  std::vector<GloveColor> palette_;
  HandAppearance look_;
  std::vector<HandPose> poses_;
  std::vector<cv::Vec3d> rotations_;
  bool static_ = false;
  util::ImagingSwitches sw_;
  int hold_ = 8, transition_ = 4, subject_id_ = 1;
  HandModel model_;
  double ph_[8]{};
  cv::Mat canvas_, still_;
  RenderTarget target_;
};
}  // namespace

std::unique_ptr<Scene> make_glove_scene(const SceneOptions& o) { return std::make_unique<GloveScene>(o); }

}  // namespace handsight::sim
