// sim:desk — seed 003 (augmented desk): a stereo rig with slight toe-in looking down at a
// bright horizontal screen; a right hand points, hovers and taps with the index fingertip;
// with circles=1 the 9 calibration circles are shown one after another (seed 003 §3.3).
// World = left camera frame, mm.
// The accuracy experiment of seed 003 §5 (Table 1) is replayed with targets=X,Y;X,Y;... (the
// hand visits these screen points in order, cyclically, instead of random ones), hold_frames=N
// (frames the tip stays at each target) and hold_height_mm=H (the tip's height above the screen
// while it stays; the default 3.5 mm is the finger pad resting on the glass). content=plain
// shows only the bright desktop gradient, content=windows (default) adds windows with dark title
// bars, text lines, icons and a graph (seed 003 §6.2: dark picture parts are the hard case).
// drags=1 makes every second segment a drag-and-drop: press at the previous target, move to the
// next one touching the screen, rest, lift (seed 003: "tap-and-move of the index finger").
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "../engine/random.hpp"
#include "factories.hpp"
#include "handsight/core/error.hpp"
#include "handsight/sim/engine/backgrounds.hpp"
#include "handsight/sim/engine/body.hpp"
#include "handsight/sim/engine/projector.hpp"
#include "handsight/sim/engine/rig_camera.hpp"
#include "scene_util.hpp"

namespace handsight::sim {

namespace {

constexpr double kTouchMm = 40;     // seed 003 §5: press-down threshold 4 cm
constexpr double kSegment = 3.0;    // s: one target's glide, tap and lift (random targets)
constexpr double kContactMm = 3.5;  // the index tip's keypoint when the pad rests on the screen

class DeskScene final : public Scene {
 public:
  explicit DeskScene(const SceneOptions& o) : opt_(o) {
    circles_ = util::integer(o.spec, "circles", 0, 0, 1) == 1;
    show_hand_ = util::integer(o.spec, "hand", circles_ ? 0 : 1, 0, 1) == 1;
    circle_frames_ = util::integer(o.spec, "circle_frames", 10, 1, 1000);
    const double baseline = util::number(o.spec, "baseline", 120, 40, 400);
    const int sw = util::integer(o.spec, "screen_width", 1024, 64, 4096),
              sh = util::integer(o.spec, "screen_height", 768, 48, 4096);
    util::check_options(o.spec,
                        {"circles", "hand", "circle_frames", "baseline", "screen_width", "screen_height", "skin",
                         "noise", "gain", "jpeg", "targets", "hold_frames", "hold_height_mm", "content", "drags"});
    drags_ = util::flag(o.spec, "drags", false);
    targets_ = parse_targets(o.spec, {sw, sh});
    hold_s_ = o.spec.option("hold_frames", "").empty() ? 0.13 * kSegment
                                                       : util::integer(o.spec, "hold_frames", 12, 1, 100000) / fps();
    hold_height_ = util::number(o.spec, "hold_height_mm", kContactMm, 0, 300);
    const std::string content = o.spec.option("content", "windows");
    if (content != "windows" && content != "plain") util::bad_option(o.spec, "content", "plain or windows");
    sensor_ = util::rig_sensor(o.spec, 2.0);
    look_ = HandAppearance::skin(util::skin_tone_option(o.spec, o.seed));
    model_ = HandModel(HandSubject::make(static_cast<int>(o.seed % 10), HandSide::Right));

    // Desk frame D: screen in z = 0, x right, y away from the rig, z up; screen 640 x 480 mm.
    // The rig stands at the near edge, 650 mm up; both cameras aim at the screen centre,
    // which gives the slight toe-in of seed 003 (about 4 degrees each at this distance).
    const cv::Vec3d rig_centre(0, -600, 650), aim(0, 30, 0), up(0, 0, 1);
    StereoRig rig = make_stereo_rig(o.size, 58, baseline, 0, static_cast<int>(o.seed));
    const cv::Vec3d Cl = rig_centre + cv::Vec3d(-baseline / 2, 0, 0), Cr = rig_centre + cv::Vec3d(baseline / 2, 0, 0);
    const cv::Matx33d Rl = look_rotation(aim - Cl, up), Rr = look_rotation(aim - Cr, up);  // camera -> desk
    rig.R = Rr.t() * Rl;
    rig.T = Rr.t() * (Cl - Cr);
    rig_ = rig;
    toe_in_deg_ = std::acos(std::clamp(Rl.col(2).dot(Rr.col(2)), -1.0, 1.0)) * 90 / CV_PI;  // half the vergence
    left_from_desk_ = RigidPose{Rl, Cl}.inverse();
    const double mm_w = 640, mm_h = 480;
    // Screen rows run along +x, columns towards the user (-y): the screen's top edge is far.
    const cv::Point3d centre = left_from_desk_.apply(cv::Point3d(0, 0, 0));
    screen_ = make_screen({sw, sh}, centre, left_from_desk_.R * cv::Vec3d(1, 0, 0),
                          left_from_desk_.R * cv::Vec3d(0, -1, 0), mm_w, mm_h);
    desk_up_ = left_from_desk_.R * cv::Vec3d(0, 0, 1);
    // While calibrating, `calibrate screen`'s full-screen window covers the desktop: a plain
    // light picture (235 grey, as its --pattern pictures) under the circles, so no window edge
    // or title bar changes under a circle and pulls its centroid.
    content_ = circles_ ? cv::Mat(screen_.pixels, CV_8UC3, cv::Scalar(235, 235, 235))
                        : make_screen_content(screen_.pixels, o.seed, content == "windows");
    desk_photo_ = load_photo("stuff.jpg");

    cams_[0].init(rig_.left, RigidPose{}, o.seed * 2 + 11);
    cams_[1].init(rig_.right, right_from_left(rig_), o.seed * 2 + 12);
    Lighting room;  // a dim room: the screen glows, the hand is much darker (seed 003 §4)
    room.ambient = 0.28;
    room.diffuse = 0.45;
    for (auto& c : cams_) {
      room.direction = c.from_world.R * desk_up_ + cv::Vec3d(0.2, 0, 0);
      c.set_lighting(room);
      prepare_camera(c);
    }
  }

  FrameKind kind() const override { return FrameKind::Stereo; }

  void render(int64_t index, Frame& out) override {
    // Screen picture of this frame.
    content_.copyTo(picture_);
    nlohmann::json circle = nullptr;
    if (circles_) {
      const int64_t slot = (index / circle_frames_) % 10;  // slot 0: no circle (background)
      if (slot > 0) {
        const int i = static_cast<int>(slot - 1);
        const cv::Point2d c = calibration_circles(screen_.pixels)[static_cast<size_t>(i)];
        const double r = screen_.pixels.width * 0.022;
        cv::circle(picture_, cv::Point(cvRound(c.x * 16), cvRound(c.y * 16)), cvRound(r * 16), cv::Scalar(40, 20, 20),
                   cv::FILLED, cv::LINE_AA, 4);
        const cv::Point3d X = screen_.point(c.x, c.y);
        circle = {{"index", i},
                  {"screen", jxy(c)},
                  {"radius_px", r},
                  {"world", jxyz(X)},
                  {"left", jxy(cams_[0].project_world(X))},
                  {"right", jxy(cams_[1].project_world(X))}};
      }
    }
    const Motion m = motion_at(index), prev = motion_at(index - 1);
    std::optional<PosedHand> hand;
    if (show_hand_) hand = model_.pose(m.pose, m.where, true);
    for (int c = 0; c < 2; ++c) {
      RigCamera& cam = cams_[c];
      cam.begin();
      // The screen glows with the picture (rear projection: no light falls on the hand).
      cv::remap(picture_, cam.target.color, maps_u_[c], maps_v_[c], cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
      if (hand)
        cam.draw_moving_hand(transformed(*hand, cam.from_world), look_,
                             (cam.project_world(m.tip) - cam.project_world(prev.tip)) * 0.5);
      cam.finish(with_controls(sensor_.at(opt_.seed, c, index / fps()), controls()), frame_seed(opt_.seed, index));
    }
    out.kind = FrameKind::Stereo;
    out.color = cams_[0].target.color.clone();
    out.right = cams_[1].target.color.clone();

    nlohmann::json screen = screen_.to_json();
    nlohmann::json cl = nlohmann::json::array(), cr = nlohmann::json::array();
    for (const auto& k : screen_.corners()) {
      cl.push_back(jxy(cams_[0].project_world(k)));
      cr.push_back(jxy(cams_[1].project_world(k)));
    }
    screen["corners_left"] = cl;
    screen["corners_right"] = cr;
    nlohmann::json tip = nullptr, hand_json = nullptr;
    if (hand) {
      const cv::Point3d X = hand->keypoints[8];
      const double d = screen_.distance(X);
      tip = {{"world", jxyz(X)},
             {"left", jxy(cams_[0].project_world(X))},
             {"right", jxy(cams_[1].project_world(X))},
             {"visible_left", cams_[0].sees(X, 10)},
             {"visible_right", cams_[1].sees(X, 10)},
             {"screen", jxy(screen_.to_screen(X))},
             {"distance_mm", d},
             {"touch", d < kTouchMm},
             {"phase", m.phase},
             {"target", m.target},
             {"target_screen", jxy(m.target_screen)}};
      hand_json = {{"side", "right"}, {"pose", m.pose.name}, {"keypoints3d", keypoints_json(*hand)}};
    }
    out.truth = {{"scene", "desk"},   {"screen", screen}, {"fingertip", tip},
                 {"hand", hand_json}, {"circle", circle}, {"touch_threshold_mm", kTouchMm}};
  }

  void write_camera(cv::FileStorage& fs) const override {
    rig_.write(fs);
    fs << "world_frame"
       << "left camera, mm";
    fs << "toe_in_deg" << toe_in_deg_;
    screen_.write(fs, "screen_");
  }

 private:
  struct Motion {
    HandPose pose;
    HandTransform where;
    cv::Point3d tip;
    std::string phase;
    int target = -1;  ///< index into targets_ (-1: random targets)
    cv::Point2d target_screen{0, 0};
  };

  // Per camera: where each pixel meets the screen (screen pixels), and the static desk.
  void prepare_camera(RigCamera& c) {
    const int i = &c == &cams_[0] ? 0 : 1;
    const cv::Point3d o = c.from_world.apply(screen_.origin);
    const PlaneMap pm = map_plane(c.raster(), o, c.from_world.R * screen_.axis_u, c.from_world.R * screen_.axis_v);
    maps_u_[i] = pm.u;
    maps_v_[i] = pm.v;
    c.bg_z = pm.z.clone();
    c.bg_color.create(c.size(), CV_8UC3);
    c.bg_label = cv::Mat::zeros(c.size(), CV_8UC1);
    const double W = screen_.pixels.width, H = screen_.pixels.height;
    for (int y = 0; y < c.size().height; ++y) {
      const float* u = pm.u.ptr<float>(y);
      const float* v = pm.v.ptr<float>(y);
      auto* col = c.bg_color.ptr<cv::Vec3b>(y);
      auto* lab = c.bg_label.ptr<uchar>(y);
      for (int x = 0; x < c.size().width; ++x) {
        const bool on_desk = u[x] > -0.6 * W && u[x] < 1.6 * W && v[x] > -0.5 * H && v[x] < 1.9 * H;
        if (u[x] >= 0 && u[x] < W && v[x] >= 0 && v[x] < H) {
          lab[x] = kLabelScreen;
          col[x] = cv::Vec3b(0, 0, 0);
        } else if (on_desk) {  // the desk top (a photo of a wooden desk with things on it), dim
          const cv::Vec3f p = sample_bilinear(desk_photo_, (u[x] + 0.6 * W) / (2.2 * W) * (desk_photo_.cols - 1),
                                              (v[x] + 0.5 * H) / (2.4 * H) * (desk_photo_.rows - 1));
          col[x] = cv::Vec3b(cv::saturate_cast<uchar>(p[0] * 0.3), cv::saturate_cast<uchar>(p[1] * 0.3),
                             cv::saturate_cast<uchar>(p[2] * 0.3));
        } else {  // the room beyond
          col[x] = cv::Vec3b(22, 22, 24);
          c.bg_z.at<float>(y, x) = 0;
        }
      }
    }
  }

  // "X,Y;X,Y;..." -> screen points (empty when the option is absent: random targets).
  static std::vector<cv::Point2d> parse_targets(const SourceSpec& spec, cv::Size screen) {
    std::vector<cv::Point2d> t;
    const std::string text = spec.option("targets", "");
    size_t at = 0;
    while (at < text.size()) {
      const size_t end = std::min(text.find(';', at), text.size());
      const std::string item = text.substr(at, end - at);
      double x = 0, y = 0;
      char tail = 0;
      if (std::sscanf(item.c_str(), "%lf,%lf%c", &x, &y, &tail) != 2 || x < 0 || y < 0 || x > screen.width ||
          y > screen.height)
        util::bad_option(spec, "targets",
                         cv::format("X,Y;X,Y;... screen points inside %dx%d ('%s' is not)", screen.width, screen.height,
                                    item.c_str()));
      t.emplace_back(x, y);
      at = end + 1;
    }
    return t;
  }

  // The pointing hand: one segment per target: glide at hover height to it (1.35 s), descend
  // (0.51 s), stay at hold_height_mm for the hold time (0.39 s unless hold_frames), lift (0.75 s).
  Motion motion_at(int64_t index) const {
    const double t = std::max<int64_t>(index, 0) / fps();
    constexpr double kMove = 0.45 * kSegment, kDescend = 0.17 * kSegment, kLift = 0.25 * kSegment;
    const double seg = kMove + kDescend + hold_s_ + kLift;
    const auto k = static_cast<int64_t>(std::floor(t / seg));
    const double ts = t - k * seg;  // time within the segment
    // Index of segment kk's target in the targets option (kk may be -1).
    auto target_index = [&](int64_t kk) {
      const auto n = static_cast<int64_t>(targets_.size());
      return static_cast<int>(((kk % n) + n) % n);
    };
    auto target = [&](int64_t kk) {
      if (!targets_.empty()) return targets_[static_cast<size_t>(target_index(kk))];
      const uint64_t h = frame_seed(opt_.seed * 977 + 5, kk);
      return cv::Point2d(screen_.pixels.width * (0.15 + 0.7 * ((h & 0xFFFF) / 65535.0)),
                         screen_.pixels.height * (0.15 + 0.7 * (((h >> 16) & 0xFFFF) / 65535.0)));
    };
    const cv::Point2d a = target(k - 1), b = target(k);
    const double hover = 60 + 50 * (0.5 + 0.5 * rnd::smooth_noise(opt_.seed ^ 77, t * 0.7));
    const double contact = hold_height_;
    cv::Point2d uv = b;
    double height = contact;
    std::string phase;
    auto ease = [](double x) { return 0.5 - 0.5 * std::cos(std::clamp(x, 0.0, 1.0) * CV_PI); };
    // Both scripts reach b touching after kMove + kDescend, rest there hold_s_ and lift; before
    // that a tap moves to b hovering and comes down, a drag (drags=1, every other segment)
    // comes down at a and moves to b touching.
    const double reach = kMove + kDescend;
    if (ts >= reach + hold_s_) {
      height = contact + (hover - contact) * ease((ts - reach - hold_s_) / kLift);
      phase = "lift";
    } else if (ts >= reach) {
      phase = "touch";
    } else if (drags_ && k % 2 == 1) {
      if (ts < kDescend) {
        uv = a;
        height = hover + (contact - hover) * ease(ts / kDescend);
        phase = "descend";
      } else {
        uv = a + (b - a) * ease((ts - kDescend) / kMove);
        phase = "drag";
      }
    } else if (ts < kMove) {
      uv = a + (b - a) * ease(ts / kMove);
      height = hover;
      phase = "move";
    } else {
      height = hover + (contact - hover) * ease((ts - kMove) / kDescend);
      phase = "descend";
    }
    // Small tremor of a real hand.
    uv += cv::Point2d(2.5 * rnd::smooth_noise(opt_.seed ^ 91, t * 3), 2.5 * rnd::smooth_noise(opt_.seed ^ 92, t * 3));
    Motion m;
    m.phase = phase;
    m.target = targets_.empty() ? -1 : target_index(k);
    m.target_screen = b;
    m.pose = hand_pose("point");
    m.tip = to_point(to_vec(screen_.point(uv.x, uv.y)) + desk_up_ * height);
    // The hand comes from the right; the finger points left and down (desk frame), palm
    // down, so the rig sees the fingertip at the end of the finger.
    const cv::Vec3d f_desk =
        cv::normalize(cv::Vec3d(-0.8, 0.15 + 0.15 * rnd::smooth_noise(opt_.seed ^ 93, t * 0.5), -0.5));
    const cv::Matx33d R = left_from_desk_.R * hand_rotation(f_desk, cv::Vec3d(0, 0, -1));
    m.where = place_keypoint(model_, m.pose, R, m.tip, 8);
    return m;
  }

  SceneOptions opt_;
  bool circles_ = false, show_hand_ = true;
  int circle_frames_ = 10;
  std::vector<cv::Point2d> targets_;
  double hold_s_ = 0.39, hold_height_ = kContactMm;
  bool drags_ = false;
  util::RigSensor sensor_;
  HandAppearance look_;
  HandModel model_;
  StereoRig rig_;
  double toe_in_deg_ = 0;
  RigidPose left_from_desk_;
  ScreenPlane screen_;
  cv::Vec3d desk_up_;
  cv::Mat content_, picture_, desk_photo_;
  std::array<RigCamera, 2> cams_;
  std::array<cv::Mat, 2> maps_u_, maps_v_;
};

}  // namespace

std::unique_ptr<Scene> make_desk_scene(const SceneOptions& o) { return std::make_unique<DeskScene>(o); }

}  // namespace handsight::sim
