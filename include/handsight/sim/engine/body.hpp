#pragma once
// A person for the rig scenes (mocap, depth): a head (ellipsoid carrying a real face
// texture from the opencv-doc sample video, detectable by OpenCV's frontal-face Haar
// cascade), neck, torso and two arms (capsules; sleeves, bare forearms), and two bare hands
// posed by the hand model (hand.hpp), all drawn by the one ray-caster (render.hpp).
#include <array>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "handsight/sim/engine/render.hpp"
#include "handsight/sim/engine/rig.hpp"
#include "handsight/sim/hand.hpp"

namespace handsight::sim {

/// Face pictures cut from /usr/share/doc/opencv-doc/examples/data/Megamind.avi: a head-sized
/// crop (hair to chin) per variant. Loaded once per scene.
class FaceTextures {
 public:
  /// Throws SourceError naming the file when the video is missing or unreadable.
  static FaceTextures load();
  static std::string video_path();
  int count() const { return static_cast<int>(crops_.size()); }
  const cv::Mat& crop(int i) const { return crops_[static_cast<size_t>(i % count())]; }

 private:
  std::vector<cv::Mat> crops_;  ///< CV_8UC3, head crops
};

/// What stays fixed for a person over a stream.
struct PersonLook {
  int face = 0;                  ///< FaceTextures index
  int skin_tone = 1;             ///< skin_tones() index
  cv::Vec3b shirt{150, 90, 60};  ///< BGR
  cv::Vec3b hair{30, 38, 52};
  cv::Vec3d head_radii{78, 102, 92};  ///< mm: half width, half height, half depth
  double shoulder_half_width = 185;
  double upper_arm = 290, forearm = 260;
};

/// One hand of the person in one frame.
struct PersonHand {
  bool visible = true;
  HandSide side = HandSide::Right;
  HandPose pose;
  HandTransform where;  ///< palm centre placement, camera frame
};

/// The person's posture in one frame (camera frame, mm).
struct PersonState {
  cv::Point3d head_center{0, -120, 1000};
  cv::Matx33d head_R = cv::Matx33d::eye();  ///< local head frame: x right, y down, z backwards
  cv::Point3d chest{0, 230, 1050};          ///< torso ellipsoid centre
  cv::Matx33d body_R = cv::Matx33d::eye();  ///< torso orientation
  std::array<PersonHand, 2> hands;          ///< [0] = the person's right hand, [1] = left
};

/// A posed person ready to draw and to report.
struct PosedPerson {
  PersonState state;
  std::array<std::optional<PosedHand>, 2> hands;
  std::array<cv::Point3d, 2> shoulders, elbows;
  /// Centre of the face on the head's front surface (what a face detector sees, mid-face).
  cv::Point3d face_point;
};

/// Poses the person: hands through `models`, elbows by two-bone IK from shoulder to wrist.
PosedPerson pose_person(const PersonLook& look, const PersonState& s, const std::array<HandModel, 2>& models);

/// Lighting for a person lit from `to_light` (camera frame): matte, a little more ambient
/// than the default so the face picture stays recognisable.
Lighting person_lighting(const cv::Vec3d& to_light);

/// Draws the person into `t` (z-buffered) with the rasteriser's lighting: head, torso and
/// arms, then each hand (label_base 1 for hands[0], 33 for hands[1]) motion-blurred by its
/// image displacement during the exposure `hand_motion_px[i]` over what is behind it.
void draw_person(const Rasterizer& r, RenderTarget& t, const PosedPerson& p, const PersonLook& look,
                 const FaceTextures& faces, const std::array<cv::Point2d, 2>& hand_motion_px);
/// ... without motion blur. (An overload, not a default argument `= {}`: clang 14 then leaves
/// cv::Point_'s inline constructor unemitted and the sanitizer build fails to link.)
inline void draw_person(const Rasterizer& r, RenderTarget& t, const PosedPerson& p, const PersonLook& look,
                        const FaceTextures& faces) {
  draw_person(r, t, p, look, faces, std::array<cv::Point2d, 2>{cv::Point2d(0, 0), cv::Point2d(0, 0)});
}

/// The same hand / person seen from another camera: X' = pose.apply(X).
PosedHand transformed(const PosedHand& h, const RigidPose& pose);
PosedPerson transformed(const PosedPerson& p, const RigidPose& pose);

/// Bilinear sample of a CV_8UC3 image at (x, y) as floats, clamped at the border.
cv::Vec3f sample_bilinear(const cv::Mat& img, double x, double y);

}  // namespace handsight::sim
