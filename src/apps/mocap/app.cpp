// `handsight run mocap` (seed 001): the tracker's stages, head and hand events with the
// skeleton's joint rotations, the annotated picture and the BVH recording.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"
#include "depth_split.hpp"
#include "stages.hpp"

namespace handsight {

// ----------------------------------------------------------------------------- labeller (mono)

struct MocapLabeller::Impl {
  MocapAppOptions opt;
  mocap::SkinStage skin;
  mocap::LabelStage labels;
  mocap::Regions regions;
  MocapLabels out;
  std::vector<cv::Rect> protect;
  double t = 0;
  explicit Impl(const MocapAppOptions& o) : opt(o), skin(o.skin, "skin"), labels(o.labels) {}
};

MocapLabeller::MocapLabeller(const MocapAppOptions& opt) : impl_(std::make_unique<Impl>(opt)) {}
MocapLabeller::~MocapLabeller() = default;
MocapLabeller::MocapLabeller(MocapLabeller&&) noexcept = default;
MocapLabeller& MocapLabeller::operator=(MocapLabeller&&) noexcept = default;

void MocapLabeller::process(const cv::Mat& bgr) {
  Impl& m = *impl_;
  m.skin.run({bgr, &m.protect}, m.regions);
  m.labels.run({.image = bgr,
                .regions = &m.regions.regions,
                .t = m.t,
                .skin = m.skin.mask(),
                .skin_scale = std::max(1, m.opt.skin.downscale)},
               m.out);
  mocap::protect_face(m.labels, {0, 0}, m.protect);
  m.t += 1.0 / 30;
}
const std::vector<MocapRegion>& MocapLabeller::regions() const { return impl_->regions.regions; }
const MocapLabels& MocapLabeller::labels() const { return impl_->out; }
std::vector<const Stage*> MocapLabeller::stages() const { return {&impl_->skin, &impl_->labels}; }

// ----------------------------------------------------------------------------- tracker

namespace {
/// The right view's regions only pair with the left's (by their centroids) and seed the
/// refinement: no palm point (a distance transform per region) is needed there.
MocapSkinOptions right_view(MocapSkinOptions o) {
  o.centre = MocapCentre::Centroid;
  return o;
}
}  // namespace

struct MocapTracker::Impl {
  StereoRig rig;
  MocapAppOptions opt;
  mocap::SkinStage skin_left, skin_right;
  mocap::DepthSplitStage split;
  mocap::LabelStage labels;
  mocap::StereoStage stereo;
  mocap::SkeletonStage skeleton;
  std::array<mocap::Regions, 2> regions;
  mocap::SplitOutput split_out;
  MocapLabels label_out;
  std::array<MocapEffectorState, 3> effectors{};
  mocap::SkeletonOutput skel;
  std::array<std::vector<cv::Rect>, 2> protect;
  mocap::HandGuard hand_guard;
  Impl(StereoRig r, const MocapAppOptions& o)
      : rig(std::move(r)),
        opt(o),
        skin_left(o.skin, "skin_left"),
        skin_right(right_view(o.skin), "skin_right"),
        split(o.skin, o.labels.hand_max_face_areas, rig),
        labels(o.labels),
        stereo(o.track, rig),
        skeleton(o.skeleton, o.skin.background ? o.skin.bg_frames : 0) {}
};

MocapTracker::MocapTracker(StereoRig rig, MocapAppOptions opt) : impl_(std::make_unique<Impl>(std::move(rig), opt)) {}
MocapTracker::~MocapTracker() = default;
MocapTracker::MocapTracker(MocapTracker&&) noexcept = default;
MocapTracker& MocapTracker::operator=(MocapTracker&&) noexcept = default;

void MocapTracker::process(const cv::Mat& left, const cv::Mat& right, double t) {
  Impl& m = *impl_;
  if (left.size() != m.rig.left.size || right.size() != m.rig.right.size)
    throw InputError(fmt::format("mocap: the rig is calibrated for {}x{} images, the frames are {}x{}",
                                 m.rig.left.size.width, m.rig.left.size.height, left.cols, left.rows));
  m.skin_left.run({left, &m.protect[0]}, m.regions[0]);
  m.skin_right.run({right, &m.protect[1]}, m.regions[1]);
  // Against last frame's face and head depth (a person moves little in a frame).
  const MocapEffectorState& last_head = m.effectors[kMocapHead];
  m.split.run({.small = {m.skin_left.small(), m.skin_right.small()},
               .regions = {&m.regions[0].regions, &m.regions[1].regions},
               .skin = {m.skin_left.mask(), m.skin_right.mask()},
               .face = m.labels.recent_face(1.0),
               .head_depth_mm = last_head.valid ? last_head.world.z : 0.0},
              m.split_out);
  m.labels.run({.image = left,
                .regions = &m.regions[0].regions,
                .t = t,
                .skin = m.split_out.skin[0],
                .skin_scale = std::max(1, m.opt.skin.downscale)},
               m.label_out);
  m.stereo.run({.left_image = left,
                .right_image = right,
                .left = &m.regions[0].regions,
                .right = &m.regions[1].regions,
                .labels = &m.label_out,
                .t = t,
                .left_mask = m.split_out.skin[0],
                .mask_scale = std::max(1, m.opt.skin.downscale)},
               m.effectors);
  m.skeleton.run(m.effectors, m.skel);
  // The followed face is not background in either view (the right one by the head's disparity).
  const MocapEffectorState& h = m.effectors[kMocapHead];
  mocap::protect_face(m.labels, {0, 0}, m.protect[0]);
  mocap::protect_face(m.labels, h.valid ? h.right - h.left : cv::Point2d(0, 0), m.protect[1]);
  mocap::guard_hands(m.label_out, m.regions[0].regions, m.effectors, m.opt.skin, m.hand_guard, m.protect[0],
                     m.protect[1]);
}

const std::vector<MocapRegion>& MocapTracker::regions(int view) const { return impl_->regions[view & 1].regions; }
const MocapLabels& MocapTracker::labels() const { return impl_->label_out; }
const std::array<MocapEffectorState, 3>& MocapTracker::effectors() const { return impl_->effectors; }
const std::optional<ik::SkeletonPose>& MocapTracker::pose() const { return impl_->skel.pose; }
const ik::Skeleton* MocapTracker::skeleton() const { return impl_->skeleton.skeleton(); }
const std::string& MocapTracker::calibration() const { return impl_->skel.calibration; }
const std::string& MocapTracker::calibration_note() const { return impl_->skel.note; }
const StereoRig& MocapTracker::rig() const { return impl_->rig; }
std::vector<const Stage*> MocapTracker::stages() const {
  return {&impl_->skin_left, &impl_->skin_right, &impl_->split, &impl_->labels, &impl_->stereo, &impl_->skeleton};
}

void MocapTracker::draw(const cv::Mat& left, const cv::Mat& right, cv::Mat& out) const {
  const Impl& m = *impl_;
  std::array<cv::Mat, 2> pic{left.clone(), right.clone()};
  const cv::Scalar colour[3] = {{0, 220, 255}, {255, 160, 0}, {80, 80, 255}};  // head, left, right
  for (int v = 0; v < 2; ++v) {
    for (const auto& r : m.regions[v].regions) {
      cv::rectangle(pic[v], r.box, {0, 200, 0}, 1);
      cv::drawMarker(pic[v], r.centre, {0, 255, 0}, cv::MARKER_CROSS, 10, 1);
    }
  }
  if (m.label_out.face) cv::rectangle(pic[0], *m.label_out.face, {255, 255, 255}, 2);
  for (int e = 0; e < 3; ++e) {
    const int i = m.label_out.region[e];
    if (i < 0) continue;
    const auto& r = m.regions[0].regions[static_cast<size_t>(i)];
    cv::putText(pic[0], mocap_effector_name(e), r.box.tl() + cv::Point(0, -4), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour[e],
                2, cv::LINE_AA);
  }
  if (m.skel.pose) {
    const auto& P = m.skel.pose->position;
    for (int v = 0; v < 2; ++v) {
      auto project = [&](const cv::Point3d& X) -> std::optional<cv::Point2d> {
        const cv::Point3d Q = v == 0 ? X : m.rig.to_right(X);
        if (Q.z <= 1) return std::nullopt;
        return (v == 0 ? m.rig.left : m.rig.right).project(Q);
      };
      for (int j = 1; j < ik::kJointCount; ++j) {
        const auto a = project(P[static_cast<size_t>(ik::joint_parent(j))]), b = project(P[static_cast<size_t>(j)]);
        if (a && b) cv::line(pic[v], *a, *b, {255, 255, 255}, 3, cv::LINE_AA);
        if (a && b) cv::line(pic[v], *a, *b, {200, 40, 200}, 1, cv::LINE_AA);
      }
      for (int j = 0; j < ik::kJointCount; ++j)
        if (auto a = project(P[static_cast<size_t>(j)])) cv::circle(pic[v], *a, 3, {200, 40, 200}, cv::FILLED);
      for (int s = 0; s < 2; ++s)
        if (auto a = project(m.skel.pose->hand_end[static_cast<size_t>(s)]))
          cv::circle(pic[v], *a, 4, colour[1 + s], cv::FILLED);
    }
  }
  const std::string text = fmt::format("calibration: {}", m.skel.calibration);
  cv::putText(pic[0], text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(pic[0], text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
  cv::hconcat(pic[0], pic[1], out);
}

// ----------------------------------------------------------------------------- app

namespace {

nlohmann::json joint_json(const ik::SkeletonPose& pose, int j) {
  const cv::Matx33d& R = pose.local[static_cast<size_t>(j)];
  const cv::Vec3d e = ik::euler_zxy_deg(R);
  // Quaternion of R (Shepperd's method, the branch on the largest diagonal term).
  double w, x, y, z;
  const double tr = cv::trace(R);
  if (tr > 0) {
    const double s = std::sqrt(tr + 1.0) * 2;
    w = 0.25 * s, x = (R(2, 1) - R(1, 2)) / s, y = (R(0, 2) - R(2, 0)) / s, z = (R(1, 0) - R(0, 1)) / s;
  } else if (R(0, 0) > R(1, 1) && R(0, 0) > R(2, 2)) {
    const double s = std::sqrt(1.0 + R(0, 0) - R(1, 1) - R(2, 2)) * 2;
    w = (R(2, 1) - R(1, 2)) / s, x = 0.25 * s, y = (R(0, 1) + R(1, 0)) / s, z = (R(0, 2) + R(2, 0)) / s;
  } else if (R(1, 1) > R(2, 2)) {
    const double s = std::sqrt(1.0 + R(1, 1) - R(0, 0) - R(2, 2)) * 2;
    w = (R(0, 2) - R(2, 0)) / s, x = (R(0, 1) + R(1, 0)) / s, y = 0.25 * s, z = (R(1, 2) + R(2, 1)) / s;
  } else {
    const double s = std::sqrt(1.0 + R(2, 2) - R(0, 0) - R(1, 1)) * 2;
    w = (R(1, 0) - R(0, 1)) / s, x = (R(0, 2) + R(2, 0)) / s, y = (R(1, 2) + R(2, 1)) / s, z = 0.25 * s;
  }
  const cv::Point3d& p = pose.position[static_cast<size_t>(j)];
  return {{"rotation_zxy_deg", {e[0], e[1], e[2]}}, {"quaternion_wxyz", {w, x, y, z}}, {"position", {p.x, p.y, p.z}}};
}

class MocapApp final : public App {
 public:
  MocapApp(const MocapAppOptions& opt, const AppContext& ctx) : opt_(opt) {
    if (ctx.calibration.empty())
      throw InputError(
          "mocap: needs the stereo rig's calibration (--calibration rig.yml from 'handsight calibrate stereo')");
    StereoRig rig = StereoRig::read(ctx.calibration, "calibration '" + ctx.calibration.origin + "'");
    tracker_ = std::make_unique<MocapTracker>(std::move(rig), opt);
  }

  void process(const Frame& f, AppOutput& out) override {
    if (f.right.empty()) throw InputError("mocap: needs stereo frames (a stereo source or sim:mocap)");
    tracker_->process(f.color, f.right, f.timestamp);
    ++frames_;
    if (frames_ == 1) first_t_ = f.timestamp;
    last_t_ = f.timestamp;
    const auto& eff = tracker_->effectors();
    const auto& pose = tracker_->pose();
    if (tracker_->calibration() != "pending" && !calibration_reported_) {
      calibration_reported_ = true;
      Event e = Event::make(tracker_->calibration() == "pose" ? EventType::Status : EventType::Warning, "mocap",
                            f.index, f.timestamp);
      e.label = "calibration";
      e.data["calibration"] = tracker_->calibration();
      if (!tracker_->calibration_note().empty()) e.data["note"] = tracker_->calibration_note();
      const auto& L = tracker_->skeleton()->lengths();
      e.data["lengths_mm"] = {{"upper_arm", L.upper_arm}, {"forearm", L.forearm}, {"clavicle", L.clavicle},
                              {"spine", L.spine},         {"neck", L.neck},       {"palm", L.palm}};
      out.events.push_back(std::move(e));
    }
    // A BVH frame for every processed frame: the solved pose, else the last one held (the rest
    // pose before the first), so the take keeps the source's timing.
    if (!opt_.record.empty()) {
      if (!recorder_) recorder_ = std::make_unique<ik::BvhRecorder>(rest_skeleton_, 1.0 / 30);
      if (pose)
        recorder_->add(*pose);
      else
        recorder_->hold();
    }
    if (pose) ++skeleton_frames_;
    static constexpr int kChains[3][4] = {{ik::kHips, ik::kSpine, ik::kNeck, ik::kHead},
                                          {ik::kLeftShoulder, ik::kLeftArm, ik::kLeftForeArm, ik::kLeftHand},
                                          {ik::kRightShoulder, ik::kRightArm, ik::kRightForeArm, ik::kRightHand}};
    for (int k = 0; k < 3; ++k) {
      const MocapEffectorState& s = eff[static_cast<size_t>(k)];
      if (!s.valid) continue;
      Event e = Event::make(k == kMocapHead ? EventType::Head : EventType::Hand, "mocap", f.index, f.timestamp);
      e.id = k;
      if (k != kMocapHead) e.label = mocap_effector_name(k);
      e.world = s.world;
      if (tracker_->labels().known[static_cast<size_t>(k)]) e.image = tracker_->labels().image[static_cast<size_t>(k)];
      e.data["measured"] = s.measured;
      if (k == kMocapHead) e.data["face"] = tracker_->labels().face_detected;
      if (pose) {
        nlohmann::json joints = nlohmann::json::object();
        for (int j : kChains[k]) joints[ik::joint_name(j)] = joint_json(*pose, j);
        e.data["joints"] = std::move(joints);
        e.data["ik_error_mm"] = k == kMocapHead ? pose->head_error_mm : pose->hand_error_mm[static_cast<size_t>(k - 1)];
        if (k != kMocapHead) e.data["stretched"] = pose->stretched[static_cast<size_t>(k - 1)];
      }
      out.events.push_back(std::move(e));
    }
    if (opt_.annotate) tracker_->draw(f.color, f.right, out.annotated);
  }

  void finish(AppOutput& out) override {
    if (opt_.record.empty()) return;
    if (!recorder_) {  // no frame was processed
      Event e = Event::make(EventType::Warning, "mocap", -1, last_t_);
      e.label = "nothing_recorded";
      e.data["bvh"] = opt_.record;
      e.data["reason"] = "no frame was processed; nothing written";
      out.events.push_back(std::move(e));
      return;
    }
    if (skeleton_frames_ == 0) {  // the take is the rest pose throughout: say why
      Event e = Event::make(EventType::Warning, "mocap", -1, last_t_);
      e.label = "rest_pose_only";
      e.data["bvh"] = opt_.record;
      e.data["reason"] = "the head and both hands were never tracked together; the BVH holds the rest pose";
      out.events.push_back(std::move(e));
    }
    // The hierarchy of the skeleton the poses were solved on (the calibrated lengths).
    if (const ik::Skeleton* sk = tracker_->skeleton()) recorder_->set_skeleton(*sk);
    // The frame time is the source's: the mean interval of the frames' timestamps.
    double frame_time = 1.0 / 30;
    if (frames_ > 1 && last_t_ > first_t_) frame_time = (last_t_ - first_t_) / static_cast<double>(frames_ - 1);
    recorder_->set_frame_time(frame_time);
    recorder_->save(opt_.record);
    Event e = Event::make(EventType::Status, "mocap", -1, last_t_);
    e.label = "recorded";
    e.data["bvh"] = opt_.record;
    e.data["frames"] = recorder_->frames();
    e.data["frame_time_s"] = frame_time;
    out.events.push_back(std::move(e));
  }

  nlohmann::json summary() const override {
    return {{"frames", frames_},
            {"skeleton_frames", skeleton_frames_},
            {"calibration", tracker_->calibration()},
            {"bvh_frames", recorder_ ? recorder_->frames() : 0}};
  }
  std::vector<const Stage*> stages() const override { return tracker_->stages(); }

 private:
  MocapAppOptions opt_;
  std::unique_ptr<MocapTracker> tracker_;
  std::unique_ptr<ik::BvhRecorder> recorder_;
  ik::Skeleton rest_skeleton_{ik::BodyLengths::from_height(opt_.skeleton.height_mm)};
  int64_t frames_ = 0, skeleton_frames_ = 0;
  double first_t_ = 0, last_t_ = 0;
  bool calibration_reported_ = false;
};

}  // namespace

AppSpec mocap_app_spec() {
  AppSpec s;
  s.name = "mocap";
  s.summary = "stereo head-and-hands motion capture driving an IK skeleton, BVH out (seed 001)";
  s.default_source = "sim:mocap?calibration=1&distance=1600&seed=6";
  s.demo_frames = 240;
  s.create = [](const AppContext& ctx) -> std::unique_ptr<App> {
    return std::make_unique<MocapApp>(mocap_app_schema().read(ctx.config), ctx);
  };
  s.options = [] { return mocap_app_schema().rows(); };
  return s;
}

}  // namespace handsight
