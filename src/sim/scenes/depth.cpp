// sim:depth — seed 004 (depth gestures): a Kinect-like 640x480 depth camera (mm, quantised,
// holes at edges, noise) with registered colour, looking at a person who holds one hand out
// in front of the body making one of 10 static gestures. Like the seed's dataset: 10
// subjects x 10 gestures x 10 variations (view, position, distance, pose detail). The
// gesturing hand is the nearest thing, so seed 004 §3.2.1's rule (hand = pixels between
// D_min and D_min + 90-100 mm) applies. World = depth camera frame, mm.
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "factories.hpp"
#include "handsight/core/error.hpp"
#include "handsight/sim/engine/backgrounds.hpp"
#include "handsight/sim/engine/body.hpp"
#include "handsight/sim/engine/depth_sensor.hpp"
#include "handsight/sim/engine/rig_camera.hpp"
#include "scene_util.hpp"

namespace handsight::sim {

namespace {

struct GestureDef {
  const char* name;  ///< seed 004 names where it gives them (G2 pointing, G3 number_two, G6 hi, G9 ok)
  const char* pose;  ///< hand.hpp preset
};
constexpr GestureDef kDepthGestures[10] = {
    {"fist", "fist"},    {"pointing", "point"},      {"number_two", "two"}, {"three", "three"}, {"four", "four"},
    {"hi", "open_palm"}, {"thumbs_up", "thumbs_up"}, {"call", "call"},      {"ok", "ok"},       {"rock", "rock"}};

class DepthScene final : public Scene {
 public:
  explicit DepthScene(const SceneOptions& o) : opt_(o), faces_(FaceTextures::load()) {
    auto fixed = [&](const char* key) { return o.spec.options.count(key) ? util::integer(o.spec, key, 0, 0, 9) : -1; };
    fixed_subject_ = fixed("subject");
    fixed_gesture_ = fixed("gesture");
    fixed_variation_ = fixed("variation");
    // motion=1: one subject moves the hand through a script of gestures (for dynamic gestures).
    motion_ = o.spec.options.count("motion") ? util::integer(o.spec, "motion", 0, 0, 1) == 1 : false;
    hold_ = o.spec.options.count("hold") ? util::integer(o.spec, "hold", 20, 1, 1000) : 20;
    sensor_ = util::rig_sensor(o.spec, 2.0);
    cam_ = CameraModel::from_hfov(o.size, 58.5);  // Kinect v1 depth: ~58.5 x 46 degrees
    cam_.dist = {0.018, -0.035, 0.0002, -0.0003, 0};
    DepthSensorModel dm;
    dm.focal_px = cam_.fx();
    dm.disparity_noise = util::number(o.spec, "depth_noise", 0.05, 0, 1);
    camera_.init(cam_, RigidPose{}, o.seed * 5 + 31);
    sensor_depth_ = DepthSensor(dm, o.size, o.seed * 5 + 32);
    camera_.set_backdrop(load_photo("home.jpg"), 3300, 0.9, cv::Vec3f(1, 1, 1));
    camera_.set_lighting(person_lighting(cv::normalize(cv::Vec3d(-0.3, -0.6, -0.75))));
    for (int s = 0; s < 10; ++s) {
      models_[s][0] = HandModel(HandSubject::make(s, HandSide::Right));
      models_[s][1] = HandModel(HandSubject::make(s, HandSide::Left));
    }
  }

  FrameKind kind() const override { return FrameKind::Depth; }

  void render(int64_t index, Frame& out) override {
    // The case of this frame: fixed dimensions stay, the others cycle (variation fastest).
    int64_t k = index;
    auto next = [&](int fixed) {
      if (fixed >= 0) return fixed;
      const int v = static_cast<int>(k % 10);
      k /= 10;
      return v;
    };
    int variation = next(fixed_variation_), gesture = next(fixed_gesture_), subject = next(fixed_subject_);
    // motion=1: hi, fist, hi, pointing, number_two, ok, thumbs_up, fist ... each for `hold`
    // frames, one subject and variation, the hand moving on a smooth path (truth: motion_mm).
    static constexpr int kScript[] = {5, 0, 5, 1, 2, 8, 6, 0};
    cv::Point3d motion_mm(0, 0, 0);
    if (motion_) {
      subject = fixed_subject_ >= 0 ? fixed_subject_ : static_cast<int>(opt_.seed % 10);
      variation = fixed_variation_ >= 0 ? fixed_variation_ : 0;
      gesture = kScript[(index / hold_) % 8];
      const double ph = 2 * M_PI * static_cast<double>(index) / 90.0;
      motion_mm = {70 * std::sin(ph), 35 * std::sin(2 * ph), 0};
    }
    const uint64_t cs = frame_seed(opt_.seed * 1000 + subject * 100 + gesture * 10 + variation, 0);
    auto u01 = [&](int i) { return static_cast<double>(frame_seed(cs, i) >> 11) / static_cast<double>(1ull << 53); };
    auto sym = [&](int i) { return u01(i) * 2 - 1; };

    PersonLook look;
    look.face = subject % faces_.count();
    look.skin_tone = subject % static_cast<int>(skin_tones().size());
    const cv::Vec3b shirts[] = {{150, 90, 60}, {60, 60, 150}, {70, 120, 70}, {90, 90, 90}, {40, 40, 40}};
    look.shirt = shirts[subject % 5];
    look.shoulder_half_width = 170 + 4 * subject;

    // Subject distance from the sensor 1.3-2.1 m; the hand 300-480 mm in front of the chest.
    const double body_z = 1300 + 80 * subject + 120 * sym(1);
    PersonState s;
    s.head_center = {60 * sym(2), -260 + 40 * sym(3), body_z};
    s.head_R = rig_rotation_deg(5 * sym(4), 12 * sym(5), 4 * sym(6));
    s.chest = {s.head_center.x, s.head_center.y + 400, body_z + 40};
    s.body_R = rig_rotation_deg(0, 8 * sym(7), 0);
    PersonHand& right = s.hands[0];
    right.side = HandSide::Right;
    HandPose pose = hand_pose(kDepthGestures[gesture].pose);
    // Pose detail varies a little between variations (a real person never repeats exactly).
    for (int fi = 0; fi < 5; ++fi)
      for (int j = 0; j < 3; ++j)
        pose.fingers[static_cast<size_t>(fi)].flex[static_cast<size_t>(j)] += 6 * sym(40 + 3 * fi + j);
    pose = clamp_to_limits(pose);
    pose.name = kDepthGestures[gesture].pose;
    right.pose = pose;
    // Tilted back 25-40 degrees (fingertips towards the sensor, wrist away) so the hand, not
    // the forearm, is the nearest thing.
    right.where.R = rig_rotation_deg(25 + 15 * u01(8), 28 * sym(9), -10 + 25 * sym(10));
    right.where.t = {s.chest.x - 150 + 90 * sym(11), s.chest.y - 250 + 90 * sym(12), body_z - 300 - 180 * u01(13)};
    right.where.t += cv::Vec3d(motion_mm.x, motion_mm.y, motion_mm.z);
    PersonHand& left = s.hands[1];
    left.side = HandSide::Left;
    left.pose = hand_pose("open_palm");
    // The other hand hangs by the side, farther than the gesturing one.
    left.where.R = rig_rotation_deg(0, 80, 180);
    left.where.t = {s.chest.x + 230, s.chest.y + 300, body_z + 20};
    const auto& models = models_[subject];
    const PosedPerson person = pose_person(look, s, models);

    camera_.begin();
    draw_person(camera_.raster(), camera_.target, person, look, faces_);
    // Depth first (from the exact z), then the registered colour's sensor effects.
    sensor_depth_.measure(camera_.target.depth, depth_, frame_seed(opt_.seed, index));
    camera_.finish(with_controls(sensor_.at(opt_.seed, 0, index / fps()), controls()), frame_seed(opt_.seed, index) ^ 0xC0102);

    out.kind = FrameKind::Depth;
    out.depth = depth_.clone();
    out.color = camera_.target.color.clone();

    // Truth about the gesturing hand (label 1..32 = hands[0]).
    const PosedHand& ph = *person.hands[0];
    const cv::Mat mask = hand_mask(camera_.target.label, 1);
    double zmin = 0, zmax = 0;
    cv::minMaxLoc(camera_.target.depth, &zmin, &zmax, nullptr, nullptr, mask);
    cv::Mat sensed_valid = (depth_ > 0) & mask;
    double dmin = 0, dmax = 0;
    if (cv::countNonZero(sensed_valid) > 0) cv::minMaxLoc(depth_, &dmin, &dmax, nullptr, nullptr, sensed_valid);
    const cv::Rect box = cv::boundingRect(mask);
    nlohmann::json tips3 = nlohmann::json::array(), tips2 = nlohmann::json::array(), tipz = nlohmann::json::array();
    for (int kp : kFingertipKeypoints) {
      const cv::Point3d X = ph.keypoints[static_cast<size_t>(kp)];
      const cv::Point2d p = cam_.project(X);
      tips3.push_back(jxyz(X));
      tips2.push_back(jxy(p));
      const int x = cvRound(p.x), y = cvRound(p.y);
      float z = 0;
      if (x >= 0 && y >= 0 && x < cam_.size.width && y < cam_.size.height &&
          is_hand_label(camera_.target.label.at<uchar>(y, x)))
        z = camera_.target.depth.at<float>(y, x);
      tipz.push_back(z);
    }
    nlohmann::json kp2 = nlohmann::json::array();
    for (const auto& X : ph.keypoints) kp2.push_back(jxy(cam_.project(X)));
    nlohmann::json hand = {{"side", "right"},
                           {"pose", pose.name},
                           {"keypoints3d", keypoints_json(ph)},
                           {"keypoints2d", kp2},
                           {"fingertips3d", tips3},
                           {"fingertips2d", tips2},
                           {"fingertips_surface_mm", tipz},
                           {"palm3d", jxyz(ph.palm_center)},
                           {"bbox", {box.x, box.y, box.width, box.height}},
                           {"pixels", cv::countNonZero(mask)},
                           {"nearest_mm", dmin},
                           {"nearest_true_mm", zmin},
                           {"depth_extent_mm", zmax - zmin}};
    nlohmann::json head = {{"world", jxyz(person.face_point)},
                           {"image", jxy(cam_.project(person.face_point))},
                           {"center", jxyz(s.head_center)}};
    out.truth = {{"scene", "depth"},
                 {"subject", subject},
                 {"gesture", gesture},
                 {"gesture_name", kDepthGestures[gesture].name},
                 {"variation", variation},
                 {"motion_mm", jxyz(motion_mm)},
                 {"hand", hand},
                 {"head", head}};
  }

  void write_camera(cv::FileStorage& fs) const override {
    cam_.write(fs);
    const DepthSensorModel& m = sensor_depth_.model();
    fs << "depth_units"
       << "mm"
       << "depth_baseline_mm" << m.baseline_mm << "depth_subpixel" << m.subpixel;
    fs << "depth_min_mm" << m.min_mm << "depth_max_mm" << m.max_mm << "registered_color" << 1;
  }

 private:
  SceneOptions opt_;
  FaceTextures faces_;
  int fixed_subject_ = -1, fixed_gesture_ = -1, fixed_variation_ = -1;
  bool motion_ = false;
  int hold_ = 20;
  util::RigSensor sensor_;
  CameraModel cam_;
  RigCamera camera_;
  DepthSensor sensor_depth_;
  std::array<std::array<HandModel, 2>, 10> models_;
  cv::Mat depth_;
};

}  // namespace

std::unique_ptr<Scene> make_depth_scene(const SceneOptions& o) { return std::make_unique<DepthScene>(o); }

}  // namespace handsight::sim
