// The ray-caster and hand drawing against independent oracles: OpenCV's projectPoints,
// closed-form sphere and ellipsoid geometry, Lambert's law.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/sim/engine/render.hpp"
#include "handsight/sim/glove.hpp"

using namespace handsight;
using namespace handsight::sim;

namespace {
CameraModel distorted_camera() {
  CameraModel c = CameraModel::from_hfov({640, 480}, 62);
  c.dist = {-0.12, 0.05, 0.001, -0.0008, 0.0};
  return c;
}
cv::Point2d label_centroid(const cv::Mat& label, int value, int* count = nullptr) {
  const cv::Moments m = cv::moments(label == value, true);
  if (count) *count = static_cast<int>(m.m00);
  return {m.m10 / m.m00, m.m01 / m.m00};
}
cv::Point2d opencv_project(const CameraModel& c, const cv::Point3d& p) {
  std::vector<cv::Point3d> in{p};
  std::vector<cv::Point2d> out;
  cv::projectPoints(in, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), cv::Mat(c.K), cv::Mat(c.dist), out);
  return out[0];
}
Surface matte(cv::Vec3f bgr, uint8_t label) {
  Surface s;
  s.bgr = bgr;
  s.label = label;
  return s;
}
}  // namespace

TEST(Render, SphereLandsWhereOpenCVProjectsItThroughDistortion) {
  const CameraModel cam = distorted_camera();
  Rasterizer r(cam);
  RenderTarget t;
  for (const cv::Point3d c : {cv::Point3d(0, 0, 500), cv::Point3d(-230, -150, 520), cv::Point3d(250, 170, 560),
                              cv::Point3d(180, -160, 480)}) {
    r.clear(t);
    r.sphere(t, c, 4.0, matte({200, 200, 200}, 7));
    int n = 0;
    const cv::Point2d got = label_centroid(t.label, 7, &n);
    const cv::Point2d want = opencv_project(cam, c);
    EXPECT_GT(n, 20);
    EXPECT_LT(cv::norm(got - want), 0.35) << c;
    EXPECT_LT(cv::norm(cam.project(c) - want), 1e-6);
  }
}

TEST(Render, SphereAreaAndDepthMatchClosedForm) {
  const CameraModel cam = CameraModel::from_hfov({640, 480}, 60);
  Rasterizer r(cam);
  RenderTarget t;
  r.clear(t);
  const double R = 30, Z = 600;
  const cv::Point3d c(0, 0, Z);
  r.sphere(t, c, R, matte({100, 150, 200}, 3));
  // Outline of a sphere on the axis: a disc of radius f * tan(asin(R / Z)).
  const double rad = cam.fx() * std::tan(std::asin(R / Z));
  int n = 0;
  label_centroid(t.label, 3, &n);
  EXPECT_NEAR(n, CV_PI * rad * rad, 0.02 * CV_PI * rad * rad);
  // Depth along z at the pixel nearest the centre: the front of the sphere, Z - R.
  const cv::Point2d p = cam.project(c);
  EXPECT_NEAR(t.depth.at<float>(cvRound(p.y), cvRound(p.x)), Z - R, 0.05);
  EXPECT_EQ(t.depth.at<float>(5, 5), 0.f);
  EXPECT_EQ(t.label.at<uint8_t>(5, 5), 0);
}

TEST(Render, CapsuleDepthAndExtent) {
  const CameraModel cam = CameraModel::from_hfov({640, 480}, 60);
  Rasterizer r(cam);
  RenderTarget t;
  r.clear(t);
  r.capsule(t, {-80, 0, 500}, {80, 0, 500}, 10, matte({50, 50, 50}, 9));
  const cv::Point2d mid = cam.project({0, 0, 500});
  EXPECT_NEAR(t.depth.at<float>(cvRound(mid.y), cvRound(mid.x)), 490.0, 0.05);
  // Ends: the caps reach 80 + 10 mm from the centre along x.
  const cv::Point2d end_in = cam.project({87, 0, 500}), end_out = cam.project({94, 0, 500});
  EXPECT_EQ(t.label.at<uint8_t>(cvRound(end_in.y), cvRound(end_in.x)), 9);
  EXPECT_EQ(t.label.at<uint8_t>(cvRound(end_out.y), cvRound(end_out.x)), 0);
  // Thickness: 10 mm above the axis is the silhouette.
  const cv::Point2d above_in = cam.project({0, -8.5, 500}), above_out = cam.project({0, -11.5, 500});
  EXPECT_EQ(t.label.at<uint8_t>(cvRound(above_in.y), cvRound(above_in.x)), 9);
  EXPECT_EQ(t.label.at<uint8_t>(cvRound(above_out.y), cvRound(above_out.x)), 0);
}

TEST(Render, ZBufferKeepsTheNearestWhateverTheOrder) {
  const CameraModel cam = CameraModel::from_hfov({320, 240}, 60);
  Rasterizer r(cam);
  RenderTarget a, b;
  r.clear(a);
  r.clear(b);
  r.sphere(a, {0, 0, 400}, 30, matte({255, 0, 0}, 1));
  r.sphere(a, {10, 0, 300}, 20, matte({0, 0, 255}, 2));
  r.sphere(b, {10, 0, 300}, 20, matte({0, 0, 255}, 2));
  r.sphere(b, {0, 0, 400}, 30, matte({255, 0, 0}, 1));
  EXPECT_EQ(cv::norm(a.label, b.label, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0);
  const cv::Point2d p = cam.project({10, 0, 300});
  EXPECT_EQ(a.label.at<uint8_t>(cvRound(p.y), cvRound(p.x)), 2);
}

TEST(Render, LambertShadingAndEmissiveLed) {
  const CameraModel cam = CameraModel::from_hfov({320, 240}, 60);
  Rasterizer r(cam);
  Lighting l;
  l.direction = {0, 0, -1};  // light from the camera
  l.ambient = 0.3;
  l.diffuse = 0.6;
  r.set_lighting(l);
  RenderTarget t;
  r.clear(t);
  const cv::Point3d c(0, 0, 500);
  r.sphere(t, c, 40, matte({100, 150, 200}, 1));
  // Facing pixel: n = -ray, n.l ~ 1: colour = albedo * (ambient + diffuse).
  const cv::Point2d p = cam.project(c);
  const cv::Vec3b v = t.color.at<cv::Vec3b>(cvRound(p.y), cvRound(p.x));
  EXPECT_NEAR(v[0], 100 * 0.9, 1.5);
  EXPECT_NEAR(v[1], 150 * 0.9, 1.5);
  EXPECT_NEAR(v[2], 200 * 0.9, 1.5);
  // Near the rim n.l -> 0: darker, towards ambient.
  const cv::Point2d rim = cam.project({38, 0, 500});
  EXPECT_LT(t.color.at<cv::Vec3b>(cvRound(rim.y), cvRound(rim.x))[2], 200 * 0.6);
  // An emissive LED shows its own colour whatever the light.
  Surface led = matte({255, 250, 240}, 5);
  led.emissive = 1.f;
  r.sphere(t, {60, 0, 400}, 5, led);
  const cv::Point2d q = cam.project({60, 0, 400});
  EXPECT_EQ(t.color.at<cv::Vec3b>(cvRound(q.y), cvRound(q.x)), cv::Vec3b(255, 250, 240));
}

TEST(Render, GlovedHandPatchesSitOnTheirKeypoints) {
  const CameraModel cam = distorted_camera();
  Rasterizer r(cam);
  RenderTarget t;
  r.clear(t);
  const HandModel m(HandSubject::make(4, HandSide::Right));
  HandTransform w;
  w.t = {20, 10, 450};
  const PosedHand h = m.pose(hand_pose("open_palm"), w);
  const HandAppearance look = HandAppearance::gloved();
  draw_hand(r, t, h, look, 1);
  for (int f = 0; f < 5; ++f) {
    // Midway along the distal phalanx: the fingertip patch of colour f.
    const cv::Point3d mid = 0.5 * (h.keypoints[kFingertipKeypoints[f] - 1] + h.keypoints[kFingertipKeypoints[f]]);
    const cv::Point2d p = cam.project(mid);
    EXPECT_EQ(t.label.at<uint8_t>(cvRound(p.y), cvRound(p.x)), 1 + kLabelPatch + f) << finger_names()[f];
    // Depth there is the finger's front surface: within one finger radius of the axis point.
    const float z = t.depth.at<float>(cvRound(p.y), cvRound(p.x));
    EXPECT_LT(std::abs(z - mid.z), m.subject().finger_radius[f] * 1.12) << finger_names()[f];
    EXPECT_LT(z, mid.z);
  }
  // The palm patch (colour 5) covers the palm centre (the palm faces the camera).
  const cv::Point2d pc = cam.project(h.palm_center);
  EXPECT_EQ(t.label.at<uint8_t>(cvRound(pc.y), cvRound(pc.x)), 1 + kLabelPatch + 5);
  EXPECT_EQ(cv::countNonZero(t.label == 1 + kLabelPatch + 6), 0);  // the back patch is hidden
  // Joint keypoints (MCP/PIP/DIP) are covered by the hand with depth within a radius.
  for (int f = 1; f < 5; ++f)
    for (int j = 0; j < 3; ++j) {
      const cv::Point3d k = h.keypoints[1 + 4 * f + j];
      const cv::Point2d p = cam.project(k);
      const int lab = t.label.at<uint8_t>(cvRound(p.y), cvRound(p.x));
      EXPECT_GE(lab, 1);
      EXPECT_LT(lab, 1 + kLabelsPerHand);
      EXPECT_LT(std::abs(t.depth.at<float>(cvRound(p.y), cvRound(p.x)) - k.z), 13.0);
    }
  // Turned round, the back patch shows and the palm patch does not.
  w.R = rotation_xyz_deg(0, 180, 0);
  r.clear(t);
  draw_hand(r, t, m.pose(hand_pose("open_palm"), w), look, 1);
  EXPECT_GT(cv::countNonZero(t.label == 1 + kLabelPatch + 6), 200);
  EXPECT_EQ(cv::countNonZero(t.label == 1 + kLabelPatch + 5), 0);
}

TEST(Render, TwoHandsKeepTheirLabelRanges) {
  const CameraModel cam = CameraModel::from_hfov({640, 480}, 62);
  Rasterizer r(cam);
  RenderTarget t;
  r.clear(t);
  HandTransform a, b;
  a.t = {-120, 0, 500};
  b.t = {120, 0, 500};
  draw_hand(r, t, HandModel(HandSubject::make(1, HandSide::Right)).pose(hand_pose("fist"), a), HandAppearance::skin(0),
            1);
  draw_hand(r, t, HandModel(HandSubject::make(1, HandSide::Left)).pose(hand_pose("fist"), b), HandAppearance::skin(5),
            33);
  cv::Mat m1, m2;
  cv::inRange(t.label, 1, 32, m1);
  cv::inRange(t.label, 33, 64, m2);
  EXPECT_GT(cv::countNonZero(m1), 1000);
  EXPECT_GT(cv::countNonZero(m2), 1000);
  EXPECT_LT(cv::boundingRect(m1).br().x, cv::boundingRect(m2).x);
  // Darker tone is darker on average.
  EXPECT_GT(cv::mean(t.color, m1)[2], cv::mean(t.color, m2)[2] + 40);
}

TEST(Render, BadArgumentsAreInputErrors) {
  const CameraModel cam = CameraModel::from_hfov({64, 48}, 60);
  Rasterizer r(cam);
  RenderTarget t;
  r.clear(t);
  const PosedHand h = HandModel().pose(hand_pose("fist"), HandTransform{});
  EXPECT_THROW(draw_hand(r, t, h, HandAppearance::skin(0), 0), InputError);
  EXPECT_THROW(draw_hand(r, t, h, HandAppearance::skin(0), 240), InputError);
  EXPECT_THROW(HandAppearance::skin(6), InputError);
  EXPECT_THROW(HandAppearance::skin(-1), InputError);
  std::vector<GloveColor> few(default_glove_palette().begin(), default_glove_palette().begin() + 3);
  EXPECT_THROW(HandAppearance::gloved(few), InputError);
  EXPECT_THROW(r.clear(t, cv::Mat(10, 10, CV_8UC1)), InputError);
}

TEST(Glove, DefaultPaletteHasWellSeparatedHues) {
  const auto& p = default_glove_palette();
  ASSERT_GE(p.size(), static_cast<size_t>(kMinGloveColors));
  ASSERT_LE(p.size(), static_cast<size_t>(kMaxGloveColors));
  EXPECT_GE(glove_patch_sites().size(), p.size());
  std::vector<int> hue;
  for (const auto& c : p) {
    cv::Mat px(1, 1, CV_8UC3, cv::Scalar(c.bgr[0], c.bgr[1], c.bgr[2])), hsv;
    cv::cvtColor(px, hsv, cv::COLOR_BGR2HSV);
    EXPECT_GT(hsv.at<cv::Vec3b>(0, 0)[1], 150) << c.name;  // saturated
    hue.push_back(hsv.at<cv::Vec3b>(0, 0)[0]);
  }
  for (size_t i = 0; i < hue.size(); ++i)
    for (size_t j = i + 1; j < hue.size(); ++j) {
      const int d = std::abs(hue[i] - hue[j]);
      EXPECT_GE(std::min(d, 180 - d), 12) << p[i].name << " vs " << p[j].name;
    }
}

TEST(Glove, RotationSetAndParsing) {
  ASSERT_EQ(glove_rotation_set().size(), 5u);
  for (size_t i = 0; i < 5; ++i)
    for (size_t j = i + 1; j < 5; ++j) EXPECT_GE(cv::norm(glove_rotation_set()[i] - glove_rotation_set()[j]), 25.0);
  EXPECT_EQ(parse_rotation("0,35,-10.5", "t"), cv::Vec3d(0, 35, -10.5));
  for (const char* bad : {"", "1,2", "1,2,3,4", "a,b,c", "1,,3", "400,0,0", "1,2,3,", "1;2;3"})
    EXPECT_THROW(parse_rotation(bad, "t"), InputError) << bad;
}

TEST(Glove, PaletteFileRoundTripAndErrors) {
  const auto dir = std::filesystem::temp_directory_path() / "handsight_simhand_palette";
  std::filesystem::create_directories(dir);
  const auto good = (dir / "p.yaml").string();
  {
    cv::FileStorage fs(good, cv::FileStorage::WRITE);
    fs << "glove_palette"
       << "[";
    for (int i = 0; i < 6; ++i)
      fs << "{"
         << "name" << ("c" + std::to_string(i)) << "bgr" << std::vector<int>{i * 40, 255 - i * 40, 100} << "}";
    fs << "]";
  }
  const auto p = read_glove_palette(good);
  ASSERT_EQ(p.size(), 6u);
  EXPECT_EQ(p[2].name, "c2");
  EXPECT_EQ(p[2].bgr, cv::Vec3b(80, 175, 100));
  EXPECT_THROW(read_glove_palette((dir / "missing.yaml").string()), InputError);
  const auto bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << "%YAML:1.0\nglove_palette: [ { name: a, bgr: [1, 2] } ]\n";
  EXPECT_THROW(read_glove_palette(bad), InputError);
  std::ofstream(bad) << "%YAML:1.0\nglove_palette: [ { name: a, bgr: [1, 2, 300] } ]\n";
  EXPECT_THROW(read_glove_palette(bad), InputError);
  std::ofstream(bad) << "this is : not : yaml : [\n";
  EXPECT_THROW(read_glove_palette(bad), InputError);
  std::ofstream(bad) << "%YAML:1.0\nother: 1\n";
  EXPECT_THROW(read_glove_palette(bad), InputError);
  std::filesystem::remove_all(dir);
}

TEST(Render, EllipsoidDepthAndSilhouetteMatchGeometry) {
  CameraModel cam = CameraModel::from_hfov({320, 240}, 60);
  cam.dist = {-0.1, 0.03, 0, 0, 0};
  const Rasterizer r(cam);
  RenderTarget v;
  r.clear(v);
  r.ellipsoid(v, cv::Matx33d::eye(), {40, -20, 800}, {50, 50, 50}, matte({255, 255, 255}, 7));
  // The pixel where the sphere's nearest point on the ray through its centre projects.
  const cv::Vec3d c(40, -20, 800);
  const cv::Vec3d front = c - cv::normalize(c) * 50.0;
  const cv::Point2d p = cam.project(cv::Point3d(front[0], front[1], front[2]));
  const float z = v.depth.at<float>(cvRound(p.y), cvRound(p.x));
  EXPECT_NEAR(z, front[2], 0.5);
  // A point just outside the silhouette (tangent cone) stays empty, one just inside is drawn.
  const double alpha = std::asin(50.0 / cv::norm(c));
  const cv::Vec3d dir = cv::normalize(c);
  const cv::Vec3d side = cv::normalize(dir.cross(cv::Vec3d(0, 1, 0)));
  auto px_at = [&](double ang) {
    const cv::Vec3d d = dir * std::cos(ang) + side * std::sin(ang);
    return cam.project(cv::Point3d(d[0] * 800, d[1] * 800, d[2] * 800));
  };
  const cv::Point2d in = px_at(alpha * 0.9), out = px_at(alpha * 1.1);
  EXPECT_EQ(v.label.at<uchar>(cvRound(in.y), cvRound(in.x)), 7);
  EXPECT_EQ(v.label.at<uchar>(cvRound(out.y), cvRound(out.x)), 0);
}

TEST(Render, CapsuleLeavingTheImageIsDrawnToTheEdge) {
  const Rasterizer r(CameraModel::from_hfov({640, 480}, 56));
  RenderTarget v;
  r.clear(v);
  const cv::Point3d a(250, 300, 1300), b(250, 800, 900);  // the lower end projects below the image
  r.capsule(v, a, b, 30, matte({255, 255, 255}, 9));
  // The axis point where the capsule crosses the bottom row is drawn.
  const cv::Point2d top = r.camera().project(a);
  ASSERT_LT(top.y, 470);
  int bottom_row = 0;
  for (int x = 0; x < 640; ++x) bottom_row += v.label.at<uchar>(479, x) == 9;
  EXPECT_GT(bottom_row, 20);
  // Depth along the surface grows smoothly: the z at the end cap's pixel matches the sphere.
  const cv::Vec3d A(250, 300, 1300);
  const cv::Vec3d front = A - cv::normalize(A) * 30.0;
  const cv::Point2d p = r.camera().project(cv::Point3d(front[0], front[1], front[2]));
  EXPECT_NEAR(v.depth.at<float>(cvRound(p.y), cvRound(p.x)), front[2], 3.0);
}

TEST(Render, EllipsoidTextureSeesItsOwnFrame) {
  const Rasterizer r(CameraModel::from_hfov({320, 240}, 60));
  RenderTarget t;
  r.clear(t);
  // Turned 90 degrees about y: the ellipsoid's own +x axis points at the camera (camera -z),
  // so its front is its own +x side; paint that side red.
  const cv::Matx33d R(0, 0, 1, 0, 1, 0, -1, 0, 0);
  r.ellipsoid(t, R, {0, 0, 600}, {60, 40, 30}, matte({200, 200, 200}, 3), [](const cv::Vec3d& q, Surface& s) {
    if (q[0] > 20) s.bgr = {0, 0, 255}, s.emissive = 1;
  });
  const cv::Vec3b centre = t.color.at<cv::Vec3b>(120, 160);
  EXPECT_EQ(centre, cv::Vec3b(0, 0, 255));
  EXPECT_EQ(t.label.at<uint8_t>(120, 160), 3);
  // Its depth extent along the camera z is its own x semi-axis (60 mm).
  EXPECT_NEAR(t.depth.at<float>(120, 160), 600 - 60, 0.5);
}
