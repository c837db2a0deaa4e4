// The mocap app (seed 001): triangulation of the simulator's truth points through the app's
// rectified path, label persistence when the face detector drops out and when the hands cross,
// the BVH recording parsed by three.js's BVHLoader, and the CLI's errors (nothing written).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "../../src/apps/mocap/stages.hpp"
#include "handsight/apps/mocap/mocap.hpp"
#include "handsight/core/error.hpp"
#include "handsight/io/sources.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

using namespace handsight;
namespace fs = std::filesystem;

namespace {

using Result = handsight::testing::CliResult;
Result run(const std::string& args) { return handsight::testing::run_cli(args); }
fs::path tmp(const std::string& n) { return handsight::testing::temp_dir("mocap") / n; }

StereoRig rig_of(Source& s) { return StereoRig::read(s.info().calibration, "sim"); }

cv::Point2d xy(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>()}; }
cv::Point3d xyz(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

TEST(MocapStereo, TriangulatesTheSimulatorsTruthPointsThroughTheRectifiedPath) {
  for (int seed : {1, 2, 3}) {
    auto src = open_source("sim:mocap?frames=3&seed=" + std::to_string(seed) +
                           "&distance=" + std::to_string(1000 + 500 * seed));
    const StereoRig rig = rig_of(*src);
    mocap::StereoStage st(MocapTrackOptions{}, rig);
    Frame f;
    int checked = 0;
    while (src->read(f)) {
      std::vector<nlohmann::json> points{f.truth["head"]};
      for (const auto& h : f.truth["hands"]) points.push_back(h);
      for (const auto& p : points) {
        if (!p["visible_left"].get<bool>() || !p["visible_right"].get<bool>()) continue;
        const cv::Point2d l = st.rectify_point(0, xy(p["left"])), r = st.rectify_point(1, xy(p["right"]));
        EXPECT_NEAR(l.y, r.y, 0.05) << "rectified rows of one point";
        const cv::Point3d X = st.triangulate(l, l.x - r.x);
        const cv::Point3d T = xyz(p["world"]);
        EXPECT_LT(cv::norm(X - T), 0.5) << "seed " << seed << " truth " << T << " got " << X;
        ++checked;
      }
    }
    EXPECT_GE(checked, 3);
  }
}

// The head region is the one holding the truth face point.
int truth_region(const std::vector<MocapRegion>& regions, const cv::Point2d& p) {
  for (size_t i = 0; i < regions.size(); ++i)
    if (regions[i].box.contains(cv::Point(cvRound(p.x), cvRound(p.y)))) return static_cast<int>(i);
  return -1;
}

TEST(MocapSkin, MaskIsOpenCvsInRangeThenMedianBlur) {
  // The stage's box-majority filter against OpenCV's own medianBlur of the inRange mask, on
  // noise-coloured frames, every aperture: the same mask.
  cv::RNG rng(7);
  cv::Mat img(120, 160, CV_8UC3);
  for (int k = 3; k <= 31; k += 4) {
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    // Blobs of skin colour so the range holds large parts, not just isolated pixels.
    for (int b = 0; b < 12; ++b)
      cv::circle(img, {rng.uniform(0, 160), rng.uniform(0, 120)}, rng.uniform(4, 20), cv::Scalar(110, 150, 210),
                 cv::FILLED);
    MocapSkinOptions o;
    o.background = false, o.downscale = 1, o.median = k;
    mocap::SkinStage st(o, "skin");
    mocap::Regions out;
    st.run({img, nullptr}, out);
    cv::Mat hsv, want, want_med;
    cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
    cv::inRange(hsv, cv::Scalar(o.h_min, o.s_min, o.v_min), cv::Scalar(o.h_max, o.s_max, o.v_max), want);
    cv::medianBlur(want, want_med, k);
    cv::Mat diff;
    cv::absdiff(st.mask(), want_med, diff);
    EXPECT_EQ(cv::countNonZero(diff), 0) << "aperture " << k;
  }
}

TEST(MocapSkin, StaticSkinColouredBackgroundDropsOutAMovingHandStays) {
  // A skin-coloured panel that never moves (wood, a wall) and a skin-coloured disc that does.
  MocapSkinOptions o;
  o.downscale = 2;
  mocap::SkinStage st(o, "skin");
  mocap::Regions out;
  cv::RNG rng(3);
  const cv::Scalar skin(110, 150, 210);
  for (int i = 0; i < 30; ++i) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 60, 40));
    cv::rectangle(img, {20, 20, 100, 80}, skin, cv::FILLED);
    const cv::Point disc(150 + 4 * i, 170);
    cv::circle(img, disc, 22, cv::Scalar(100, 135, 225), cv::FILLED);
    cv::Mat noise(img.size(), CV_8UC3);
    rng.fill(noise, cv::RNG::NORMAL, 0, 2);
    img += noise;
    st.run({img, nullptr}, out);
    if (i < o.bg_frames + 2) continue;
    ASSERT_EQ(out.regions.size(), 1u) << "frame " << i << ": only the moving disc";
    EXPECT_LT(cv::norm(out.regions[0].centre - cv::Point2d(disc)), 4.0) << "frame " << i;
  }
  // A protected box is never learned: the panel stays skin when it is the followed face.
  mocap::SkinStage guarded(o, "skin");
  const std::vector<cv::Rect> protect{{10, 10, 120, 100}};
  for (int i = 0; i < 30; ++i) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 60, 40));
    cv::rectangle(img, {20, 20, 100, 80}, skin, cv::FILLED);
    guarded.run({img, &protect}, out);
  }
  ASSERT_EQ(out.regions.size(), 1u);
  EXPECT_TRUE(out.regions[0].box.contains({70, 60}));
}

TEST(MocapSkin, PalmPointAndShapeAgainstOpenCvsOwnTransforms) {
  // A palm (disc) on a forearm (a long bar at 30 degrees): the region's point is the
  // distance-weighted centre of the palm's core (distance >= palm_core of the peak) moved
  // palm_shift of the way and palm_shift_radii radii toward the centroid, its axis the bar's
  // direction, its radius the disc's; the oracle is OpenCV's distanceTransform and moments of
  // the drawn mask (full resolution, no median filter).
  MocapSkinOptions o;
  o.downscale = 1, o.median = 1, o.background = false;
  mocap::SkinStage st(o, "skin");
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 60, 40)), mask(240, 320, CV_8UC1, cv::Scalar(0));
  const cv::Point palm(110, 80);
  const double a = 30 * CV_PI / 180;
  const cv::Point elbow(palm.x + cvRound(170 * std::cos(a)), palm.y + cvRound(170 * std::sin(a)));
  for (cv::Mat* m : {&img, &mask}) {
    const cv::Scalar c = m->channels() == 3 ? cv::Scalar(110, 150, 210) : cv::Scalar(255);
    cv::line(*m, palm, elbow, c, 22);
    cv::circle(*m, palm, 26, c, cv::FILLED);
  }
  mocap::Regions out;
  st.run({img, nullptr}, out);
  ASSERT_EQ(out.regions.size(), 1u);
  const MocapRegion& r = out.regions[0];
  cv::Mat dist;
  cv::distanceTransform(mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double peak_r = 0;
  cv::Point peak;
  cv::minMaxLoc(dist, nullptr, &peak_r, nullptr, &peak);
  const cv::Moments m = cv::moments(mask, true);
  const cv::Point2d centroid(m.m10 / m.m00, m.m01 / m.m00);
  cv::Point2d core(0, 0);
  double wsum = 0;
  for (int y = 0; y < dist.rows; ++y)
    for (int x = 0; x < dist.cols; ++x)
      if (const float d = dist.at<float>(y, x); d >= o.palm_core * peak_r) core += d * cv::Point2d(x, y), wsum += d;
  core /= wsum;
  const double to_c = cv::norm(centroid - core);
  const cv::Point2d want = core + std::min(1.0, o.palm_shift + o.palm_shift_radii * peak_r / to_c) * (centroid - core);
  EXPECT_LT(cv::norm(core - cv::Point2d(palm)), 2.0) << "the core's centre is the disc's";
  EXPECT_LT(cv::norm(r.centre - want), 1.5) << r.centre << " want " << want;
  EXPECT_LT(cv::norm(r.centroid - centroid), 1.0);
  EXPECT_NEAR(r.radius, peak_r, 1.5);
  EXPECT_GT(std::abs(r.axis.x * std::cos(a) + r.axis.y * std::sin(a)), 0.99) << "axis along the forearm";
  EXPECT_GT(r.spread_along, 2 * r.spread_across);
  EXPECT_LT(cv::norm(r.centre - cv::Point2d(palm)), cv::norm(centroid - cv::Point2d(palm))) << "on the palm's side";
}

TEST(MocapLabels, HeadPersistsWhileTheFaceDetectorDropsOut) {
  auto src = open_source("sim:mocap?frames=24&seed=2");
  MocapLabeller lab;
  Frame f;
  int frames = 0, dropped = 0, detected_on_blurred = 0;
  while (src->read(f)) {
    cv::Mat img = f.color.clone();
    const cv::Point2d head = xy(f.truth["head"]["left"]);
    // Every other frame after the first four, the face is smeared: the skin stays, the face
    // features (what the cascade looks for) go.
    const bool blur = frames >= 4 && frames % 2 == 0;
    if (blur) {
      const cv::Rect box =
          cv::Rect(cvRound(head.x) - 45, cvRound(head.y) - 55, 90, 110) & cv::Rect(0, 0, img.cols, img.rows);
      cv::Mat roi = img(box);
      cv::GaussianBlur(roi, roi, {0, 0}, 9);
      ++dropped;
    }
    lab.process(img);
    const auto& L = lab.labels();
    if (blur) detected_on_blurred += L.face_detected;
    if (frames >= 1) {
      const int want = truth_region(lab.regions(), head);
      ASSERT_GE(want, 0) << "frame " << frames;
      std::string boxes;
      for (const auto& r : lab.regions())
        boxes += " [" + std::to_string(r.box.x) + "," + std::to_string(r.box.y) + " " + std::to_string(r.box.width) +
                 "x" + std::to_string(r.box.height) + "]";
      EXPECT_EQ(L.region[kMocapHead], want) << "frame " << frames << (blur ? " (face blurred)" : "") << " head "
                                            << head << " regions" << boxes << " face " << L.face_detected << " "
                                            << (L.face ? L.face->x : -1) << "," << (L.face ? L.face->y : -1);
    }
    ++frames;
  }
  EXPECT_GE(dropped, 9);
  EXPECT_LE(detected_on_blurred, dropped / 3) << "the blur must actually stop the detector";
}

TEST(MocapLabels, HandsKeepTheirIdentitiesWhenTheyCross) {
  // The simulator's head (face and neck, where it was rendered) on a plain backdrop; two
  // skin-coloured hands below start on either side, pass each other (overlapping for a few
  // frames) and end on the other side.
  auto src = open_source("sim:mocap?frames=1&seed=2");
  Frame f;
  ASSERT_TRUE(src->read(f));
  const cv::Point2d head = xy(f.truth["head"]["left"]);
  const cv::Rect head_box = cv::Rect(cvRound(head.x) - 70, cvRound(head.y) - 90, 140, 180) & cv::Rect(0, 0, 640, 480);
  MocapLabeller lab;
  const cv::Scalar skin(120, 150, 210);  // BGR inside the default HSV range
  int scored = 0;
  for (int k = 0; k <= 40; ++k) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(140, 110, 60));
    f.color(head_box).copyTo(img(head_box));
    // Person's right hand: image left -> right (lower row); left hand: right -> left (upper row).
    const cv::Point right_hand(120 + 10 * k, 420), left_hand(520 - 10 * k, 390);
    cv::ellipse(img, right_hand, {30, 40}, 0, 0, 360, skin, cv::FILLED);
    cv::ellipse(img, left_hand, {30, 40}, 0, 0, 360, skin, cv::FILLED);
    lab.process(img);
    if (k == 0) cv::imwrite(tmp("cross0.png").string(), img);
    const auto& L = lab.labels();
    const auto& R = lab.regions();
    if (std::abs(right_hand.x - left_hand.x) < 90) continue;  // merged into one region
    ASSERT_GE(L.region[kMocapLeft], 0) << k << " head " << L.region[kMocapHead] << " regions " << R.size() << " face "
                                       << L.face_detected;
    ASSERT_GE(L.region[kMocapRight], 0) << k;
    EXPECT_LT(cv::norm(R[static_cast<size_t>(L.region[kMocapLeft])].centre - cv::Point2d(left_hand)), 15)
        << "step " << k;
    EXPECT_LT(cv::norm(R[static_cast<size_t>(L.region[kMocapRight])].centre - cv::Point2d(right_hand)), 15)
        << "step " << k;
    ++scored;
  }
  EXPECT_GE(scored, 30);
}

TEST(MocapLabels, FaceTemplateFollowsWhereTheCascadeFindsTheFaceNextFrame) {
  // The template started on one frame's Haar detection, matched on the next frame, against
  // OpenCV's own detector run on that next frame and the simulator's face point.
  auto src = open_source("sim:mocap?frames=30&seed=2&distance=1500");
  cv::CascadeClassifier cascade(mocap_cascade_path());
  mocap::FaceTemplate templ;
  // The detection nearest the simulator's face point (the backdrop photo holds false faces).
  auto detect = [&](const cv::Mat& bgr, const cv::Point2d& truth, cv::Rect& face) {
    cv::Mat g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(g, g);
    std::vector<cv::Rect> found;
    cascade.detectMultiScale(g, found, 1.1, 3, 0, {24, 24});
    if (found.empty()) return false;
    auto dist = [&](const cv::Rect& r) { return cv::norm(cv::Point2d(r.x + r.width / 2.0, r.y + r.height / 2.0) - truth); };
    face = *std::min_element(found.begin(), found.end(), [&](auto& a, auto& b) { return dist(a) < dist(b); });
    return dist(face) < face.width;
  };
  Frame f;
  bool have_prev = false;
  int compared = 0;
  while (src->read(f)) {
    cv::Rect det;
    const bool found = detect(f.color, xy(f.truth["head"]["left"]), det);
    if (have_prev && found) {
      cv::Rect tracked;
      ASSERT_TRUE(templ.track(f.color, tracked)) << "score " << templ.last_score();
      const cv::Point2d tc(tracked.x + tracked.width / 2.0, tracked.y + tracked.height / 2.0);
      const cv::Point2d dc(det.x + det.width / 2.0, det.y + det.height / 2.0);
      EXPECT_LT(cv::norm(tc - dc), 0.15 * det.width) << "frame " << f.index;
      EXPECT_LT(std::abs(tc.x - xy(f.truth["head"]["left"]).x), 0.2 * det.width) << "frame " << f.index;
      ++compared;
    }
    have_prev = found;
    if (found) templ.start(f.color, det);
  }
  EXPECT_GE(compared, 20);
}

TEST(MocapLabels, ArmPiecesAreOneHandAndAPanelLargerThanAnyHandIsNone) {
  // The simulator's head on a plain backdrop; the person's right hand (image left) drawn as a
  // palm and a forearm split at the wrist by a dark band; the left hand a palm alone; a
  // skin-coloured panel far larger than a hand (a backdrop the background model has not
  // learned: the model is off). The right hand's region is both pieces (their bounding box by
  // OpenCV's boundingRect), its point on the palm; the left hand's the other palm; the panel
  // is no hand.
  auto src = open_source("sim:mocap?frames=1&seed=2");
  Frame f;
  ASSERT_TRUE(src->read(f));
  const cv::Point2d head = xy(f.truth["head"]["left"]);
  const cv::Rect head_box = cv::Rect(cvRound(head.x) - 70, cvRound(head.y) - 90, 140, 180) & cv::Rect(0, 0, 640, 480);
  MocapAppOptions o;
  o.skin.background = false;
  MocapLabeller lab(o);
  const cv::Scalar skin(120, 150, 210);
  const cv::Rect panel(440, 10, 200, 250);
  int scored = 0;
  cv::Mat last;
  for (int k = 0; k < 8; ++k) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(140, 110, 60));
    f.color(head_box).copyTo(img(head_box));
    cv::rectangle(img, panel, skin, cv::FILLED);
    const cv::Point palm(150 + 3 * k, 330), left_palm(500 - 2 * k, 390);
    // 12 px of backdrop between the palm and the forearm: two regions after the median filter.
    const cv::Rect forearm(palm.x - 16, palm.y + 52, 32, 84);
    cv::ellipse(img, palm, {30, 40}, 0, 0, 360, skin, cv::FILLED);
    cv::rectangle(img, forearm, skin, cv::FILLED);
    cv::ellipse(img, left_palm, {30, 40}, 0, 0, 360, skin, cv::FILLED);
    lab.process(img);
    const auto& L = lab.labels();
    const auto& R = lab.regions();
    if (!L.face_detected && k == 0) continue;
    ASSERT_GE(L.region[kMocapRight], 0) << "step " << k;
    ASSERT_GE(L.region[kMocapLeft], 0) << "step " << k;
    const MocapRegion& right = R[static_cast<size_t>(L.region[kMocapRight])];
    std::vector<cv::Point> arm;
    cv::ellipse2Poly(palm, {30, 40}, 0, 0, 360, 1, arm);
    arm.push_back(forearm.br() - cv::Point(1, 1));
    const cv::Rect want = cv::boundingRect(arm);
    EXPECT_LE(std::abs(right.box.x - want.x) + std::abs(right.box.y - want.y), 6) << "step " << k << " " << right.box;
    EXPECT_LE(std::abs(right.box.br().y - want.br().y), 4) << "step " << k << ": the forearm is in the hand's region";
    EXPECT_LT(cv::norm(right.centre - cv::Point2d(palm)), 15) << "step " << k << ": the point is on the palm";
    EXPECT_LT(cv::norm(R[static_cast<size_t>(L.region[kMocapLeft])].centre - cv::Point2d(left_palm)), 15);
    for (int e : {kMocapLeft, kMocapRight})
      EXPECT_FALSE(R[static_cast<size_t>(L.region[static_cast<size_t>(e)])].box.contains({540, 100}))
          << "step " << k << ": the panel is no hand";
    ++scored;
    last = img;
  }
  EXPECT_GE(scored, 7);
  // The control: without the rule the two pieces are two regions (the segmentation alone does
  // not join them), so the merge above is the rule's.
  o.labels.arm_piece_gap = 0;
  MocapLabeller plain(o);
  for (int k = 0; k < 3; ++k) plain.process(last);
  int pieces = 0;
  for (const auto& r : plain.regions()) pieces += r.box.x < 250 && r.box.y > 250;
  EXPECT_EQ(pieces, 2);
}

TEST(MocapLabels, ARegionHoldingTheFaceCentreIsAHandOnlyWithAHandPredictedInIt) {
  // The head's skin merged with the backdrop beside it holds the face's centre: no hand. A
  // hand that touched the head merges with it the same way, but its track predicts it inside.
  const cv::Rect face(300, 150, 60, 60);
  std::vector<MocapRegion> regions(3);
  regions[0].box = {200, 120, 200, 150}, regions[0].area = 9000, regions[0].centre = {260, 190};  // holds the face centre
  regions[1].box = {310, 160, 40, 40}, regions[1].area = 1500, regions[1].centre = {330, 180};    // the head
  regions[2].box = {460, 300, 50, 90}, regions[2].area = 3000, regions[2].centre = {485, 345};    // a hand
  const mocap::HandRules rules;
  std::vector<int> cand;
  mocap::hand_candidates(regions, 1, face, rules, {{{485, 345}, {0, 0}}}, {true, false}, cand);
  EXPECT_EQ(cand, std::vector<int>({2}));
  mocap::hand_candidates(regions, 1, face, rules, {{{485, 345}, {230, 190}}}, {true, true}, cand);
  EXPECT_EQ(cand, std::vector<int>({0, 2}));
  // Larger than max_face_areas face boxes: never a hand, predicted inside or not.
  regions[0].area = 7 * face.area();
  mocap::hand_candidates(regions, 1, face, rules, {{{485, 345}, {230, 190}}}, {true, true}, cand);
  EXPECT_EQ(cand, std::vector<int>({2}));
}

TEST(MocapLabels, BoxGapIsTheLargerAxisGap) {
  EXPECT_EQ(mocap::box_gap({0, 0, 10, 10}, {15, 0, 5, 5}), 5);
  EXPECT_EQ(mocap::box_gap({0, 0, 10, 10}, {12, 30, 5, 5}), 20);
  EXPECT_EQ(mocap::box_gap({0, 0, 10, 10}, {5, 5, 10, 10}), 0);
}

TEST(MocapTracker, FollowsHeadAndHandsOnAFewFrames) {
  auto src = open_source("sim:mocap?frames=36&seed=6&distance=1600&calibration=1");
  MocapTracker tr(rig_of(*src));
  Frame f;
  std::vector<double> err;
  while (src->read(f)) {
    tr.process(f.color, f.right, f.timestamp);
    const auto& e = tr.effectors()[kMocapHead];
    if (e.valid) err.push_back(cv::norm(e.world - xyz(f.truth["head"]["world"])));
  }
  ASSERT_GE(err.size(), 15u);
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 25.0);
  EXPECT_TRUE(tr.pose().has_value());
  EXPECT_EQ(tr.calibration(), "pose") << tr.calibration_note();
}

/// Runs the node BVH check; returns its JSON or skips the test when node is absent.
nlohmann::json parse_bvh_with_three(const fs::path& bvh, bool& skip) {
  skip = false;
  if (std::system("command -v node >/dev/null 2>&1") != 0) {
    skip = true;
    return {};
  }
  const fs::path node_dir = fs::path(HANDSIGHT_CLI).parent_path() / "node";
  if (!fs::exists(node_dir / "node_modules/three/package.json")) {
    skip = true;  // npm was not found when the build was configured
    return {};
  }
  const fs::path out = tmp("bvh_check.json");
  const std::string cmd =
      "cd '" + node_dir.string() + "' && node bvh_check.mjs '" + bvh.string() + "' > '" + out.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << text;
  return nlohmann::json::parse(text, nullptr, false);
}

TEST(MocapTracker, RefiningOnlyThePairingsNearestThePredictionKeepsThePoints) {
  // The speed rule (refine_best: with a prediction, only the two pairings nearest it are
  // refined) against the full search (every pairing refined) on the same frames: the same
  // measured points, and the same head and hands within a few mm of the simulator's truth.
  auto src = open_source("sim:mocap?frames=40&seed=2&distance=1500");
  const StereoRig rig = rig_of(*src);
  MocapAppOptions all, fast;
  all.track.refine_best = 0;
  fast.track.refine_best = 2;
  MocapTracker a(rig, all), b(rig, fast);
  Frame f;
  int compared = 0, same = 0;
  while (src->read(f)) {
    a.process(f.color, f.right, f.timestamp);
    b.process(f.color, f.right, f.timestamp);
    for (int e = 0; e < 3; ++e) {
      const auto& x = a.effectors()[static_cast<size_t>(e)];
      const auto& y = b.effectors()[static_cast<size_t>(e)];
      if (!x.measured || !y.measured) continue;
      ++compared;
      same += cv::norm(x.raw - y.raw) < 1.0;
    }
  }
  EXPECT_GE(compared, 60);
  EXPECT_GE(same, compared * 95 / 100) << same << " of " << compared;
}

TEST(MocapCli, RecordsABvhThatThreeJsLoads) {
  const fs::path bvh = tmp("take.bvh");
  fs::remove(bvh);
  const Result r =
      run("run mocap --source 'sim:mocap?seed=6&distance=1600&calibration=1' --frames 12 --set calibration_frames=0 "
          "--record '" +
          bvh.string() + "' --events file:" + tmp("ev.jsonl").string() + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(bvh));
  bool skip = false;
  const nlohmann::json j = parse_bvh_with_three(bvh, skip);
  if (skip) GTEST_SKIP() << "node (or the build's three.js, installed by npm ci) is missing: BVHLoader check skipped";
  ASSERT_TRUE(j.is_object()) << j;
  EXPECT_EQ(j["joints"], 12) << j;
  EXPECT_EQ(j["frames"], 12) << j;
  EXPECT_NEAR(j["frame_time"].get<double>(), 1.0 / 30, 1e-5) << j;
  EXPECT_TRUE(j["finite"].get<bool>());
  EXPECT_EQ(j["names"][0], "Hips");
  // Head and hand events with 3-D positions and joint rotations.
  std::ifstream ev(tmp("ev.jsonl"));
  int heads = 0, hands = 0;
  for (std::string line; std::getline(ev, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["type"] == "head") {
      ++heads;
      EXPECT_TRUE(e.contains("world")) << line;
    }
    if (e["type"] == "hand" && e["data"].contains("joints")) {
      ++hands;
      EXPECT_TRUE(e["data"]["joints"].contains(e["label"] == "left" ? "LeftForeArm" : "RightForeArm")) << line;
    }
  }
  EXPECT_GE(heads, 10);
  EXPECT_GE(hands, 20);
}

TEST(MocapCli, UntrackedFramesStillRecordARestPoseFramePerFrame) {
  // A skin range nothing in the scene falls in: nobody is tracked, yet the animator gets a take
  // with one frame per processed frame (the rest pose) and a warning saying why.
  const fs::path bvh = tmp("rest.bvh");
  fs::remove(bvh);
  const Result r = run("run mocap --source 'sim:mocap?seed=2' --frames 7 --set h_min=100 --set h_max=101 --record '" +
                       bvh.string() + "' --events file:" + tmp("rest.jsonl").string() + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(bvh));
  std::ifstream in(bvh);
  std::string line;
  int frames = -1, motion_lines = 0;
  bool in_motion = false;
  while (std::getline(in, line)) {
    if (line.rfind("Frames:", 0) == 0) frames = std::stoi(line.substr(7));
    if (line.rfind("Frame Time:", 0) == 0) {
      in_motion = true;
      continue;
    }
    if (in_motion && !line.empty()) {
      ++motion_lines;
      std::istringstream vals(line);
      std::vector<double> v{std::istream_iterator<double>(vals), std::istream_iterator<double>()};
      ASSERT_EQ(v.size(), 6u + 3u * 11u) << line;  // root 6 channels, 11 joints x 3
      for (size_t k = 3; k < v.size(); ++k) EXPECT_EQ(v[k], 0.0) << "rest pose: no rotation";
      EXPECT_GT(v[1], 50.0) << "hips above the floor (cm)";
    }
  }
  EXPECT_EQ(frames, 7);
  EXPECT_EQ(motion_lines, 7);
  std::ifstream ev(tmp("rest.jsonl"));
  std::string text((std::istreambuf_iterator<char>(ev)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("rest_pose_only"), std::string::npos) << text;
  bool skip = false;
  const nlohmann::json j = parse_bvh_with_three(bvh, skip);
  if (skip) GTEST_SKIP() << "node (or the build's three.js) is missing: BVHLoader check skipped";
  EXPECT_EQ(j["frames"], 7) << j;
  EXPECT_EQ(j["joints"], 12) << j;
}

TEST(MocapCli, BadCalibrationAndCameraSettingsAreClearErrorsAndWriteNothing) {
  const fs::path bvh = tmp("never.bvh");
  fs::remove(bvh);
  const fs::path junk = tmp("junk.yml");
  std::ofstream(junk) << "this is : : not [ yaml\n";
  Result r = run("run mocap --source sim:mocap --frames 3 --calibration '" + junk.string() + "' --record '" +
                 bvh.string() + "' -q");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(junk.string()), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(bvh));
  // A FileStorage document without the rig's matrices: the missing key is named.
  const fs::path norig = tmp("norig.yml");
  std::ofstream(norig) << "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  r = run("run mocap --source sim:mocap --frames 3 --calibration '" + norig.string() + "' --record '" + bvh.string() +
          "' -q");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("M1"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(bvh));
  // Camera settings that are not numbers: named file and key, before any device is touched.
  const fs::path settings = tmp("cam.yaml");
  std::ofstream(settings) << "%YAML:1.0\n---\nexposure: bright\n";
  r = run("run mocap --source 'stereo:camera:0?settings=" + settings.string() +
          ",camera:1?settings=" + settings.string() + "' --frames 3 --record '" + bvh.string() + "' -q");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cam.yaml"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(bvh));
  // App settings out of range or malformed.
  r = run("run mocap --source sim:mocap --frames 3 --set median=4 --record '" + bvh.string() + "' -q");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("median"), std::string::npos) << r.out;
  r = run("run mocap --source sim:mocap --frames 3 --set h_min=400 -q");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("h_min"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(bvh));
  // --record on an app that cannot record.
  r = run("run view --source sim:testpattern --frames 2 --record '" + bvh.string() + "' -q");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_FALSE(fs::exists(bvh));
}

TEST(MocapCli, TuneSkinProposesARangeHoldingTheSimulatorsSkin) {
  const fs::path out = tmp("skin.yml");
  fs::remove(out);
  Result r = run("mocap tune-skin --source 'sim:mocap?seed=2' --frames 3 --out '" + out.string() + "'");
  ASSERT_EQ(r.code, 0) << r.out;
  cv::FileStorage fs(out.string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  const int h_min = fs["h_min"], h_max = fs["h_max"], s_min = fs["s_min"], s_max = fs["s_max"];
  // The skin of sim:mocap (sampled independently in the simulator's docs and the eval): hue
  // around 5-19, saturation 60-110 for the hands.
  EXPECT_TRUE(h_min <= 8 || h_min > 150) << h_min;
  EXPECT_GE(h_max, 15);
  EXPECT_LE(h_max, 40);
  EXPECT_LE(s_min, 65);
  EXPECT_GE(s_max, 105);
  // The run uses the file.
  r = run("run mocap --source 'sim:mocap?seed=2' --frames 2 --config '" + out.string() +
          "' -q --events file:" + tmp("tuned.jsonl").string());
  EXPECT_EQ(r.code, 0) << r.out;
  // A box outside the frame, or a source without truth and no box: clear errors, nothing written.
  fs::remove(out);
  r = run("mocap tune-skin --source 'sim:mocap' --frames 1 --box 600,400,100,100 --out '" + out.string() + "'");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("outside"), std::string::npos) << r.out;
  r = run("mocap tune-skin --source sim:testpattern --frames 1 --out '" + out.string() + "'");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("--box"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace

namespace {
/// The share of frames 40+ of `spec` whose visible truth palm centres lie on the left view's
/// skin mask, with the hand guard on or off.
double palm_kept(const std::string& spec, bool guard) {
  MocapAppOptions o;
  if (!guard) o.skin.bg_guard_still_frames = 0;
  auto src = open_source(spec);
  MocapTracker tr(StereoRig::read(src->info().calibration, spec), o);
  const mocap::SkinStage* skin = nullptr;
  for (const Stage* st : tr.stages())
    if ((skin = dynamic_cast<const mocap::SkinStage*>(st))) break;
  if (!skin) return -1;
  Frame f;
  int n = 0, kept = 0;
  for (int i = 0; src->read(f); ++i) {
    tr.process(f.color, f.right, f.timestamp);
    if (i < 40) continue;
    for (const auto& h : f.truth["hands"]) {
      if (!h["visible_left"].get<bool>()) continue;
      const cv::Point2d p = xy(h["left"]) / o.skin.downscale;
      const cv::Point q(cvRound(p.x), cvRound(p.y));
      if (!cv::Rect(0, 0, skin->mask().cols, skin->mask().rows).contains(q)) continue;
      ++n, kept += skin->mask().at<uchar>(q) > 0;
    }
  }
  return n ? double(kept) / n : -1;
}
}  // namespace

TEST(MocapSkin, TheHandGuardKeepsAMovingPalmFromTheBackground) {
  // Seed 4 at 1.15 m: the palms' even skin held within bg_steady long enough to be learned as
  // background (measured: the palm centre on the mask in 0.37 of frames without the guard,
  // 0.53 with it; seed 5: 0.81 / 0.92).
  const std::string spec = "sim:mocap?calibration=1&frames=130&distance=1150&seed=4";
  const double without = palm_kept(spec, false), with = palm_kept(spec, true);
  EXPECT_GE(with, 0.5);
  EXPECT_GT(with, without + 0.1) << "without the guard " << without;
}

TEST(MocapSkin, TheHandGuardSkipsStillHandsAndHandsFarFromTheHead) {
  MocapSkinOptions o;
  o.bg_guard_radii = 2, o.bg_guard_reach_mm = 1000, o.bg_guard_still_frames = 3;
  std::vector<MocapRegion> regions(2);
  regions[0].radius = 10, regions[1].radius = 5;
  MocapLabels labels;
  labels.region = {-1, 0, 1};
  labels.point = {cv::Point2d(0, 0), cv::Point2d(100, 100), cv::Point2d(300, 100)};
  std::array<MocapEffectorState, 3> eff{};
  eff[kMocapHead].valid = true, eff[kMocapHead].world = {0, 0, 1500};
  eff[kMocapLeft].measured = true, eff[kMocapLeft].world = {300, 200, 1300};   // 0.37 m from the head
  eff[kMocapLeft].left = {100, 100}, eff[kMocapLeft].right = {60, 101};          // disparity 40
  eff[kMocapRight].measured = true, eff[kMocapRight].world = {0, 0, 3200};      // the backdrop
  mocap::HandGuard state;
  std::vector<cv::Rect> left, right;
  for (int frame = 0; frame < 6; ++frame) {
    left.clear(), right.clear();
    labels.point[kMocapLeft].x = frame < 2 ? 100 + 5 * frame : 105;  // moves, then holds still
    mocap::guard_hands(labels, regions, eff, o, state, left, right);
    if (frame < 2 + 3 - 1) {
      ASSERT_EQ(left.size(), 1u) << "frame " << frame << ": only the near, moving hand";
      ASSERT_EQ(right.size(), 1u);
      const cv::Point2d c(left[0].x + left[0].width / 2.0, left[0].y + left[0].height / 2.0);
      EXPECT_LT(cv::norm(c - labels.point[kMocapLeft]), 1.0);
      EXPECT_NEAR(left[0].width, 2 * 2 * 10 + 1, 1);
      EXPECT_EQ(right[0].x, left[0].x - 40);
      EXPECT_EQ(right[0].y, left[0].y + 1);
    } else {
      EXPECT_TRUE(left.empty()) << "frame " << frame << ": the hand held still 3 frames";
    }
  }
  o.bg_guard_still_frames = 0;  // off
  left.clear(), right.clear();
  labels.point[kMocapLeft].x = 400;
  mocap::guard_hands(labels, regions, eff, o, state, left, right);
  EXPECT_TRUE(left.empty() && right.empty());
}

TEST(MocapCli, EvalRefusesAMisspeltOptionKey) {
  // As `run` does, before any work: an experiment must not measure the defaults under its name.
  const Result r = run("eval mocap -q --frames 2 --set palm_cor=0.5");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("unknown option 'palm_cor'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("palm_core"), std::string::npos) << r.out;
}

namespace {
/// Share of frames [from, to) of `spec` whose head label is the region holding the truth face
/// point (frames where some region holds it).
double head_right(const std::string& spec, const MocapAppOptions& o, int from, int to) {
  auto src = open_source(spec);
  MocapTracker tr(StereoRig::read(src->info().calibration, spec), o);
  Frame f;
  int n = 0, ok = 0;
  for (int i = 0; i < to && src->read(f); ++i) {
    tr.process(f.color, f.right, f.timestamp);
    if (i < from) continue;
    const int truth = truth_region(tr.regions(0), xy(f.truth["head"]["left"]));
    if (truth < 0) continue;
    ++n, ok += tr.labels().region[kMocapHead] == truth;
  }
  return n ? double(ok) / n : -1;
}
}  // namespace

TEST(MocapLabels, AFacePrintedOnTheBackdropBesideAHandIsNotTheHead) {
  // Seed 5 at 2 m: from frame 82 the cascade finds a drawn face on the rice box beside the
  // right hand's window, and without the skin check the head label moved to it for the rest of
  // the stream (measured: frames 80-130 right 0.04 without, 1.00 with).
  const std::string spec = "sim:mocap?calibration=1&frames=130&distance=2000&seed=5";
  MocapAppOptions with, without;
  without.labels.face_skin_min = 0;
  const double a = head_right(spec, with, 80, 130), b = head_right(spec, without, 80, 130);
  EXPECT_GE(a, 0.95);
  EXPECT_LT(b, a - 0.3) << "the stream no longer shows the printed face";
}

TEST(MocapTracker, AHandOutOfReachOfTheHeadIsNotMeasured) {
  // Seed 1 at 1.15 m, the first frames: before the background is learned the right hand's
  // region is a skin-coloured blob of the backdrop 3.2 m away (measured: 3.4 m from the truth).
  const std::string spec = "sim:mocap?calibration=1&frames=14&distance=1150&seed=1";
  auto farthest = [&](double reach) {
    MocapAppOptions o;
    o.track.hand_reach_mm = reach;
    auto src = open_source(spec);
    MocapTracker tr(StereoRig::read(src->info().calibration, spec), o);
    Frame f;
    double worst = 0;
    while (src->read(f)) {
      tr.process(f.color, f.right, f.timestamp);
      const auto& e = tr.effectors();
      if (!e[kMocapHead].measured) continue;
      for (int h : {kMocapLeft, kMocapRight})
        if (e[h].measured) worst = std::max(worst, cv::norm(e[h].raw - e[kMocapHead].raw));
    }
    return worst;
  };
  EXPECT_GT(farthest(0), 2000) << "the stream no longer starts with a backdrop blob measured as a hand";
  EXPECT_LE(farthest(1200), 1200);
}

TEST(MocapTracker, AHandMergedWithAnUnlearnedBackdropIsLabelledThroughTheDepthSplit) {
  // Seed 1 at 1.15 m, frames 1-8: the background model has not learned the skin-coloured wool
  // and toy yet, so each hand is one region with them, larger than a hand, and without the split
  // a stone of the backdrop was labelled the right hand. The oracle: the simulator's truth point
  // of each hand lies in the region labelled with it. The split's pieces start no 3-D track
  // (their right-view partners may still hold backdrop): the hands are not measured yet.
  const std::string spec = "sim:mocap?calibration=1&frames=9&distance=1150&seed=1";
  auto run_frames = [&](bool split, int& right_labels, int& measured) {
    MocapAppOptions o;
    o.skin.split_far = split;
    auto src = open_source(spec);
    MocapTracker tr(StereoRig::read(src->info().calibration, spec), o);
    Frame f;
    right_labels = measured = 0;
    for (int i = 0; src->read(f); ++i) {
      tr.process(f.color, f.right, f.timestamp);
      if (i < 2) continue;  // frame 0 has no head depth to split against yet
      const auto& regions = tr.regions(0);
      const auto& labels = tr.labels();
      bool all = true;
      for (const auto& h : f.truth["hands"]) {
        const int e = h["side"] == "left" ? kMocapLeft : kMocapRight;
        const int r = labels.region[static_cast<size_t>(e)];
        const cv::Point2d p = xy(h["left"]);
        all = all && r >= 0 && regions[static_cast<size_t>(r)].box.contains(cv::Point(cvRound(p.x), cvRound(p.y)));
        measured += tr.effectors()[static_cast<size_t>(e)].measured;
      }
      right_labels += all;
    }
  };
  int right = 0, measured = 0;
  run_frames(true, right, measured);
  EXPECT_EQ(right, 7) << "frames 2-8 with both hands in their labelled regions";
  EXPECT_EQ(measured, 0);
  run_frames(false, right, measured);
  EXPECT_LE(right, 1) << "without the split the stream no longer starts with merged hands";
}
