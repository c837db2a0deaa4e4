// sim:mocap — seed 001 (Solid Sight): a person (head with a real face, torso, two bare hands)
// moving in front of a stereo rig. World = left camera frame, mm.
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "../engine/random.hpp"
#include "factories.hpp"
#include "handsight/core/error.hpp"
#include "handsight/sim/engine/backgrounds.hpp"
#include "handsight/sim/engine/body.hpp"
#include "handsight/sim/engine/rig_camera.hpp"
#include "scene_util.hpp"

namespace handsight::sim {

namespace {

const std::vector<std::string>& mocap_poses() {
  static const std::vector<std::string> p{"open_palm", "fist", "point", "victory", "ok", "thumbs_up", "flat", "claw"};
  return p;
}

class MocapScene final : public Scene {
 public:
  explicit MocapScene(const SceneOptions& o)
      : opt_(o),
        rig_(make_stereo_rig(o.size, 62, util::number(o.spec, "baseline", 90, 40, 300), 0.6, static_cast<int>(o.seed))),
        faces_(FaceTextures::load()),
        models_{HandModel(HandSubject::make(static_cast<int>(o.seed % 10), HandSide::Right)),
                HandModel(HandSubject::make(static_cast<int>(o.seed % 10), HandSide::Left))} {
    sensor_ = util::rig_sensor(o.spec, 2.5);
    blur_ = util::integer(o.spec, "blur", 1, 0, 1) == 1;
    calibration_s_ = util::number(o.spec, "calibration", 0, 0, 600);
    distance_ = util::number(o.spec, "distance", 1150, 600, 3000);
    look_.face = util::integer(o.spec, "face", static_cast<int>(o.seed % 2), 0, faces_.count() - 1);
    look_.skin_tone = util::skin_tone_option(o.spec, o.seed);
    const cv::Vec3b shirts[] = {{150, 90, 60}, {60, 60, 150}, {70, 120, 70}, {90, 90, 90}, {40, 40, 40}};
    look_.shirt = shirts[o.seed % 5];
    cams_[0].init(rig_.left, RigidPose{}, o.seed * 2 + 1);
    cams_[1].init(rig_.right, right_from_left(rig_), o.seed * 2 + 2);
    // Behind the person: a photo on a wall 3.2 m away (the cluttered, orange-rich one makes
    // skin segmentation work for its living).
    const char* backdrops[] = {"home.jpg", "rubberwhale1.png", "box_in_scene.png"};
    backdrop_ = o.spec.option("backdrop", backdrops[o.seed % 3]);
    const cv::Mat room = load_photo(backdrop_);
    for (auto& c : cams_) {
      c.set_backdrop(room, 3200, 1.0, cv::Vec3f(1, 1, 1));
      c.set_lighting(person_lighting(c.from_world.R * to_light_));
    }
  }

  FrameKind kind() const override { return FrameKind::Stereo; }

  void render(int64_t index, Frame& out) override {
    // Where the hands were one frame earlier, for motion blur of fast moves.
    const PersonState prev = state_at(index - 1);
    const PersonState s = state_at(index);
    const PosedPerson person = pose_person(look_, s, models_);
    for (int c = 0; c < 2; ++c) {
      RigCamera& cam = cams_[c];
      cam.begin();
      std::array<cv::Point2d, 2> motion{};  // shutter open half the frame
      if (blur_)
        for (int h = 0; h < 2; ++h)
          motion[h] = (cam.project_world(s.hands[h].where.t) - cam.project_world(prev.hands[h].where.t)) * 0.5;
      draw_person(cam.raster(), cam.target, transformed(person, cam.from_world), look_, faces_, motion);
      cam.finish(with_controls(sensor_.at(opt_.seed, c, index / fps()), controls()), frame_seed(opt_.seed, index));
    }
    nlohmann::json hands = nlohmann::json::array();
    out.kind = FrameKind::Stereo;
    out.color = cams_[0].target.color.clone();
    out.right = cams_[1].target.color.clone();

    nlohmann::json head = stereo_point(person.face_point);
    head["center"] = jxyz(s.head_center);
    head["yaw_deg"] = head_yaw_;
    for (int h = 0; h < 2; ++h) {
      if (!person.hands[h]) continue;
      const PosedHand& ph = *person.hands[h];
      nlohmann::json j = stereo_point(ph.palm_center);
      j["side"] = h == 0 ? "right" : "left";
      j["pose"] = s.hands[h].pose.name;
      j["keypoints3d"] = keypoints_json(ph);
      j["keypoints2d_left"] = keypoints2d_json(cams_[0], ph);
      j["keypoints2d_right"] = keypoints2d_json(cams_[1], ph);
      nlohmann::json tips = nlohmann::json::array();
      for (int k : kFingertipKeypoints) tips.push_back(jxyz(ph.keypoints[k]));
      j["fingertips3d"] = tips;
      hands.push_back(j);
    }
    out.truth = {{"scene", "mocap"}, {"head", head}, {"hands", hands}};
  }

  void write_camera(cv::FileStorage& fs) const override {
    rig_.write(fs);
    fs << "world_frame"
       << "left camera, mm"
       << "backdrop" << backdrop_;
  }

 private:
  nlohmann::json stereo_point(const cv::Point3d& X) const {
    return {{"world", jxyz(X)},
            {"left", jxy(cams_[0].project_world(X))},
            {"right", jxy(cams_[1].project_world(X))},
            {"visible_left", cams_[0].sees(X)},
            {"visible_right", cams_[1].sees(X)}};
  }

  // The person's motion: smooth, deterministic in (seed, index); index may be -1.
  PersonState state_at(int64_t index) {
    const double t = index / fps();
    const uint64_t sd = opt_.seed;
    PersonState s;
    const double cx = rig_.baseline() / 2;
    s.head_center = {cx + 90 * rnd::smooth_noise(sd ^ 1, t * 0.35) + 40 * std::sin(t * 0.7),
                     -110 + 25 * rnd::smooth_noise(sd ^ 2, t * 0.5),
                     distance_ + 120 * rnd::smooth_noise(sd ^ 3, t * 0.25)};
    head_yaw_ = 16 * rnd::smooth_noise(sd ^ 4, t * 0.4);
    s.head_R =
        rig_rotation_deg(6 * rnd::smooth_noise(sd ^ 5, t * 0.5), head_yaw_, 5 * rnd::smooth_noise(sd ^ 6, t * 0.45));
    s.chest = {s.head_center.x * 0.8 + cx * 0.2, s.head_center.y + 400, s.head_center.z + 60};
    s.body_R = rig_rotation_deg(0, head_yaw_ * 0.3, 0);
    for (int h = 0; h < 2; ++h) {
      PersonHand& hand = s.hands[h];
      hand.side = h == 0 ? HandSide::Right : HandSide::Left;
      const double side = h == 0 ? -1 : 1;
      const uint64_t hs = sd * 31 + 7 * h;
      // Hands wander in front of the body and sometimes reach fast towards the rig.
      const double reach = std::max(0.0, rnd::smooth_noise(hs ^ 11, t * 0.6));
      const cv::Vec3d base(s.chest.x + side * (230 + 90 * rnd::smooth_noise(hs ^ 12, t * 0.55)),
                           s.chest.y - 280 + 200 * rnd::smooth_noise(hs ^ 13, t * 0.5), s.chest.z - 260 - 330 * reach);
      hand.where.t = base + cv::Vec3d(60 * std::sin(t * (1.3 + 0.4 * h)), 40 * std::cos(t * (1.1 + 0.3 * h)), 0);
      // calibration=S: the mocap app's calibration pose for the first S seconds — both arms
      // straight forward at shoulder height — then half a second's blend into the wander.
      if (calibration_s_ > 0 && t < calibration_s_ + 0.5) {
        const cv::Vec3d held(s.head_center.x + side * 190, s.head_center.y + 230, s.head_center.z - 640);
        const double w = std::clamp((t - calibration_s_) / 0.5, 0.0, 1.0);
        hand.where.t = (1 - w) * held + w * hand.where.t;
      }
      hand.where.R =
          rig_rotation_deg(18 * rnd::smooth_noise(hs ^ 14, t * 0.6), 20 * rnd::smooth_noise(hs ^ 15, t * 0.5),
                           side * 12 + 20 * rnd::smooth_noise(hs ^ 16, t * 0.4));
      // Pose: a new preset every ~2 s, blended over 0.4 s.
      const double seg = t / 2.0;
      const auto k = static_cast<int64_t>(std::floor(seg));
      const auto& names = mocap_poses();
      auto pick = [&](int64_t kk) { return names[frame_seed(hs, kk) % names.size()]; };
      const double blend = std::clamp((seg - k) * 5.0, 0.0, 1.0);
      hand.pose = interpolate(hand_pose(pick(k - 1)), hand_pose(pick(k)), blend);
    }
    return s;
  }

  static nlohmann::json keypoints2d_json(const RigCamera& cam, const PosedHand& ph) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& k : ph.keypoints) a.push_back(jxy(cam.project_world(k)));
    return a;
  }

  SceneOptions opt_;
  StereoRig rig_;
  FaceTextures faces_;
  std::array<HandModel, 2> models_;
  PersonLook look_;
  util::RigSensor sensor_;
  bool blur_ = true;
  double calibration_s_ = 0;  ///< seconds of the calibration pose at the start
  double distance_ = 1150;    ///< the head's mean distance from the rig, mm
  std::array<RigCamera, 2> cams_;
  cv::Vec3d to_light_ = cv::normalize(cv::Vec3d(-0.3, -0.6, -0.75));
  double head_yaw_ = 0;
  std::string backdrop_;
};

}  // namespace

std::unique_ptr<Scene> make_mocap_scene(const SceneOptions& o) { return std::make_unique<MocapScene>(o); }

}  // namespace handsight::sim
