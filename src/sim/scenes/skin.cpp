// sim:skin — one or two bare hands (several skin tones, subjects, left and right) posing over
// real photos (opencv-doc) with wood panels and skin-coloured distractors, seen by a drifting
// webcam. Every `segment` frames a new person (tone, hand size, sleeves) and a new backdrop.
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

namespace {
constexpr double kTwoPi = 6.283185307179586;
constexpr const char* kScene = "skin";

struct Person {
  int tone = 0;
  int subject = 1;
  bool bare_arms = false;
  cv::Vec3b sleeve{90, 70, 60};
  HandSide single_side = HandSide::Right;
  double ph[24]{};
};

class SkinScene final : public Scene {
 public:
  explicit SkinScene(const SceneOptions& o) : opt_(o), cam_(util::webcam(o.size)) {
    const SourceSpec& s = o.spec;
    util::check_options(s, {"pose", "poses", "hands", "tone", "subject", "clutter", "drift", "noise", "blur", "jpeg",
                            "hold", "transition", "segment"});
    if (s.options.count("pose") && s.options.count("poses"))
      throw InputError("sim:skin: give either pose=NAME or poses=a,b,c, not both");
    if (s.options.count("pose"))
      poses_.push_back(hand_pose(s.option("pose", "")));
    else
      for (const auto& n : s.options.count("poses") ? util::split(s.option("poses", ""), ',') : hand_pose_names())
        poses_.push_back(hand_pose(n));
    hands_ = util::integer(s, "hands", 2, 1, 2);
    tone_ = util::integer(s, "tone", -1, -1, static_cast<int>(skin_tones().size()) - 1);
    subject_ = util::integer(s, "subject", -1, -1, 1000000);
    sw_ = util::imaging_switches(s);
    hold_ = util::integer(s, "hold", 10, 1, 10000);
    transition_ = util::integer(s, "transition", 5, 0, 10000);
    segment_ = util::integer(s, "segment", 150, 1, 1000000000);
    (void)load_photo(skin_background_photos()[0]);  // fail early (SourceError) if the photos are missing
    raster_.emplace(cam_);
    imager_.emplace(o.seed ^ 0x5C1Eull);
  }

  FrameKind kind() const override { return FrameKind::Color; }
  void write_camera(cv::FileStorage& fs) const override {
    cam_.write(fs);
    fs << "skin_tones"
       << "[";
    for (const auto& t : skin_tones())
      fs << "{"
         << "name" << t.name << "bgr" << std::vector<int>{t.bgr[0], t.bgr[1], t.bgr[2]} << "}";
    fs << "]";
  }

  void render(int64_t index, Frame& out) override {
    std::mt19937_64 rng(frame_seed(opt_.seed, index));
    const double tsec = index / fps();
    const int64_t seg = index / segment_;
    prepare_segment(seg);
    const Person& who = person_;

    Lighting light;
    if (sw_.drift) {
      light.direction = {-0.3 + 0.35 * std::sin(kTwoPi * tsec / 21 + who.ph[20]),
                         -0.5 + 0.25 * std::sin(kTwoPi * tsec / 15 + who.ph[21]), -0.75};
      const double warm = 0.08 * std::sin(kTwoPi * tsec / 27 + who.ph[22]);
      light.tint = {1 - warm, 1, 1 + warm};
    }
    raster_->set_lighting(light);
    raster_->clear(target_, canvas_);

    nlohmann::json hands = nlohmann::json::array();
    for (int h = 0; h < hands_; ++h) {
      const HandSide side = hands_ == 1 ? who.single_side : (h == 0 ? HandSide::Right : HandSide::Left);
      const HandModel model(HandSubject::make(who.subject, side));
      // Pose schedule, each hand with its own phase through the pose list.
      const int period = hold_ + transition_;
      const int64_t local = index + h * (period * 3 + period / 2);
      const int64_t k = local / period;
      const int ph = static_cast<int>(local % period);
      const int P = static_cast<int>(poses_.size());
      const int pa = static_cast<int>((k * 7 + h * 3 + seg * 5) % P),
                pb = static_cast<int>(((k + 1) * 7 + h * 3 + seg * 5) % P);
      bool transition = false;
      HandPose pose = poses_[pa];
      if (P > 1 && ph >= hold_) {
        pose = interpolate(poses_[pa], poses_[pb], util::smoothstep((ph - hold_ + 1.0) / (transition_ + 1.0)));
        transition = true;
      }
      const HandPose jittered = util::with_tremor(pose, rng);

      const HandTransform where = placement(h, side, tsec, who);
      const PosedHand posed = model.pose(jittered, where, true);
      HandAppearance look = HandAppearance::skin(who.tone);
      look.bare_forearm = who.bare_arms;
      look.sleeve = who.sleeve;
      if (sw_.blur) target_.color.copyTo(still_);
      const int base = 1 + kLabelsPerHand * h;
      draw_hand(*raster_, target_, posed, look, base);

      double blur_px = 0;
      if (sw_.blur) {
        const HandTransform before = placement(h, side, tsec - 1 / fps(), who);
        const cv::Point2d v = cam_.project(posed.palm_center) - cam_.project(cv::Point3d(before.t));
        blur_px = 0.6 * std::hypot(v.x, v.y);
        motion_blur(target_.color, still_, hand_mask(target_.label, base), v, blur_px);
      }
      hands.push_back(hand_truth(posed, pose, transition, base, blur_px));
    }
    // Visible pixel counts after both hands are drawn (one may cover the other); the hand
    // proper, without the forearm (counted apart as arm_pixels).
    for (int h = 0; h < hands_; ++h) {
      const int base = 1 + kLabelsPerHand * h;
      const cv::Mat hand = hand_mask(target_.label, base, false);
      hands[h]["pixels"] = cv::countNonZero(hand);
      hands[h]["arm_pixels"] = cv::countNonZero(hand_mask(target_.label, base)) - hands[h]["pixels"].get<int>();
      const cv::Rect bb = cv::boundingRect(hand);
      hands[h]["bbox"] = bb.empty() ? nlohmann::json(nullptr) : nlohmann::json{bb.x, bb.y, bb.width, bb.height};
    }

    ImagingParams img = drifting_imaging(opt_.seed, tsec, sw_.drift, sw_.noise);
    img.jpeg_quality = sw_.jpeg;
    imager_->apply(target_.color, with_controls(img, controls()), rng());
    nlohmann::json lighting = img.to_json();
    lighting["light_direction"] = {light.direction[0], light.direction[1], light.direction[2]};
    lighting["tint"] = {light.tint[0], light.tint[1], light.tint[2]};

    out.kind = FrameKind::Color;
    out.color = target_.color.clone();
    out.truth = {{"scene", kScene},
                 {"hands", hands},
                 {"person",
                  {{"tone", skin_tones()[who.tone].name},
                   {"tone_index", who.tone},
                   {"subject", who.subject},
                   {"bare_arms", who.bare_arms}}},
                 {"background", photo_name_},
                 {"lighting", lighting}};
  }

 private:
  // Each hand on its own smooth path: right hand on the image's left half (the person faces
  // the camera), left hand on the right half; one hand alone roams the whole width.
  HandTransform placement(int h, HandSide side, double t, const Person& p) const {
    const double W = opt_.size.width, H = opt_.size.height;
    const double* ph = p.ph + 8 * h;
    const double centre = hands_ == 1 ? 0.5 : (side == HandSide::Right ? 0.3 : 0.7);
    const double spread = hands_ == 1 ? 0.3 : 0.12;
    const double u =
        W * (centre + spread * std::sin(kTwoPi * t / 6.7 + ph[0]) + 0.06 * std::sin(kTwoPi * t / 2.9 + ph[1]));
    const double v = H * (0.5 + 0.2 * std::sin(kTwoPi * t / 5.3 + ph[2]) + 0.06 * std::sin(kTwoPi * t / 2.3 + ph[3]));
    const double z = 540 + 140 * std::sin(kTwoPi * t / 8.9 + ph[4]);
    const double x = (u - cam_.K(0, 2)) / cam_.fx(), y = (v - cam_.K(1, 2)) / cam_.fy();
    HandTransform w;
    const double roll = (side == HandSide::Right ? -12 : 12) + 25 * std::sin(kTwoPi * t / 7.1 + ph[5]);
    w.R = rotation_xyz_deg(20 * std::sin(kTwoPi * t / 6.3 + ph[6]), 45 * std::sin(kTwoPi * t / 9.1 + ph[7]), roll);
    w.t = {x * z, y * z, z};
    return w;
  }

  nlohmann::json hand_truth(const PosedHand& hand, const HandPose& pose, bool transition, int base,
                            double blur_px) const {
    bool in_frame = true;
    nlohmann::json h = util::hand_truth(cam_, opt_.size, hand, in_frame);
    h["pose"] = pose.name;
    h["transition"] = transition;
    h["in_frame"] = in_frame;
    h["label_base"] = base;
    h["motion_blur_px"] = blur_px;
    return h;
  }

  // Person and backdrop of segment `seg` (cached: consecutive frames share them).
  void prepare_segment(int64_t seg) {
    if (seg == segment_cached_) return;
    segment_cached_ = seg;
    std::mt19937_64 g(frame_seed(opt_.seed ^ 0x5EC7ull, seg));
    Person p;
    p.tone = tone_ >= 0 ? tone_ : rnd::integer(g, 0, static_cast<int>(skin_tones().size()) - 1);
    p.subject = subject_ >= 0 ? subject_ : rnd::integer(g, 1, 40);
    p.bare_arms = rnd::chance(g, 0.5);
    const cv::Vec3b sleeves[] = {{90, 70, 60},  {40, 40, 40},    {140, 90, 40},
                                 {60, 60, 150}, {170, 170, 170}, {50, 110, 60}};
    p.sleeve = sleeves[rnd::integer(g, 0, 5)];
    p.single_side = rnd::chance(g, 0.5) ? HandSide::Right : HandSide::Left;
    for (double& v : p.ph) v = kTwoPi * rnd::u01(g);
    person_ = p;

    const auto& photos = skin_background_photos();
    photo_name_ = photos[static_cast<size_t>(g() % photos.size())];
    canvas_ = photo_backdrop(load_photo(photo_name_), opt_.size, g);
    if (sw_.clutter) {
      const int W = opt_.size.width, H = opt_.size.height;
      // A wooden table top along the bottom, and a wooden panel (a door, a shelf) somewhere.
      const int table = static_cast<int>(H * rnd::uniform(g, 0.18, 0.35));
      draw_wood(canvas_, cv::Rect(0, H - table, W, table), g);
      const int pw = static_cast<int>(W * rnd::uniform(g, 0.12, 0.3)),
                phh = static_cast<int>(H * rnd::uniform(g, 0.3, 0.7));
      const int py = rnd::integer(g, 0, H - phh), px = rnd::integer(g, 0, W - pw);
      draw_wood(canvas_, cv::Rect(px, py, pw, phh), g);
      add_skin_clutter(canvas_, rnd::integer(g, 3, 6), g);
      add_colour_clutter(canvas_, {{60, 90, 160}, {90, 120, 200}, {40, 60, 110}, {200, 200, 200}},
                         rnd::integer(g, 3, 7), g);
    }
  }

  SceneOptions opt_;
  CameraModel cam_;
  std::optional<Rasterizer> raster_;  // built after the options are checked (bad options fail fast)
  std::optional<Imager> imager_;
  std::vector<HandPose> poses_;
  int hands_ = 2, tone_ = -1, subject_ = -1, hold_ = 10, transition_ = 5, segment_ = 150;
  util::ImagingSwitches sw_;
  int64_t segment_cached_ = -1;
  Person person_;
  std::string photo_name_;
  cv::Mat canvas_, still_;
  RenderTarget target_;
};
}  // namespace

std::unique_ptr<Scene> make_skin_scene(const SceneOptions& o) { return std::make_unique<SkinScene>(o); }

}  // namespace handsight::sim
