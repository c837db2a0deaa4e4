// sim:board — seed 002 (virtual smart board): a front projector throws a computer picture on
// a wall; a hand over it moves the cursor and makes left/right-click gestures.
//   variant=mono   one colour camera (seed 002 approach 1)
//   variant=stereo a stereo pair (approach 2: is the skin touching the picture?)
//   variant=ir     an IR camera: dark image, one bright LED on the fingertip, glove switches
//                  reported in the truth (approach 3)
// The projector lights the hand too (the picture falls on the skin) and the hand casts its
// shadow on the wall. World = (left) camera frame, mm.
#include <cmath>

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

constexpr double kTouchMm = 15;  // fingertip within 15 mm of the wall = touching

struct Gesture {
  const char* name;
  const char* pose;
  const char* sw;
};
constexpr Gesture kGestures[] = {
    {"move", "point", "none"}, {"left_click", "fist", "left"}, {"right_click", "open_palm", "right"}};

class BoardScene final : public Scene {
 public:
  explicit BoardScene(const SceneOptions& o) : opt_(o) {
    variant_ = o.spec.option("variant", "mono");
    mask_ = o.spec.option("mask", "0") == "1";
    if (variant_ != "mono" && variant_ != "stereo" && variant_ != "ir")
      throw InputError("sim:board: option 'variant=" + variant_ + "' must be mono, stereo or ir");
    const bool ir = variant_ == "ir";
    sensor_ = util::rig_sensor(o.spec, ir ? 1.5 : 2.0, ir ? 2.0 : 1.0);
    look_ = HandAppearance::skin(util::skin_tone_option(o.spec, o.seed));
    model_ = HandModel(HandSubject::make(static_cast<int>(o.seed % 10), HandSide::Right));
    const int pw = util::integer(o.spec, "screen_width", 1024, 64, 4096),
              ph = util::integer(o.spec, "screen_height", 768, 48, 4096);

    rig_ =
        make_stereo_rig(o.size, 56, util::number(o.spec, "baseline", 120, 40, 400), 1.0, static_cast<int>(o.seed) + 1);
    if (variant_ != "stereo") rig_.left.dist = {-0.07, 0.02, 0.0004, -0.0003, 0};
    // Wall 1.6 m ahead, turned a little; unit normal towards the camera.
    wall_n_ = cv::normalize(rig_rotation_deg(-4, 10, 0) * cv::Vec3d(0, 0, -1));
    wall_p_ = {40, 0, 1600};
    const cv::Vec4d wall(wall_n_[0], wall_n_[1], wall_n_[2], -wall_n_.dot(to_vec(wall_p_)));
    // Projector above and right of the camera, aimed at the wall.
    projector_.lens = CameraModel::from_hfov({pw, ph}, 36);
    const cv::Vec3d pc(260, -380, 120), aim(70, -40, 1600);
    projector_.cam_from_projector = {look_rotation(aim - pc, {0, -1, 0}), pc};
    for (int i = 0; i < 4; ++i) {
      const cv::Point2d uv(i == 1 || i == 2 ? pw : 0, i >= 2 ? ph : 0);
      corners3d_[i] = projector_.hit(uv, wall);
    }
    content_ = make_screen_content({pw, ph}, o.seed + 101);
    // The projector's view of the hand (for its shadow): a small pinhole image.
    shadow_cam_ = CameraModel::from_hfov({pw / 4, ph / 4}, 36);
    shadow_raster_.emplace(shadow_cam_);

    const int ncam = variant_ == "stereo" ? 2 : 1;
    for (int c = 0; c < ncam; ++c) {
      cams_[c].init(c == 0 ? rig_.left : rig_.right, c == 0 ? RigidPose{} : right_from_left(rig_), o.seed * 3 + c + 21);
      Lighting room;
      room.direction = cams_[c].from_world.R * cv::Vec3d(-0.3, -0.8, -0.5);
      room.ambient = 0.35;
      room.diffuse = 0.5;
      cams_[c].set_lighting(room);
      prepare_camera(c);
    }
  }

  FrameKind kind() const override { return variant_ == "stereo" ? FrameKind::Stereo : FrameKind::Color; }

  void render(int64_t index, Frame& out) override {
    const Motion m = motion_at(index), prev = motion_at(index - 1);
    std::optional<PosedHand> hand;
    if (m.present) hand = model_.pose(m.pose, m.where, true);
    // The hand as the projector sees it: its shadow on the wall.
    shadow_raster_->clear(shadow_);
    if (hand) {
      const PosedHand seen = transformed(*hand, projector_.cam_from_projector.inverse());
      draw_hand(*shadow_raster_, shadow_, seen, look_, 1);
      draw_arm_beyond(*shadow_raster_, shadow_, seen, look_.sleeve);
    }
    const bool ir = variant_ == "ir";
    const int ncam = variant_ == "stereo" ? 2 : 1;
    for (int c = 0; c < ncam; ++c) {
      RigCamera& cam = cams_[c];
      cam.begin();
      if (!ir) {
        // Wall = ambient-lit wall + projector light (picture, minus the hand's shadow).
        cv::remap(content_, light_, proj_u_[c], proj_v_[c], cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
        cv::remap(shadow_.label, shadow_mask_, shadow_u_[c], shadow_v_[c], cv::INTER_NEAREST, cv::BORDER_CONSTANT,
                  cv::Scalar(0));
        light_.setTo(cv::Scalar::all(0), shadow_mask_);
        cv::multiply(light_, albedo_[c], light_, 1.0 / 255 * 0.85);
        cv::add(cam.bg_color, light_, cam.target.color);
        if (hand)
          cam.draw_moving_hand(transformed(*hand, cam.from_world), look_,
                               (cam.project_world(m.tip) - cam.project_world(prev.tip)) * 0.5,
                               [&] { light_the_hand(cam); });
      } else {
        cam.target.color.setTo(cv::Scalar::all(10));
      }
      if (ir && hand) draw_led(cam, hand->keypoints[8]);
      cam.finish(with_controls(sensor_.at(opt_.seed, c, index / fps()), controls()), frame_seed(opt_.seed, index));
    }
    out.kind = kind();
    out.color = cams_[0].target.color.clone();
    if (ncam == 2) out.right = cams_[1].target.color.clone();

    auto corners_in = [&](int c) {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& k : corners3d_) a.push_back(jxy(cams_[c].project_world(k)));
      return a;
    };
    nlohmann::json corners3d = nlohmann::json::array();
    for (const auto& k : corners3d_) corners3d.push_back(jxyz(k));
    nlohmann::json hand_json = nullptr, led = nullptr;
    const char* gesture = m.present ? kGestures[m.gesture].name : "none";
    if (hand) {
      const cv::Point3d tip = hand->keypoints[8];
      const double d = wall_n_.dot(to_vec(tip) - to_vec(wall_p_));
      const cv::Point3d on_wall = to_point(to_vec(tip) - wall_n_ * d);
      const cv::Rect box = ir ? led_box_ : cams_[0].label_bounds(kLabelHandFirst, 32);
      hand_json = {{"bbox", {box.x, box.y, box.width, box.height}},
                   {"fingertip", jxy(cams_[0].project_world(tip))},
                   {"fingertip3d", jxyz(tip)},
                   {"screen", jxy(projector_.pixel_of(on_wall))},
                   {"touching", d < kTouchMm},
                   // The segment's hand rests on the wall: a click gesture made there is made at
                   // the picture even though a fist's curled fingertip lifts off it.
                   {"at_wall", m.at_wall},
                   {"distance_mm", d},
                   {"pose", m.pose.name},
                   {"keypoints3d", keypoints_json(*hand)}};
      if (ncam == 2) hand_json["fingertip_right"] = jxy(cams_[1].project_world(tip));
      led = {{"image", jxy(cams_[0].project_world(tip))},
             {"on", true},
             {"switch", kGestures[m.gesture].sw},
             {"visible", led_visible_}};
    } else {
      led = {{"image", nullptr}, {"on", false}, {"switch", "none"}, {"visible", false}};
    }
    out.truth = {{"scene", "board"},
                 {"variant", variant_},
                 {"corners", corners_in(0)},
                 {"corners3d", corners3d},
                 {"screen_size", {content_.cols, content_.rows}},
                 {"gesture", gesture},
                 {"hand", hand_json},
                 {"led", led},
                 {"touch_threshold_mm", kTouchMm}};
    if (ncam == 2) out.truth["corners_right"] = corners_in(1);
    if (mask_ && !ir) {
      // mask=1: the skin pixels of the (left) view as runs [y, x_begin, x_end) — for skin error
      // ratios and for training skin models.
      nlohmann::json runs = nlohmann::json::array();
      const cv::Mat& lab = cams_[0].target.label;
      // A sleeved forearm is cloth, not skin.
      auto skin = [&](uchar l) {
        return is_hand_label(l) && (look_.bare_forearm || (l - kLabelHandFirst) % 32 != kPartForearm);
      };
      for (int y = 0; y < lab.rows; ++y) {
        const uchar* l = lab.ptr<uchar>(y);
        for (int x = 0; x < lab.cols;) {
          if (!skin(l[x])) {
            ++x;
            continue;
          }
          const int x0 = x;
          while (x < lab.cols && skin(l[x])) ++x;
          runs.push_back({y, x0, x});
        }
      }
      out.truth["skin_runs"] = std::move(runs);
    }
  }

  void write_camera(cv::FileStorage& fs) const override {
    if (variant_ == "stereo") {
      rig_.write(fs);
    } else {
      rig_.left.write(fs);
    }
    fs << "world_frame"
       << "camera (left camera), mm";
    fs << "wall_plane" << cv::Mat(cv::Vec4d(wall_n_[0], wall_n_[1], wall_n_[2], -wall_n_.dot(to_vec(wall_p_))));
    projector_.lens.write(fs, "projector_");
    fs << "projector_R" << cv::Mat(projector_.cam_from_projector.R) << "projector_t"
       << cv::Mat(projector_.cam_from_projector.t);
    cv::Mat c(4, 3, CV_64F);
    for (int i = 0; i < 4; ++i) {
      c.at<double>(i, 0) = corners3d_[i].x;
      c.at<double>(i, 1) = corners3d_[i].y;
      c.at<double>(i, 2) = corners3d_[i].z;
    }
    fs << "picture_corners3d" << c;
  }

 private:
  struct Motion {
    bool present = true;
    int gesture = 0;
    HandPose pose;
    HandTransform where;
    cv::Point3d tip;
    bool at_wall = false;  ///< a touching segment: the hand rests on the wall
  };

  void prepare_camera(int c) {
    RigCamera& cam = cams_[c];
    const cv::Size s = cam.size();
    // Wall coordinates: any two in-plane axes (mm).
    const cv::Vec3d ax = cv::normalize(cv::Vec3d(0, 1, 0).cross(wall_n_)), ay = wall_n_.cross(ax);
    const RigidPose& P = cam.from_world;
    const PlaneMap pm = map_plane(cam.raster(), P.apply(wall_p_), P.R * ax, P.R * ay);
    cam.bg_z = pm.z.clone();
    cam.bg_label = cv::Mat(s, CV_8UC1, cv::Scalar(kLabelScreen));
    cam.bg_color.create(s, CV_8UC3);
    albedo_[c].create(s, CV_8UC3);
    proj_u_[c].create(s, CV_32FC1);
    proj_v_[c].create(s, CV_32FC1);
    shadow_u_[c].create(s, CV_32FC1);
    shadow_v_[c].create(s, CV_32FC1);
    const RigidPose world_from_cam = P.inverse();
    const double sx = shadow_cam_.size.width / static_cast<double>(projector_.lens.size.width);
    for (int y = 0; y < s.height; ++y) {
      for (int x = 0; x < s.width; ++x) {
        const float u = pm.u.at<float>(y, x), v = pm.v.at<float>(y, x);
        // A painted wall with a faint texture.
        const double g = 0.86 + 0.03 * std::sin(u * 0.031 + std::sin(v * 0.017) * 2) + 0.02 * std::sin(v * 0.05);
        const cv::Vec3b alb(static_cast<uchar>(220 * g), static_cast<uchar>(226 * g), static_cast<uchar>(230 * g));
        albedo_[c].at<cv::Vec3b>(y, x) = alb;
        cam.bg_color.at<cv::Vec3b>(y, x) = cv::Vec3b(
            static_cast<uchar>(alb[0] * 0.32), static_cast<uchar>(alb[1] * 0.32), static_cast<uchar>(alb[2] * 0.34));
        const float z = pm.z.at<float>(y, x);
        cv::Point2d pp(-1e6, -1e6);
        if (z > 0) {
          const cv::Point3d X_world = world_from_cam.apply(cam.raster().point_at(x, y, z));
          pp = projector_.pixel_of(X_world);
        }
        proj_u_[c].at<float>(y, x) = static_cast<float>(pp.x);
        proj_v_[c].at<float>(y, x) = static_cast<float>(pp.y);
        shadow_u_[c].at<float>(y, x) = static_cast<float>(pp.x * sx);
        shadow_v_[c].at<float>(y, x) = static_cast<float>(pp.y * sx);
      }
    }
  }

  // The projector's picture falls on the skin too (where the projector sees the hand).
  void light_the_hand(RigCamera& cam) {
    const cv::Rect hand_box = cam.label_bounds(kLabelHandFirst, 32);
    const RigidPose world_from_cam = cam.from_world.inverse();
    const RigidPose proj_from_world = projector_.cam_from_projector.inverse();
    const double sx = shadow_cam_.size.width / static_cast<double>(projector_.lens.size.width);
    for (int y = hand_box.y; y < hand_box.y + hand_box.height; ++y) {
      const auto* lab = cam.target.label.ptr<uchar>(y);
      const auto* zr = cam.target.depth.ptr<float>(y);
      auto* col = cam.target.color.ptr<cv::Vec3b>(y);
      for (int x = hand_box.x; x < hand_box.x + hand_box.width; ++x) {
        if (!is_hand_label(lab[x])) continue;
        const cv::Point3d Xp = proj_from_world.apply(world_from_cam.apply(cam.raster().point_at(x, y, zr[x])));
        const cv::Point2d pp = projector_.lens.project(Xp);
        const int sx_i = cvRound(pp.x * sx), sy_i = cvRound(pp.y * sx);
        if (pp.x < 0 || pp.y < 0 || pp.x >= content_.cols - 1 || pp.y >= content_.rows - 1) continue;
        if (sx_i >= 0 && sy_i >= 0 && sx_i < shadow_cam_.size.width && sy_i < shadow_cam_.size.height) {
          const float zs = shadow_.depth.at<float>(sy_i, sx_i);
          if (zs > 0 && Xp.z > zs + 12) continue;  // another part of the hand is in the way
        }
        const cv::Vec3b p = content_.at<cv::Vec3b>(cvRound(pp.y), cvRound(pp.x));
        for (int k = 0; k < 3; ++k) col[x][k] = cv::saturate_cast<uchar>(col[x][k] * (1.0 + 0.55 * p[k] / 255.0));
      }
    }
  }

  // IR variant: the LED is a small emitter; the IR camera sees a saturated blob with a glow.
  void draw_led(RigCamera& cam, const cv::Point3d& tip) {
    led_visible_ = cam.sees(tip, 12);
    led_box_ = {};
    if (!led_visible_) return;
    const cv::Point3d p = cam.from_world.apply(tip);
    const cv::Point2d px = cam.camera().project(p);
    const double core = std::max(1.5, cam.camera().fx() * 3.5 / p.z);
    const double glow = core * 2.5;
    const cv::Rect box =
        cv::Rect(cvFloor(px.x - 4 * glow), cvFloor(px.y - 4 * glow), cvCeil(8 * glow) + 1, cvCeil(8 * glow) + 1) &
        cv::Rect(0, 0, cam.size().width, cam.size().height);
    for (int y = box.y; y < box.y + box.height; ++y) {
      auto* col = cam.target.color.ptr<cv::Vec3b>(y);
      for (int x = box.x; x < box.x + box.width; ++x) {
        const double r = std::hypot(x - px.x, y - px.y);
        const double v = r <= core ? 255.0 : 255.0 * std::exp(-0.5 * std::pow((r - core) / glow, 2)) * 0.8;
        const auto b = cv::saturate_cast<uchar>(std::max<double>(col[x][0], v));
        col[x] = cv::Vec3b(b, b, b);
      }
    }
    led_box_ = box;
  }

  // Segments of 2.5 s: a gesture at a target on the picture; the hand is away every 8th.
  Motion motion_at(int64_t index) const {
    const double t = std::max<int64_t>(index, 0) / fps();
    constexpr double kSeg = 2.5;
    const auto k = static_cast<int64_t>(std::floor(t / kSeg));
    const double s = t / kSeg - k;
    const uint64_t h = frame_seed(opt_.seed * 131 + 9, k);
    Motion m;
    m.present = (k % 8) != 7;
    constexpr int kCycle[4] = {0, 1, 0, 2};  // move, left click, move, right click
    m.gesture = kCycle[k % 4];
    auto target = [&](int64_t kk) {
      const uint64_t q = frame_seed(opt_.seed * 131 + 10, kk);
      return cv::Point2d(content_.cols * (0.15 + 0.7 * ((q & 0xFFFF) / 65535.0)),
                         content_.rows * (0.2 + 0.65 * (((q >> 16) & 0xFFFF) / 65535.0)));
    };
    const cv::Point2d a = target(k - 1), b = target(k);
    const double ease = 0.5 - 0.5 * std::cos(std::clamp(s / 0.6, 0.0, 1.0) * CV_PI);
    const cv::Point2d uv = a + (b - a) * ease;
    const cv::Vec4d wall(wall_n_[0], wall_n_[1], wall_n_[2], -wall_n_.dot(to_vec(wall_p_)));
    const cv::Point3d on_wall = projector_.hit(uv, wall);
    // Touching segments slide on the wall; others hover 30-150 mm off it.
    const bool touching = ((h >> 16) % 2) == 0;
    m.at_wall = touching;
    const double d = touching ? 4.0 : 30 + 120 * (0.5 + 0.5 * rnd::smooth_noise(opt_.seed ^ 0xB0, t * 0.8));
    m.tip = to_point(to_vec(on_wall) + wall_n_ * d);
    // Fingers up and into the wall, palm towards the wall; the arm comes from below right.
    const cv::Vec3d up(0, -1, 0);
    const cv::Vec3d f = cv::normalize(up * 0.85 - wall_n_ * 0.45 + cv::Vec3d(-0.25, 0, 0));
    const cv::Matx33d R = hand_rotation(f, -wall_n_ + cv::Vec3d(0.3, 0, 0));
    const HandPose point = hand_pose("point");
    m.where = place_keypoint(model_, point, R, m.tip, 8);
    const bool clicking = m.gesture != 0 && s > 0.6;
    m.pose = clicking ? hand_pose(kGestures[m.gesture].pose) : point;
    if (!clicking) m.gesture = 0;
    if (clicking) m.tip = model_.keypoints3d(m.pose, m.where)[8];
    return m;
  }

  SceneOptions opt_;
  std::string variant_;
  bool mask_ = false;
  util::RigSensor sensor_;
  HandAppearance look_;
  HandModel model_;
  StereoRig rig_;
  cv::Vec3d wall_n_;
  cv::Point3d wall_p_;
  Projector projector_;
  std::array<cv::Point3d, 4> corners3d_;
  cv::Mat content_, light_, shadow_mask_;
  CameraModel shadow_cam_;
  RenderTarget shadow_;  ///< the projector's view of the hand
  std::optional<Rasterizer> shadow_raster_;
  std::array<RigCamera, 2> cams_;
  std::array<cv::Mat, 2> albedo_, proj_u_, proj_v_, shadow_u_, shadow_v_;
  cv::Rect led_box_;
  bool led_visible_ = false;
};

}  // namespace

std::unique_ptr<Scene> make_board_scene(const SceneOptions& o) { return std::make_unique<BoardScene>(o); }

}  // namespace handsight::sim
