// Tests of the rig scenes (mocap, desk, board, depth): truth against pixels and against
// OpenCV's own geometry (triangulation, projection, Haar face detection), determinism and
// bad arguments.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include <unistd.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/source.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/sim/engine/depth_sensor.hpp"
#include "handsight/sim/scene.hpp"

using namespace handsight;
using namespace handsight::sim;
namespace fs = std::filesystem;

namespace {

std::unique_ptr<Scene> make(const std::string& spec, uint64_t seed = 1) {
  const SourceSpec s = SourceSpec::parse(spec);
  SceneOptions o;
  o.seed = seed;
  o.spec = s;
  return find_scene(s.arg).create(o);
}

std::string camera_yaml(const Scene& scene) {
  cv::FileStorage f(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  scene.write_camera(f);
  return f.releaseAndGetString();
}

StereoRig rig_of(const Scene& scene) {
  cv::FileStorage f(camera_yaml(scene), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  return StereoRig::read(f.root(), "camera.yaml");
}

cv::Point2d pt2(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>()}; }
cv::Point3d pt3(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// Triangulates a left/right truth pair with OpenCV from the rig read back from camera.yaml,
// checks it equals the 3-D truth and reprojects onto both 2-D truths within 0.1 px.
void check_stereo_point(const StereoRig& rig, const nlohmann::json& j, const std::string& what) {
  const cv::Point2d l = pt2(j["left"]), r = pt2(j["right"]);
  const cv::Point3d X = pt3(j["world"]);
  std::vector<cv::Point2d> ul, ur;
  cv::undistortPoints(std::vector<cv::Point2d>{l}, ul, cv::Mat(rig.left.K), cv::Mat(rig.left.dist), cv::noArray(),
                      cv::Mat(rig.left.K),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  cv::undistortPoints(std::vector<cv::Point2d>{r}, ur, cv::Mat(rig.right.K), cv::Mat(rig.right.dist), cv::noArray(),
                      cv::Mat(rig.right.K),
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 50, 1e-12));
  cv::Mat P1 = cv::Mat::zeros(3, 4, CV_64F), P2(3, 4, CV_64F);
  cv::Mat(rig.left.K).copyTo(P1.colRange(0, 3));
  cv::Mat Rt(3, 4, CV_64F);
  cv::Mat(rig.R).copyTo(Rt.colRange(0, 3));
  cv::Mat(rig.T).copyTo(Rt.col(3));
  P2 = cv::Mat(rig.right.K) * Rt;
  cv::Mat X4;
  const cv::Mat ml = (cv::Mat_<double>(2, 1) << ul[0].x, ul[0].y), mr = (cv::Mat_<double>(2, 1) << ur[0].x, ur[0].y);
  cv::triangulatePoints(P1, P2, ml, mr, X4);
  X4.convertTo(X4, CV_64F);
  const cv::Point3d T(X4.at<double>(0) / X4.at<double>(3), X4.at<double>(1) / X4.at<double>(3),
                      X4.at<double>(2) / X4.at<double>(3));
  EXPECT_LT(cv::norm(T - X), 0.5) << what << ": triangulated " << T << " vs truth " << X;
  EXPECT_LT(cv::norm(rig.left.project(T) - l), 0.1) << what;
  EXPECT_LT(cv::norm(rig.right.project(rig.to_right(T)) - r), 0.1) << what;
}

double grey_at(const cv::Mat& bgr, cv::Point2d p, int r = 1) {
  const cv::Rect box =
      cv::Rect(cvRound(p.x) - r, cvRound(p.y) - r, 2 * r + 1, 2 * r + 1) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  const cv::Scalar m = cv::mean(bgr(box));
  return (m[0] + m[1] + m[2]) / 3;
}

}  // namespace

TEST(Mocap, StereoTruthTriangulatesAndReprojects) {
  auto scene = make("sim:mocap", 3);
  const StereoRig rig = rig_of(*scene);
  EXPECT_GT(rig.baseline(), 60);
  EXPECT_LT(rig.baseline(), 120);
  int hands = 0;
  for (int i = 0; i < 40; i += 7) {
    Frame f;
    scene->render(i, f);
    ASSERT_EQ(f.kind, FrameKind::Stereo);
    ASSERT_EQ(f.color.size(), cv::Size(640, 480));
    check_stereo_point(rig, f.truth["head"], "head");
    for (const auto& h : f.truth["hands"]) {
      check_stereo_point(rig, h, "hand");
      ASSERT_EQ(h["keypoints3d"].size(), 21u);
      // Every keypoint's 2-D truth is the rig's projection of its 3-D truth.
      for (size_t k = 0; k < 21; ++k) {
        const cv::Point3d X = pt3(h["keypoints3d"][k]);
        EXPECT_LT(cv::norm(rig.left.project(X) - pt2(h["keypoints2d_left"][k])), 1e-6);
        EXPECT_LT(cv::norm(rig.right.project(rig.to_right(X)) - pt2(h["keypoints2d_right"][k])), 1e-6);
      }
      ++hands;
    }
  }
  EXPECT_GE(hands, 8);
}

TEST(Mocap, HaarFindsTheFaceOnMostFrames) {
  cv::CascadeClassifier haar("/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml");
  ASSERT_FALSE(haar.empty());
  for (uint64_t seed : {1u, 2u}) {  // both face textures
    auto scene = make("sim:mocap", seed);
    int found = 0;
    for (int i = 0; i < 20; ++i) {
      Frame f;
      scene->render(i * 9 + static_cast<int>(seed), f);
      cv::Mat g;
      cv::cvtColor(f.color, g, cv::COLOR_BGR2GRAY);
      std::vector<cv::Rect> faces;
      haar.detectMultiScale(g, faces, 1.15, 3, 0, {40, 40});
      const cv::Point2d head = pt2(f.truth["head"]["left"]);
      for (const auto& r : faces)
        if (r.contains(cv::Point(cvRound(head.x), cvRound(head.y)))) {
          ++found;
          break;
        }
    }
    EXPECT_GE(found, 15) << "seed " << seed << ": face found on " << found << " of 20 frames";
  }
}

TEST(Desk, FingertipDistanceAndTouchMatchThePlane) {
  auto scene = make("sim:desk", 2);
  const StereoRig rig = rig_of(*scene);
  int touches = 0, hovers = 0, dark_tips = 0, visible = 0;
  for (int i = 0; i < 180; i += 5) {
    Frame f;
    scene->render(i, f);
    const auto& t = f.truth;
    const cv::Vec4d pl(t["screen"]["plane"][0], t["screen"]["plane"][1], t["screen"]["plane"][2],
                       t["screen"]["plane"][3]);
    EXPECT_NEAR(std::hypot(pl[0], pl[1], pl[2]), 1.0, 1e-9);
    for (const auto& c : t["screen"]["corners3d"]) EXPECT_NEAR(pl.dot(cv::Vec4d(c[0], c[1], c[2], 1)), 0, 1e-6);
    const auto& tip = t["fingertip"];
    ASSERT_FALSE(tip.is_null());
    const cv::Point3d X = pt3(tip["world"]);
    const double d = pl.dot(cv::Vec4d(X.x, X.y, X.z, 1));
    EXPECT_NEAR(d, tip["distance_mm"].get<double>(), 1e-6);
    EXPECT_EQ(tip["touch"].get<bool>(), d < 40);
    (d < 40 ? touches : hovers)++;
    check_stereo_point(rig, tip, "fingertip");
    // Pixels: the visible fingertip is much darker than the glowing screen around it.
    if (tip["visible_left"].get<bool>()) {
      ++visible;
      const cv::Point2d p = pt2(tip["left"]);
      if (grey_at(f.color, p, 0) < 150) ++dark_tips;
    }
  }
  EXPECT_GT(touches, 3);
  EXPECT_GT(hovers, 3);
  EXPECT_GT(visible, 20);
  EXPECT_GE(dark_tips, visible * 8 / 10);
}

TEST(Desk, CirclesShowOneAfterAnotherOnThePlane) {
  auto scene = make("sim:desk?circles=1&circle_frames=2", 4);
  const StereoRig rig = rig_of(*scene);
  Frame bg;
  scene->render(0, bg);  // slot 0: no circle (the background for subtraction)
  ASSERT_TRUE(bg.truth["circle"].is_null());
  ASSERT_TRUE(bg.truth["fingertip"].is_null());  // no hand during calibration by default
  for (int k = 0; k < 9; ++k) {
    Frame f;
    scene->render(2 + 2 * k, f);
    const auto& c = f.truth["circle"];
    ASSERT_FALSE(c.is_null());
    EXPECT_EQ(c["index"].get<int>(), k);
    const auto& pl = f.truth["screen"]["plane"];
    const cv::Point3d X = pt3(c["world"]);
    EXPECT_NEAR(pl[0].get<double>() * X.x + pl[1].get<double>() * X.y + pl[2].get<double>() * X.z + pl[3].get<double>(),
                0, 1e-6);
    check_stereo_point(rig, c, "circle");
    // The circle darkens its pixels in both views compared with the background frame.
    EXPECT_LT(grey_at(f.color, pt2(c["left"]), 1), grey_at(bg.color, pt2(c["left"]), 1) - 40) << k;
    EXPECT_LT(grey_at(f.right, pt2(c["right"]), 1), grey_at(bg.right, pt2(c["right"]), 1) - 40) << k;
  }
}

TEST(Board, CornersLieOnThePictureEdge) {
  for (const char* variant : {"mono", "stereo"}) {
    auto scene = make(std::string("sim:board?variant=") + variant, 5);
    Frame f;
    scene->render(7 * 75 + 10, f);  // every 8th 2.5 s segment the hand is away
    ASSERT_TRUE(f.truth["hand"].is_null());
    const auto& c = f.truth["corners"];
    ASSERT_EQ(c.size(), 4u);
    cv::Point2d centre(0, 0);
    for (int i = 0; i < 4; ++i) centre += pt2(c[i]) * 0.25;
    for (int i = 0; i < 4; ++i) {
      // Along each edge: 5 px inwards is lit by the projector, 5 px outwards is not, and the
      // step sits on the edge (2 px either side already differ by less than the full step).
      const cv::Point2d a = pt2(c[i]), b = pt2(c[(i + 1) % 4]);
      for (double s : {0.2, 0.35, 0.5, 0.65, 0.8}) {
        const cv::Point2d mid = a + (b - a) * s;
        cv::Point2d n(-(b - a).y, (b - a).x);
        n *= 1.0 / std::hypot(n.x, n.y);
        if (n.dot(centre - mid) < 0) n = -n;
        const double in = grey_at(f.color, mid + n * 5, 1), out = grey_at(f.color, mid - n * 5, 1);
        EXPECT_GT(in, out + 40) << variant << " edge " << i << " at " << s;
        const double in2 = grey_at(f.color, mid + n * 2.5, 0), out2 = grey_at(f.color, mid - n * 2.5, 0);
        EXPECT_GT(in2, out + 0.5 * (in - out)) << variant << " edge " << i << " at " << s;
        EXPECT_LT(out2, out + 0.5 * (in - out)) << variant << " edge " << i << " at " << s;
      }
    }
    // Clockwise from top-left in the image.
    EXPECT_LT(pt2(c[0]).x, pt2(c[1]).x);
    EXPECT_LT(pt2(c[1]).y, pt2(c[2]).y);
    EXPECT_GT(pt2(c[2]).x, pt2(c[3]).x);
  }
}

TEST(Board, GesturesTouchAndLed) {
  auto scene = make("sim:board?variant=ir", 6);
  std::set<std::string> gestures;
  int leds = 0;
  for (int i = 0; i < 1500; i += 10) {
    Frame f;
    scene->render(i, f);
    const auto& t = f.truth;
    gestures.insert(t["gesture"].get<std::string>());
    if (t["hand"].is_null()) {
      EXPECT_EQ(t["gesture"], "none");
      EXPECT_FALSE(t["led"]["on"].get<bool>());
      continue;
    }
    EXPECT_EQ(t["hand"]["touching"].get<bool>(), t["hand"]["distance_mm"].get<double>() < 15);
    const std::string g = t["gesture"];
    EXPECT_EQ(t["led"]["switch"], g == "left_click" ? "left" : g == "right_click" ? "right" : "none");
    if (t["led"]["visible"].get<bool>()) {
      // The IR image is dark except the LED blob at its truth position.
      EXPECT_GT(grey_at(f.color, pt2(t["led"]["image"]), 0), 200);
      ++leds;
    }
    EXPECT_LT(cv::mean(f.color)[0], 30);
  }
  EXPECT_TRUE(gestures.count("move") && gestures.count("left_click") && gestures.count("right_click"));
  EXPECT_GT(leds, 30);
}

TEST(Depth, FingertipDepthEqualsTruthWithinQuantisation) {
  auto scene = make("sim:depth", 7);
  DepthSensorModel m;
  int checked = 0, cases = 0;
  for (int i = 0; i < 1000; i += 37) {
    Frame f;
    scene->render(i, f);
    ASSERT_EQ(f.kind, FrameKind::Depth);
    ASSERT_EQ(f.depth.type(), CV_16UC1);
    ASSERT_EQ(f.color.size(), f.depth.size());
    const auto& h = f.truth["hand"];
    EXPECT_EQ(f.truth["subject"].get<int>(), (i / 100) % 10);
    EXPECT_EQ(f.truth["gesture"].get<int>(), (i / 10) % 10);
    EXPECT_EQ(f.truth["variation"].get<int>(), i % 10);
    ++cases;
    for (int k = 0; k < 5; ++k) {
      const double surface = h["fingertips_surface_mm"][k];
      const cv::Point3d X = pt3(h["fingertips3d"][k]);
      const cv::Point2d p = pt2(h["fingertips2d"][k]);
      if (surface <= 0 || std::abs(surface - X.z) > 12) continue;  // tip hidden or on the silhouette
      const uint16_t d = f.depth.at<uint16_t>(cvRound(p.y), cvRound(p.x));
      if (d == 0) continue;  // a hole
      EXPECT_LE(std::abs(d - surface), 1.5 * m.step_at(surface) + 1.0) << "frame " << i << " tip " << k;
      EXPECT_LE(std::abs(d - X.z), 12 + 1.5 * m.step_at(X.z) + 1.0);
      ++checked;
    }
    // Seed 004's segmentation rule works: the gesturing hand is the nearest object (the
    // nearest reading lies on it) and most of its pixels are within D_min + 100 mm.
    double dmin = 0;
    cv::Point at;
    cv::minMaxLoc(f.depth, &dmin, nullptr, &at, nullptr, f.depth > 0);
    EXPECT_NEAR(dmin, h["nearest_mm"].get<double>(), 1e-9);
    const cv::Rect box(h["bbox"][0], h["bbox"][1], h["bbox"][2], h["bbox"][3]);
    EXPECT_TRUE(box.contains(at)) << "frame " << i;
    cv::Mat band = (f.depth >= dmin) & (f.depth <= dmin + 100);
    EXPECT_GT(cv::countNonZero(band(box)), 0.6 * h["pixels"].get<int>()) << "frame " << i;
  }
  EXPECT_GT(checked, cases);  // more than one usable fingertip per frame on average
}

TEST(Depth, HolesAtEdgesAndNoise) {
  auto scene = make("sim:depth?subject=3&gesture=5&variation=2", 8);
  Frame a, b;
  scene->render(0, a);
  scene->render(1, b);
  EXPECT_EQ(a.truth["gesture_name"], "hi");
  EXPECT_EQ(b.truth["subject"].get<int>(), 3);
  const double holes = cv::countNonZero(a.depth == 0) / static_cast<double>(a.depth.total());
  EXPECT_GT(holes, 0.005);
  EXPECT_LT(holes, 0.2);
  // Same case, different frame: noise changes many readings by a step or two, not the scene.
  DepthSensorModel m;
  int differ = 0, both = 0, far_off = 0;
  for (int y = 0; y < a.depth.rows; ++y)
    for (int x = 0; x < a.depth.cols; ++x) {
      const int da = a.depth.at<uint16_t>(y, x), db = b.depth.at<uint16_t>(y, x);
      if (da == 0 || db == 0) continue;
      ++both;
      if (da != db) ++differ;
      if (std::abs(da - db) > 2 * m.step_at(da) + 1) ++far_off;
    }
  EXPECT_GT(differ, 1000);
  EXPECT_LT(far_off, both / 100);
}

TEST(RigScenes, DeterministicAndFramesIndependent) {
  for (const char* spec :
       {"sim:mocap?jpeg=80", "sim:desk", "sim:board?variant=stereo", "sim:board?variant=ir", "sim:depth"}) {
    auto s1 = make(spec, 11), s2 = make(spec, 11), s3 = make(spec, 12);
    Frame a, b, c, skip;
    s1->render(0, skip);
    s1->render(13, a);
    s2->render(13, b);  // alone, without frame 0 first
    s3->render(13, c);
    const cv::Mat pa = a.kind == FrameKind::Depth ? a.depth : a.color,
                  pb = b.kind == FrameKind::Depth ? b.depth : b.color;
    const cv::Mat pc = c.kind == FrameKind::Depth ? c.depth : c.color;
    EXPECT_EQ(cv::norm(pa, pb, cv::NORM_INF), 0) << spec;
    if (a.kind == FrameKind::Stereo) {
      EXPECT_EQ(cv::norm(a.right, b.right, cv::NORM_INF), 0) << spec;
    }
    EXPECT_EQ(a.truth.dump(), b.truth.dump()) << spec;
    EXPECT_GT(cv::norm(pa, pc, cv::NORM_L1), 0) << spec << ": another seed gives another stream";
  }
}

TEST(RigScenes, SensorOptionsChangeTheImage) {
  Frame clean, noisy, jpeg;
  make("sim:board?noise=0")->render(5, clean);
  make("sim:board?noise=6")->render(5, noisy);
  make("sim:board?noise=0&jpeg=30")->render(5, jpeg);
  // Noise: zero-mean, its spread as asked (differences of a flat wall's pixels).
  cv::Mat d;
  cv::subtract(noisy.color, clean.color, d, cv::noArray(), CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(d.reshape(1), mean, sd);
  EXPECT_NEAR(mean[0], 0, 0.6);
  EXPECT_NEAR(sd[0], 6, 1.5);
  // JPEG at quality 30 changes pixels but not the picture.
  const double psnr = cv::PSNR(clean.color, jpeg.color);
  EXPECT_GT(psnr, 25);
  EXPECT_LT(psnr, 60);
}

TEST(RigScenes, BadOptionsAreInputErrors) {
  EXPECT_THROW(make("sim:board?variant=xyz"), InputError);
  EXPECT_THROW(make("sim:depth?subject=42"), InputError);
  EXPECT_THROW(make("sim:depth?gesture=-1"), InputError);
  EXPECT_THROW(make("sim:depth?variation=1.5"), InputError);
  EXPECT_THROW(make("sim:desk?circles=2"), InputError);
  EXPECT_THROW(make("sim:mocap?baseline=abc"), InputError);
  EXPECT_THROW(make("sim:mocap?jpeg=101"), InputError);
  try {
    make("sim:depth?subject=42");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("subject=42"), std::string::npos) << e.what();
  }
}

TEST(RigScenes, CliDepthOutputReadsBackThroughDepthSource) {
  const fs::path dir = fs::temp_directory_path() / ("sim_depth_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd =
      std::string(HANDSIGHT_CLI) + " sim depth -n 2 --seed 4 --out " + dir.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  auto files = open_source("depth:" + dir.string());
  auto sim = open_source("sim:depth?frames=2&seed=4");
  for (int i = 0; i < 2; ++i) {
    Frame a, b;
    ASSERT_TRUE(files->read(a));
    ASSERT_TRUE(sim->read(b));
    EXPECT_EQ(a.kind, FrameKind::Depth);
    EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0);
    ASSERT_FALSE(a.color.empty());
    EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0);
  }
  Frame end;
  EXPECT_FALSE(files->read(end));
  EXPECT_TRUE(fs::exists(dir / "truth.jsonl"));
  EXPECT_TRUE(fs::exists(dir / "camera.yaml"));
  fs::remove_all(dir);
}
