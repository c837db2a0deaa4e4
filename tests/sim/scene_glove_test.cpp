// sim:glove — truth against pixels, truth consistency, the stream schedule, options, CLI output.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "handsight/core/error.hpp"
#include "handsight/sim/glove.hpp"
#include "handsight/sim/hand.hpp"
#include "sim_test_util.hpp"

using namespace handsight;
using namespace handsight::sim;
using simtest::open_scene;
using simtest::render;

namespace {
int nearest_palette_colour(cv::Vec3b px) {
  const auto& p = default_glove_palette();
  const int h = simtest::hue_of(px);
  int best = -1, bd = 1000;
  for (size_t i = 0; i < p.size(); ++i) {
    const int d = simtest::hue_distance(h, simtest::hue_of(p[i].bgr));
    if (d < bd) bd = d, best = static_cast<int>(i);
  }
  return best;
}
}  // namespace

TEST(GloveScene, TruthHasTheContractKeys) {
  auto s = open_scene("sim:glove?seed=3");
  const Frame f = render(*s, 0);
  ASSERT_EQ(f.kind, FrameKind::Color);
  ASSERT_EQ(f.color.size(), cv::Size(640, 480));
  const auto& t = f.truth;
  EXPECT_EQ(t["scene"], "glove");
  for (const char* k :
       {"pose", "rotation", "rotation_index", "transition", "subject", "hand", "in_frame", "touches_edge", "lighting"})
    EXPECT_TRUE(t.contains(k)) << k;
  const auto& h = t["hand"];
  EXPECT_EQ(h["side"], "right");
  EXPECT_EQ(h["keypoints2d"].size(), 21u);
  EXPECT_EQ(h["keypoints3d"].size(), 21u);
  EXPECT_EQ(h["fingertips3d"].size(), 5u);
  EXPECT_EQ(h["center"].size(), 2u);
  EXPECT_TRUE(h["scale"].is_number());
  EXPECT_TRUE(h["angle"].is_number());
  ASSERT_EQ(h["patches"].size(), default_glove_palette().size());
  for (size_t i = 0; i < h["patches"].size(); ++i) {
    EXPECT_EQ(h["patches"][i]["color"], static_cast<int>(i));
    EXPECT_EQ(h["patches"][i]["name"], default_glove_palette()[i].name);
  }
  EXPECT_EQ(t["rotation"].size(), 3u);
}

TEST(GloveScene, PatchCentroidsLandOnTheirColour) {
  // Realism off (but clutter on): the pixel at each tip/palm patch centroid shows that colour.
  auto s = open_scene("sim:glove?seed=5&drift=0&noise=0&blur=0&hold=1&transition=0");
  int checked = 0;
  for (int64_t i = 0; i < 40; ++i) {
    const Frame f = render(*s, i);
    for (const auto& p : f.truth["hand"]["patches"]) {
      const int c = p["color"];
      if (c > 4 || p["pixels"].get<int>() < 60)
        continue;  // fingertips (compact; the palm patch can be split by fingers)
      const cv::Point q(static_cast<int>(std::lround(p["centroid"][0].get<double>())),
                        static_cast<int>(std::lround(p["centroid"][1].get<double>())));
      ASSERT_TRUE(cv::Rect(0, 0, 640, 480).contains(q));
      EXPECT_EQ(nearest_palette_colour(f.color.at<cv::Vec3b>(q)), c) << "frame " << i << " patch " << p["name"];
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(GloveScene, PatchPixelCountsMatchTheColouredPixels) {
  auto s = open_scene("sim:glove?seed=2&pose=open_palm&clutter=0&drift=0&noise=0&blur=0");
  const Frame f = render(*s, 0);
  cv::Mat hsv;
  cv::cvtColor(f.color, hsv, cv::COLOR_BGR2HSV);
  for (const auto& p : f.truth["hand"]["patches"]) {
    const int c = p["color"];
    if (c > 4) continue;  // fingertips: compact, nothing else of that colour without clutter
    const int want = simtest::hue_of(default_glove_palette()[c].bgr);
    // Count within a window around the patch (the photo elsewhere has these hues too).
    const double half = 2.0 * std::sqrt(p["pixels"].get<double>()) + 4;
    const cv::Rect win =
        cv::Rect(cvRound(p["centroid"][0].get<double>() - half), cvRound(p["centroid"][1].get<double>() - half),
                 cvRound(2 * half), cvRound(2 * half)) &
        cv::Rect(0, 0, hsv.cols, hsv.rows);
    int n = 0;
    for (int y = win.y; y < win.br().y; ++y)
      for (int x = win.x; x < win.br().x; ++x) {
        const auto v = hsv.at<cv::Vec3b>(y, x);
        n += v[1] > 90 && v[2] > 40 && simtest::hue_distance(v[0], want) <= 6;
      }
    EXPECT_NEAR(n, p["pixels"].get<double>(), 0.25 * p["pixels"].get<double>() + 20) << p["name"];
    EXPECT_GT(p["pixels"].get<int>(), 100);
  }
}

TEST(GloveScene, KeypointTruthIsTheProjectionOfThe3DTruth) {
  auto s = open_scene("sim:glove?seed=11");
  const CameraModel cam = simtest::camera_of(*s);
  EXPECT_LT(cam.dist[0], 0);  // the webcam has barrel distortion
  for (int64_t i : {0, 7, 33}) {
    const Frame f = render(*s, i);
    const auto& h = f.truth["hand"];
    for (int k = 0; k < 21; ++k) {
      const auto& p3 = h["keypoints3d"][k];
      const cv::Point2d p = cam.project({p3[0].get<double>(), p3[1].get<double>(), p3[2].get<double>()});
      EXPECT_NEAR(p.x, h["keypoints2d"][k][0].get<double>(), 1e-6);
      EXPECT_NEAR(p.y, h["keypoints2d"][k][1].get<double>(), 1e-6);
    }
    for (int j = 0; j < 5; ++j)
      for (int a = 0; a < 3; ++a)
        EXPECT_DOUBLE_EQ(h["fingertips3d"][j][a].get<double>(),
                         h["keypoints3d"][kFingertipKeypoints[j]][a].get<double>());
    // Scale: focal length * 100 mm / palm depth; centre between wrist and middle MCP in 3-D.
    const double zc = 0.5 * (h["keypoints3d"][0][2].get<double>() + h["keypoints3d"][9][2].get<double>());
    EXPECT_NEAR(h["scale"].get<double>(), cam.fx() * 100 / zc, 1e-6);
  }
}

TEST(GloveScene, DefaultStreamCyclesEveryPoseAndRotation) {
  auto s = open_scene("sim:glove?seed=1&width=160&height=120&hold=1&transition=0&noise=0&drift=0&clutter=0");
  std::set<std::pair<std::string, int>> combos;
  for (int64_t i = 0; i < 100; ++i) {
    const Frame f = render(*s, i);
    const int r = f.truth["rotation_index"];
    ASSERT_GE(r, 0);
    ASSERT_LT(r, 5);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(f.truth["rotation"][a].get<double>(), glove_rotation_set()[r][a]);
    EXPECT_FALSE(f.truth["transition"].get<bool>());
    combos.insert({f.truth["pose"], r});
  }
  EXPECT_EQ(combos.size(), 100u);  // 20 poses x 5 rotations
  std::set<std::string> poses;
  for (const auto& c : combos) poses.insert(c.first);
  EXPECT_EQ(poses, std::set<std::string>(glove_default_poses().begin(), glove_default_poses().end()));
}

TEST(GloveScene, HoldsAndTransitionsAndEdges) {
  auto s = open_scene("sim:glove?seed=4&width=320&height=240&noise=0&drift=0&clutter=0");
  int transitions = 0, edges = 0, out = 0;
  std::string last;
  for (int64_t i = 0; i < 240; ++i) {
    const Frame f = render(*s, i);
    const bool tr = f.truth["transition"];
    transitions += tr;
    EXPECT_EQ(tr, i % 12 >= 8) << i;  // hold 8, transition 4
    if (!tr && i % 12 > 0) {
      EXPECT_EQ(f.truth["pose"], last);
    }
    last = f.truth["pose"];
    edges += f.truth["touches_edge"].get<bool>();
    out += !f.truth["in_frame"].get<bool>();
    if (!f.truth["in_frame"].get<bool>()) {
      EXPECT_TRUE(f.truth["touches_edge"].get<bool>());
    }
  }
  EXPECT_EQ(transitions, 80);
  EXPECT_GT(edges, 5);    // now and then the hand reaches the edge
  EXPECT_LT(edges, 160);  // but mostly it is inside
  EXPECT_LT(out, edges + 1);
}

TEST(GloveScene, StaticPoseAndRotationOptions) {
  auto s = open_scene("sim:glove?pose=fist&rotation=0,35,0&seed=2");
  cv::Point2d first;
  for (int64_t i = 0; i < 6; ++i) {
    const Frame f = render(*s, i);
    EXPECT_EQ(f.truth["pose"], "fist");
    EXPECT_FALSE(f.truth["transition"].get<bool>());
    EXPECT_EQ(f.truth["rotation"], nlohmann::json({0.0, 35.0, 0.0}));
    const cv::Point2d c(f.truth["hand"]["center"][0].get<double>(), f.truth["hand"]["center"][1].get<double>());
    if (i == 0) first = c;
    if (i == 5) {
      EXPECT_GT(cv::norm(c - first), 0.5);  // still moves a little
    }
  }
  auto r = open_scene("sim:glove?poses=fist,ok&rotations=default&hold=2&transition=0");
  EXPECT_EQ(render(*r, 0).truth["pose"], "fist");
  EXPECT_EQ(render(*r, 2).truth["pose"], "ok");
  auto l = open_scene("sim:glove?side=left&pose=open_palm&noise=0&drift=0");
  const Frame fl = render(*l, 0);
  EXPECT_EQ(fl.truth["hand"]["side"], "left");
  EXPECT_LT(fl.truth["hand"]["keypoints2d"][4][0].get<double>(), fl.truth["hand"]["keypoints2d"][20][0].get<double>());
}

TEST(GloveScene, BadOptionsAreInputErrors) {
  for (const char* bad :
       {"sim:glove?pose=moonwalk", "sim:glove?rotation=1,2", "sim:glove?rotation=x,0,0", "sim:glove?clutter=2",
        "sim:glove?noise=maybe", "sim:glove?colour=red", "sim:glove?poses=fist,nope",
        "sim:glove?palette=/no/such/file.yaml", "sim:glove?pose=fist&poses=fist,ok",
        "sim:glove?rotation=0,0,0&rotations=default", "sim:glove?hold=0", "sim:glove?jpeg=101", "sim:glove?side=middle",
        "sim:glove?rotations=1,2,3;4,5"})
    EXPECT_THROW(open_scene(bad), InputError) << bad;
}

TEST(GloveScene, CliWritesPngsTruthAndCalibration) {
  const auto dir = std::filesystem::temp_directory_path() / "handsight_simhand_cli";
  std::filesystem::remove_all(dir);
  const std::string cmd =
      std::string(HANDSIGHT_CLI) + " sim glove -n 3 --seed 9 --out " + dir.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::filesystem::exists(dir / ("frame_00000" + std::to_string(i) + ".png")));
  std::ifstream in(dir / "truth.jsonl");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["scene"], "glove");
    EXPECT_EQ(j["frame"], n);
    ++n;
  }
  EXPECT_EQ(n, 3);
  cv::FileStorage fs((dir / "camera.yaml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  const CameraModel cam = CameraModel::read(fs.root(), "", "camera.yaml");
  EXPECT_EQ(cam.size, cv::Size(640, 480));
  EXPECT_GT(cam.fx(), 400);
  // The palette is in the calibration file too, readable as a palette file.
  const auto pal = read_glove_palette((dir / "camera.yaml").string());
  ASSERT_EQ(pal.size(), default_glove_palette().size());
  EXPECT_EQ(pal[0].bgr, default_glove_palette()[0].bgr);
  // A bad option fails with a message, not a crash.
  const std::string bad =
      std::string(HANDSIGHT_CLI) + " sim glove -n 1 --set pose=nope --out " + dir.string() + " > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  std::filesystem::remove_all(dir);
}

TEST(GloveScene, SameSceneAtEveryResolution) {
  // A sharper camera sees the same desk: seed 4 at 1280x960, shrunk to 640x480, shows the
  // backdrop, the clutter and the hand where seed 4 at 640x480 shows them (before the clutter
  // followed the 640-px layout, 1280x960 held four times as many objects, elsewhere).
  // Oracle: the same seed at another size is far closer than another seed at the same size.
  const char* q = "drift=0&noise=0&blur=0&hold=1&transition=0";
  const Frame small = render(*open_scene(std::string("sim:glove?seed=4&") + q), 0);
  const Frame large = render(*open_scene(std::string("sim:glove?seed=4&width=1280&height=960&") + q), 0);
  const Frame other = render(*open_scene(std::string("sim:glove?seed=9&") + q), 0);
  cv::Mat shrunk;
  cv::resize(large.color, shrunk, small.color.size(), 0, 0, cv::INTER_AREA);
  cv::Mat diff;
  cv::absdiff(shrunk, small.color, diff);
  const double same_seed = cv::mean(diff)[0] + cv::mean(diff)[1] + cv::mean(diff)[2];
  cv::absdiff(other.color, small.color, diff);
  const double other_seed = cv::mean(diff)[0] + cv::mean(diff)[1] + cv::mean(diff)[2];
  EXPECT_LT(same_seed, 0.2 * other_seed) << "same seed " << same_seed << ", other seed " << other_seed;
  // The hand is at the same place in the field of view.
  const auto c_small = small.truth["hand"]["center"], c_large = large.truth["hand"]["center"];
  EXPECT_NEAR(c_large[0].get<double>() / 2, c_small[0].get<double>(), 1.0);
  EXPECT_NEAR(c_large[1].get<double>() / 2, c_small[1].get<double>(), 1.0);
}
