// A person for the rig scenes: textured head, torso, arms and two hands.
#include "handsight/sim/engine/body.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "handsight/core/error.hpp"
#include "handsight/sim/engine/imaging.hpp"

namespace handsight::sim {

std::string FaceTextures::video_path() { return "/usr/share/doc/opencv-doc/examples/data/Megamind.avi"; }

FaceTextures FaceTextures::load() {
  const std::string path = video_path();
  if (!std::filesystem::exists(path))
    throw SourceError("face texture video '" + path + "': missing (install the Debian package opencv-doc)");
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);  // a file: not every backend (see io/file_sources.cpp)
  if (!cap.isOpened()) throw SourceError("face texture video '" + path + "': cannot be opened");
  // Frames with a frontal face and the face box OpenCV's Haar cascade finds there (x, y, size).
  struct Pick {
    int frame, x, y, size;
  };
  const Pick picks[] = {{40, 219, 164, 169}, {120, 365, 166, 186}};
  FaceTextures t;
  cv::Mat frame;
  int index = 0;
  for (const auto& p : picks) {
    while (index <= p.frame) {
      if (!cap.read(frame))
        throw SourceError("face texture video '" + path + "': ends before frame " + std::to_string(p.frame));
      ++index;
    }
    const double cx = p.x + p.size * 0.5, cy = p.y + p.size * 0.5 - 0.1 * p.size;
    const double w = 1.2 * p.size, h = 1.5 * p.size;
    cv::Rect r(cvRound(cx - w / 2), cvRound(cy - h / 2), cvRound(w), cvRound(h));
    r &= cv::Rect(0, 0, frame.cols, frame.rows);
    // Brighten a little: the film is dark and the sim adds its own lighting.
    cv::Mat crop;
    frame(r).convertTo(crop, CV_8UC3, 1.25, 8);
    t.crops_.push_back(crop);
  }
  return t;
}

cv::Vec3f sample_bilinear(const cv::Mat& img, double x, double y) {
  x = std::clamp(x, 0.0, img.cols - 1.001);
  y = std::clamp(y, 0.0, img.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
  const auto* r0 = img.ptr<cv::Vec3b>(y0);
  const auto* r1 = img.ptr<cv::Vec3b>(y0 + 1);
  const cv::Vec3f a = cv::Vec3f(r0[x0]) * (1 - fx) + cv::Vec3f(r0[x0 + 1]) * fx;
  const cv::Vec3f b = cv::Vec3f(r1[x0]) * (1 - fx) + cv::Vec3f(r1[x0 + 1]) * fx;
  return a * (1 - fy) + b * fy;
}

PosedHand transformed(const PosedHand& h, const RigidPose& T) {
  PosedHand o = h;
  for (auto& k : o.keypoints) k = T.apply(k);
  o.palm_center = T.apply(h.palm_center);
  o.palm_normal = T.R * h.palm_normal;
  o.finger_axis = T.R * h.finger_axis;
  for (auto& c : o.capsules) {
    c.a = T.apply(c.a);
    c.b = T.apply(c.b);
  }
  return o;
}

PosedPerson transformed(const PosedPerson& p, const RigidPose& T) {
  PosedPerson o = p;
  o.state.head_center = T.apply(p.state.head_center);
  o.state.head_R = T.R * p.state.head_R;
  o.state.chest = T.apply(p.state.chest);
  o.state.body_R = T.R * p.state.body_R;
  for (int i = 0; i < 2; ++i) {
    o.shoulders[i] = T.apply(p.shoulders[i]);
    o.elbows[i] = T.apply(p.elbows[i]);
    if (p.hands[i]) o.hands[i] = transformed(*p.hands[i], T);
    o.state.hands[i].where.R = T.R * p.state.hands[i].where.R;
    o.state.hands[i].where.t = T.apply(p.state.hands[i].where.t);
  }
  o.face_point = T.apply(p.face_point);
  return o;
}

namespace {
// Elbow of a two-bone arm from shoulder S to wrist W, bending towards `hint`.
cv::Point3d solve_elbow(const cv::Vec3d& S, const cv::Vec3d& W, double l1, double l2, const cv::Vec3d& hint) {
  cv::Vec3d d = W - S;
  double L = cv::norm(d);
  if (L < 1e-6) return to_point(S + hint * l1);
  const cv::Vec3d u = d / L;
  L = std::min(L, l1 + l2 - 1e-3);
  const double a = (l1 * l1 - l2 * l2 + L * L) / (2 * L);  // along the shoulder-wrist line
  const double h = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  cv::Vec3d perp = hint - u * hint.dot(u);
  const double pn = cv::norm(perp);
  perp = pn > 1e-9 ? perp / pn : cv::Vec3d(0, 1, 0);
  return to_point(S + u * a + perp * h);
}
}  // namespace

PosedPerson pose_person(const PersonLook& look, const PersonState& s, const std::array<HandModel, 2>& models) {
  PosedPerson p;
  p.state = s;
  const cv::Vec3d chest = to_vec(s.chest);
  // The torso's up direction follows the head a little; shoulders sit at its top.
  for (int i = 0; i < 2; ++i) {
    const double side = i == 0 ? -1.0 : 1.0;  // person's right hand appears at image left
    p.shoulders[i] = to_point(chest + s.body_R * cv::Vec3d(side * look.shoulder_half_width, -170, 10));
    const auto& h = s.hands[i];
    if (!h.visible) {
      p.elbows[i] = to_point(to_vec(p.shoulders[i]) + cv::Vec3d(side * 30, look.upper_arm, 0));
      continue;
    }
    p.hands[i] = models[i].pose(h.pose, h.where, /*with_forearm=*/false);
    const cv::Vec3d wrist = to_vec(p.hands[i]->keypoints[0]);
    p.elbows[i] =
        solve_elbow(to_vec(p.shoulders[i]), wrist, look.upper_arm, look.forearm, cv::Vec3d(side * 0.6, 0.8, 0.3));
  }
  const cv::Vec3d front = s.head_R * cv::Vec3d(0, 0.05 * look.head_radii[1], -look.head_radii[2]);
  p.face_point = to_point(to_vec(s.head_center) + front);
  return p;
}

Lighting person_lighting(const cv::Vec3d& to_light) {
  Lighting l;
  l.direction = to_light;
  l.ambient = 0.42;
  l.diffuse = 0.62;
  return l;
}

void draw_person(const Rasterizer& r, RenderTarget& t, const PosedPerson& p, const PersonLook& look,
                 const FaceTextures& faces, const std::array<cv::Point2d, 2>& hand_motion_px) {
  const int tone = look.skin_tone % static_cast<int>(skin_tones().size());
  const cv::Vec3b skin = skin_tones()[static_cast<size_t>(tone)].bgr;
  auto matte = [](const cv::Vec3b& albedo, uint8_t label) {
    Surface s;
    s.bgr = cv::Vec3f(albedo[0], albedo[1], albedo[2]);
    s.label = label;
    return s;
  };
  // Arms: forearm (bare skin, wrist to elbow) and upper arm (sleeve).
  for (int i = 0; i < 2; ++i) {
    if (p.hands[i]) r.capsule(t, p.hands[i]->keypoints[0], p.elbows[i], 26, matte(skin, kLabelArm));
    r.capsule(t, p.elbows[i], p.shoulders[i], 42, matte(look.shirt, kLabelArm));
  }
  // Head: the face picture mapped orthographically onto the front of the ellipsoid; the
  // picture carries its own shading, so it glows a little (kept recognisable), the hair not.
  const cv::Mat& tex = faces.crop(look.face);
  const cv::Vec3d rad = look.head_radii;
  const cv::Vec3f hair(look.hair[0], look.hair[1], look.hair[2]);
  r.ellipsoid(t, p.state.head_R, p.state.head_center, rad, matte(look.hair, kLabelHead),
              [&](const cv::Vec3d& q, Surface& s) {
                const double front = -q[2] / rad[2];  // 1 at the face centre, 0 at the ears
                if (front <= -0.05) return;
                const cv::Vec3f c = sample_bilinear(tex, (0.5 + 0.5 * q[0] / rad[0]) * (tex.cols - 1),
                                                    (0.5 + 0.5 * q[1] / rad[1]) * (tex.rows - 1));
                const float w = static_cast<float>(std::clamp((front + 0.05) / 0.3, 0.0, 1.0));
                s.bgr = c * w + hair * (1 - w);
                s.emissive = 0.57f * w;
              });
  // Neck and torso.
  const cv::Vec3d chest = to_vec(p.state.chest);
  cv::Vec3b neck;
  for (int k = 0; k < 3; ++k) neck[k] = static_cast<uint8_t>(skin[k] * 0.92);
  r.capsule(t, to_point(to_vec(p.state.head_center) + p.state.head_R * cv::Vec3d(0, rad[1] * 0.6, 0.2 * rad[2])),
            to_point(chest + p.state.body_R * cv::Vec3d(0, -200, 10)), 45, matte(neck, kLabelTorso));
  r.ellipsoid(t, p.state.body_R, p.state.chest, {look.shoulder_half_width + 15, 280, 110},
              matte(look.shirt, kLabelTorso));
  // Hands last, each blurred over what is behind it.
  HandAppearance a = HandAppearance::skin(tone);
  a.forearm = false;
  cv::Mat still;
  for (int i = 0; i < 2; ++i) {
    if (!p.hands[i]) continue;
    const cv::Point2d m = hand_motion_px[i];
    const double blur = std::hypot(m.x, m.y);
    if (blur >= kMinMotionBlurPx) t.color.copyTo(still);
    draw_hand(r, t, *p.hands[i], a, 1 + kLabelsPerHand * i);
    if (blur >= kMinMotionBlurPx) motion_blur(t.color, still, hand_mask(t.label, 1 + kLabelsPerHand * i), m, blur);
  }
}

}  // namespace handsight::sim
