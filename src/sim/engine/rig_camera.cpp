// RigCamera: one camera of a rig scene (ray-caster, target, imaging chain, backdrop).
#include "handsight/sim/engine/rig_camera.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace handsight::sim {

void RigCamera::init(const CameraModel& cam, const RigidPose& pose, uint64_t noise_seed) {
  from_world = pose;
  raster_.emplace(cam);
  imager_.emplace(noise_seed);
  raster_->clear(target);
  bg_color = cv::Mat(cam.size, CV_8UC3, cv::Scalar(60, 60, 60));
  bg_z = cv::Mat::zeros(cam.size, CV_32FC1);
  bg_label = cv::Mat::zeros(cam.size, CV_8UC1);
}

void RigCamera::set_backdrop(const cv::Mat& photo, double distance, double brightness, const cv::Vec3f& tint) {
  const double W = 2 * distance, mm_per_px = W / photo.cols, H = photo.rows * mm_per_px;
  const cv::Point3d origin_world(-W / 2, -H / 2, distance);
  const cv::Point3d origin = from_world.apply(origin_world);
  const cv::Vec3d au = from_world.R * cv::Vec3d(mm_per_px, 0, 0), av = from_world.R * cv::Vec3d(0, mm_per_px, 0);
  const PlaneMap m = map_plane(raster(), origin, au, av);
  cv::Mat lit;
  photo.convertTo(lit, CV_8UC3, brightness);
  cv::remap(lit, bg_color, m.u, m.v, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(50, 50, 50));
  if (tint != cv::Vec3f(1, 1, 1))
    cv::transform(bg_color, bg_color, cv::Matx33f(tint[0], 0, 0, 0, tint[1], 0, 0, 0, tint[2]));
  bg_z = m.z.clone();
  bg_label = cv::Mat::zeros(size(), CV_8UC1);
}

void RigCamera::begin() {
  bg_color.copyTo(target.color);
  bg_z.copyTo(target.depth);
  bg_label.copyTo(target.label);
}

void RigCamera::draw_moving_hand(const PosedHand& hand, const HandAppearance& look, cv::Point2d motion_px,
                                 const std::function<void()>& before_blur) {
  const double blur = std::hypot(motion_px.x, motion_px.y);
  if (blur >= kMinMotionBlurPx) target.color.copyTo(still_);
  draw_hand(raster(), target, hand, look, 1);
  draw_arm_beyond(raster(), target, hand, look.sleeve);
  if (before_blur) before_blur();
  if (blur < kMinMotionBlurPx) return;
  cv::Mat moving = hand_mask(target.label, 1);
  moving.setTo(255, target.label == kLabelArm);
  motion_blur(target.color, still_, moving, motion_px, blur);
}

void RigCamera::finish(const ImagingParams& p, uint64_t frame_seed) { imager_->apply(target.color, p, frame_seed); }

bool RigCamera::sees(const cv::Point3d& X, double tol) const {
  const cv::Point3d p = from_world.apply(X);
  if (p.z <= 0) return false;
  const cv::Point2d px = camera().project(p);
  const int x = cvRound(px.x), y = cvRound(px.y);
  if (x < 0 || y < 0 || x >= size().width || y >= size().height) return false;
  const float z = target.depth.at<float>(y, x);
  return z <= 0 || z > p.z - tol;
}

cv::Rect RigCamera::label_bounds(int lo, int hi) const {
  cv::Mat mask;
  cv::inRange(target.label, cv::Scalar(lo), cv::Scalar(hi), mask);
  return cv::boundingRect(mask);
}

cv::Matx33d hand_rotation(const cv::Vec3d& finger_dir, const cv::Vec3d& palm_dir) {
  const cv::Vec3d y = -cv::normalize(finger_dir);
  cv::Vec3d z = -palm_dir;
  z = cv::normalize(z - y * z.dot(y));
  const cv::Vec3d x = y.cross(z);
  return cv::Matx33d(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
}

HandTransform place_keypoint(const HandModel& model, const HandPose& pose, const cv::Matx33d& R,
                             const cv::Point3d& target, int keypoint) {
  HandTransform w;
  w.R = R;
  w.t = {0, 0, 0};
  const cv::Point3d k = model.keypoints3d(pose, w)[static_cast<size_t>(keypoint)];
  w.t = cv::Vec3d(target.x - k.x, target.y - k.y, target.z - k.z);
  return w;
}

void draw_arm_beyond(const Rasterizer& r, RenderTarget& t, const PosedHand& hand, const cv::Vec3b& sleeve,
                     double length_mm) {
  Surface s;
  s.bgr = cv::Vec3f(sleeve[0], sleeve[1], sleeve[2]);
  s.label = kLabelArm;
  for (const auto& c : hand.capsules) {
    if (c.part != kPartForearm) continue;
    const cv::Vec3d w = to_vec(hand.keypoints[0]);
    cv::Vec3d near = to_vec(c.a), far = to_vec(c.b);
    if (cv::norm(near - w) > cv::norm(far - w)) std::swap(near, far);
    const cv::Vec3d dir = cv::normalize(far - near);
    r.capsule(t, to_point(far - dir * 10.0), to_point(far + dir * length_mm), c.radius * 1.12, s);
  }
}

nlohmann::json keypoints_json(const PosedHand& h) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& k : h.keypoints) a.push_back(jxyz(k));
  return a;
}

}  // namespace handsight::sim
