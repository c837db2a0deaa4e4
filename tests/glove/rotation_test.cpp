// The glove's 3-D rotation and the patch-shape term, against geometry built directly: patch
// points of a hand model projected through a pinhole at known rotations and places.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/config.hpp"
#include "handsight/eval/glove_capture.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/geometry/rotation.hpp"
#include "handsight/io/sources.hpp"

using namespace handsight;

namespace {

// A hand's patch sites (mm, hand frame: x right, y down, z away from the camera): five
// fingertips, the palm disc in front, no back patch (it faces away), the wrist band. The
// thumb and palm stand out of the fingers' plane, so a turn about y moves them apart.
const std::vector<cv::Vec3d> kSites = {{-48, -22, -18}, {-26, -86, 0},  {-6, -94, 0}, {14, -88, 0},
                                       {32, -70, 0},    {-6, -24, -14}, {0, 0, 0},    {-4, 58, 4}};
constexpr int kBack = 6;

const CameraModel& camera() {
  static const CameraModel c = CameraModel::from_hfov({640, 480}, 62);
  return c;
}

/// The identifier of the hand at `rotation` (degrees) whose centre projects to `center`
/// (pixels), 500 mm away: every site but the back, each an area of 400 px.
PoseIdentifier seen(const cv::Vec3d& rotation, const cv::Point2d& center, cv::Point2d* center_out = nullptr) {
  const cv::Matx33d R = rotation_xyz_deg(rotation);
  const cv::Point3d ray = camera().ray(center);
  const cv::Vec3d t = cv::Vec3d(ray.x, ray.y, ray.z) * 500.0;
  std::vector<ColorObservation> obs(kSites.size());
  for (size_t c = 0; c < kSites.size(); ++c) {
    if (static_cast<int>(c) == kBack) continue;
    const cv::Vec3d p = R * kSites[c] + t;
    obs[c].centroid = camera().project({p[0], p[1], p[2]});
    obs[c].area = 400;
  }
  if (center_out) *center_out = camera().project({t[0], t[1], t[2]});
  PoseIdentifier id;
  compute_identifier(obs, 50, id);
  return id;
}

PoseLibrary library_at_centre(const Palette& pal, const std::vector<cv::Vec3d>& rotations) {
  PoseLibrary lib;
  for (const auto& c : pal.colors) lib.color_names.push_back(c.name);
  for (const auto& rot : rotations) {
    cv::Point2d centre;
    const PoseIdentifier id = seen(rot, {319.5, 239.5}, &centre);
    lib.add(PoseLibraryEntry::from_identifier(id, "open", rot, &centre));
  }
  return lib;
}

}  // namespace

TEST(GloveRotation, RenderedHandsAreReportedAtTheirOwnRotationWhereverTheyAreInTheView) {
  // sim:glove turns the hand by its nominal rotation about the camera's axes and moves it over
  // the whole view; the library's entries were captured elsewhere in the view, so a hand off
  // the axis looks turned by its viewing ray's angle (up to 27 degrees at the edge). Scored
  // against the stream's truth on the frames whose pose is right: the matched entry's own
  // rotation, and the rotation carried over the two rays and the fit's in-plane turn.
  double share[2] = {0, 0};
  for (const bool from_view : {false, true}) {
    Config c;
    c.set_override("rotation_from_view", from_view ? "true" : "false");
    GloveTracker tracker = make_glove_tracker(c);
    auto src = open_source("sim:glove?frames=360&seed=7&clutter=0&drift=0&poses=open_palm,fist,point,victory,call");
    GloveResult r;
    Frame f;
    int right_pose = 0, right_rotation = 0, off_axis = 0;
    while (src->read(f)) {
      tracker.process(f.color, r);
      const auto& t = f.truth;
      if (t.value("transition", false) || !r.match.valid()) continue;
      if (tracker.library().entries[r.match.entry].pose != t["pose"].get<std::string>()) continue;
      ++right_pose;
      const cv::Vec3d truth(t["rotation"][0].get<double>(), t["rotation"][1].get<double>(),
                            t["rotation"][2].get<double>());
      right_rotation += r.rotation == truth;
      off_axis += std::abs(t["hand"]["center"][0].get<double>() - 319.5) > 120;
    }
    ASSERT_GT(right_pose, 150);
    ASSERT_GT(off_axis, 40);  // the stream does take the hand far off the axis
    share[from_view] = static_cast<double>(right_rotation) / right_pose;
  }
  RecordProperty("uncorrected", std::to_string(share[0]));
  RecordProperty("corrected", std::to_string(share[1]));
  EXPECT_GT(share[1], 0.9);
  EXPECT_GT(share[1], share[0] + 0.03);
}

TEST(GloveRotation, AtTheCentreTheEstimateIsTheEntrysRotationTurnedInThePlane) {
  // Same place as the entry, the hand turned 20 degrees in the image plane: the estimate is the
  // entry's rotation composed with Rz(fit angle), the fit's angle being the turn.
  const Palette pal = palette_from_sim_glove();
  const PoseLibrary lib = library_at_centre(pal, {{0, 0, 0}});
  GloveTracker tracker(pal, lib, {});
  GloveResult r;
  tracker.match_identifier(seen({0, 0, 20}, {319.5, 239.5}), r);
  ASSERT_TRUE(r.match.valid());
  EXPECT_NEAR(r.placement.angle_deg, 20, 1e-6);
  EXPECT_LT(cv::norm(r.rotation_estimate - cv::Vec3d(0, 0, 20)), 1e-6);
  EXPECT_EQ(r.rotation, cv::Vec3d(0, 0, 0));  // the library's only rotation
}

TEST(GloveLibraryBuild, ParallelRendersGiveTheSameLibraryAndBlobMeasuredShapes) {
  // The entries do not depend on how many renders run at once, and each keeps, per colour it
  // shows, the covariance of the colour blob on its true patch (a covariance: xx yy >= xy^2).
  const Palette pal = palette_from_sim_glove();
  SimLibraryOptions o;
  o.poses = {"fist", "open_palm"};
  o.samples = 2;
  o.frames_per_entry = 1;
  o.jobs = 1;
  const PoseLibrary one = build_sim_library(pal, o);
  o.jobs = 3;
  const PoseLibrary three = build_sim_library(pal, o);
  ASSERT_EQ(one.entries.size(), 20u);  // 2 poses x 5 rotations x 2 samples
  ASSERT_EQ(three.entries.size(), one.entries.size());
  int shaped = 0;
  for (size_t i = 0; i < one.entries.size(); ++i) {
    const auto &a = one.entries[i], &b = three.entries[i];
    EXPECT_EQ(a.pose, b.pose);
    EXPECT_EQ(a.rotation, b.rotation);
    EXPECT_EQ(a.centroids, b.centroids);
    EXPECT_EQ(a.areas, b.areas);
    EXPECT_EQ(a.covariances, b.covariances);
    ASSERT_EQ(a.covariances.size(), a.areas.size());
    for (size_t c = 0; c < a.covariances.size(); ++c)
      if (a.color_present[c] && a.covariances[c][0] + a.covariances[c][2] > 0) {
        ++shaped;
        EXPECT_GE(a.covariances[c][0] * a.covariances[c][2], a.covariances[c][1] * a.covariances[c][1] - 1e-9);
      }
  }
  EXPECT_GT(shaped, 60);  // most shown patches have a blob on them
}
