#pragma once
// The desk app's stages (see include/handsight/apps/desk/desk.hpp for the pipeline).
#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/apps/desk/desk.hpp"
#include "handsight/core/stage.hpp"
#include "handsight/geometry/triangulation.hpp"
#include "handsight/segment/skin.hpp"

namespace handsight::desk {

struct Views {
  std::array<cv::Mat, 2> image;  ///< left, right (BGR or grey), borrowed
};

struct Masks {
  std::array<cv::Mat, 2> hand;  ///< CV_8UC1, 255 = hand pixel inside the searched area
  std::array<cv::Mat, 2> edge;  ///< CV_8UC1, 255 = last pixels of the searched area
};

struct Contours {
  std::array<std::vector<ChainContour>, 2> views;
  std::array<std::vector<std::vector<uint8_t>>, 2> on_edge;  ///< per contour, per point
};

struct Tips {
  std::array<std::vector<DeskTip>, 2> views;
};

struct Tracks {
  std::vector<DeskTrack> tracks;
  double t = 0;  ///< frame time, s
};

struct Pointers {
  std::vector<DeskPointer> pointers;
  std::vector<std::pair<int, TouchHysteresis::Step>> steps;
};

/// Luminance threshold inside the screen area (per view polygon), optionally only inside windows.
class BlobStage final : public StageOf<Views, Masks> {
 public:
  BlobStage(const DeskBlobOptions& o, const StereoRig& rig, const geometry::ScreenCalibration& screen);
  /// Windows (per view) for the next frame; empty = the whole screen area.
  void set_windows(std::array<std::vector<cv::Rect>, 2> w) { windows_ = std::move(w); }
  const std::array<std::vector<cv::Point>, 2>& screen_polygons() const { return polygon_; }
  /// False where view v's picture was unknown at image point p when the last frame's hand mask
  /// was made (the start-up warm-up).
  bool known(int v, const cv::Point2d& p) const;
  /// The grey threshold used on the last frame per view (luminance = fixed or otsu).
  const std::array<int, 2>& thresholds() const { return threshold_; }

 protected:
  void process(const Views& in, Masks& out) override;

 private:
  DeskBlobOptions opt_;
  std::array<std::vector<cv::Point>, 2> polygon_;
  std::array<cv::Mat, 2> area_, area_edge_;  ///< screen area and its edge band per view
  std::array<cv::Rect, 2> area_box_;         ///< bounding box of the screen area (the picture model's work)
  std::array<std::vector<cv::Rect>, 2> windows_;
  std::array<int, 2> threshold_{0, 0};
  void learn_picture(int v, const cv::Mat& img, const cv::Mat& hand);
  /// The components of `hand` (the screen area's box) that touch the screen area's edge band.
  const cv::Mat& hands_entering(int v, const cv::Mat& hand);
  std::array<cv::Mat, 2> picture_, picture8_;  ///< learnt screen picture per view (CV_32FC3 / CV_8UC3)
  std::array<cv::Mat, 2> unknown_;             ///< 255 where the picture has never been seen without the hand
  std::array<cv::Mat, 2> unknown_used_;        ///< unknown_ as the last frame's mask was made (warm-up only)
  std::array<int64_t, 2> frames_{0, 0};
  std::array<cv::Mat, 2> unknown_age_;  ///< updates a pixel has stayed unknown under the hand
  cv::Mat gray_, roi_, kernel_, close_kernel_, dark_, closed_, guard_kernel_, diff3_, diff_, guard_, free_, fresh_,
      skin_, hsv_, labels_, entering_;
  std::vector<uchar> entering_label_;
  SkinLut skin_lut_;
};

class ContourStage final : public StageOf<Masks, Contours> {
 public:
  explicit ContourStage(const DeskFingertipOptions& o) : StageOf("contour"), opt_(o) {}

 protected:
  void process(const Masks& in, Contours& out) override;

 private:
  DeskFingertipOptions opt_;
};

class FingertipStage final : public StageOf<Contours, Tips> {
 public:
  explicit FingertipStage(const DeskFingertipOptions& o) : StageOf("fingertip"), opt_(o) {}

 protected:
  void process(const Contours& in, Tips& out) override;

 private:
  /// end_fit: the tip, axis and half width from the outline around contour point i.
  void fit_end(const ChainContour& cc, int i, DeskTip& t);
  DeskFingertipOptions opt_;
  std::vector<Dcv> scratch_;
};

/// Pairs left/right tips, triangulates, filters each fingertip and keeps identities.
class StereoStage final : public StageOf<Tips, Tracks> {
 public:
  StereoStage(const DeskTrackOptions& o, const StereoRig& rig, const geometry::Plane& plane)
      : StageOf("3d"), opt_(o), tri_(rig), rig_(rig), plane_(plane) {}
  void set_time(double t) { t_ = t; }
  /// Predicted positions (mm) of the live fingertips for the next frame at time t.
  std::vector<cv::Point3d> predictions(double t) const;

 protected:
  void process(const Tips& in, Tracks& out) override;

 private:
  /// cap_model: the apex of the finger's round end from the triangulated outline end X.
  cv::Point3d cap_apex(const cv::Point3d& X, const DeskTip& left) const;
  struct Live {
    DeskTrack track;
    track::ConstantVelocityKalman filter;
    track::ConstantVelocityKalman apex_filter;  ///< the same filter on the apex (DeskTrack::apex)
    double t = 0;
  };
  DeskTrackOptions opt_;
  geometry::RigTriangulator tri_;
  StereoRig rig_;
  geometry::Plane plane_;
  std::vector<Live> live_;
  int next_id_ = 0;
  double t_ = 0;
};

class TouchStage final : public StageOf<Tracks, Pointers> {
 public:
  TouchStage(const DeskTouchOptions& o, const geometry::ScreenCalibration& screen, const StereoRig& rig)
      : StageOf("touch"), opt_(o), screen_(screen), rig_(rig) {}

 protected:
  void process(const Tracks& in, Pointers& out) override;

 private:
  struct State {
    int track = -1;
    TouchHysteresis touch;
    int touch_id = -1;
    double peak_mm = -1e9;      ///< highest plane distance measured (require_hover's descent)
    DeskPointer last;           ///< for the touch_up of a fingertip that was lost
    cv::Point2d decided{0, 0};  ///< last screen point of the point decisions are made on (DeskTrack::world)
    int lost_frames = 0;        ///< frames since its track ended (held touches, grace_frames)
  };
  DeskTouchOptions opt_;
  const geometry::ScreenCalibration& screen_;
  const StereoRig& rig_;
  std::vector<State> states_;
  /// A track that ended not touching: where, how high it was measured, frames since.
  struct Ended {
    cv::Point2d screen;
    double peak_mm = -1e9;
    int frames = 0;
  };
  std::vector<State> held_;   ///< touches whose track ended, waiting grace_frames for a new one
  std::vector<Ended> ended_;  ///< for descent_carry_frames
  int next_touch_ = 0;
};

}  // namespace handsight::desk
