// The desk app (seed 003): touch hysteresis, the circle calibration on rendered sim:desk frames
// against the truth, the tracker on a few frames, and the CLI's errors (nothing written).
#include <gtest/gtest.h>

#include <unistd.h>
#include <tuple>
#include <vector>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "../../src/apps/desk/stages.hpp"
#include "handsight/apps/desk/desk.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/core/error.hpp"
#include "handsight/eval/desk.hpp"
#include "handsight/io/sources.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

using namespace handsight;
namespace fs = std::filesystem;

namespace {

using Result = handsight::testing::CliResult;
Result run(const std::string& args) { return handsight::testing::run_cli(args); }
fs::path tmp(const std::string& n) { return handsight::testing::temp_dir("desk") / n; }

StereoRig rig_of(Source& s) { return StereoRig::read(s.info().calibration, "sim"); }

using Step = TouchHysteresis::Step;

TEST(DeskTouch, HysteresisPressesBelowAndReleasesAbove) {
  TouchHysteresis h(DeskTouchOptions{40, 50, 2, 1, true});
  EXPECT_EQ(h.update(80, {0, 0}), Step::None);
  EXPECT_EQ(h.update(45, {0, 0}), Step::None);  // between the thresholds, not yet pressed
  EXPECT_EQ(h.update(39, {10, 10}), Step::Down);
  EXPECT_TRUE(h.touching());
  EXPECT_EQ(h.update(45, {10.5, 10}), Step::None);  // between: still down, moved < 2 px
  EXPECT_EQ(h.update(20, {14, 10}), Step::Move);
  EXPECT_EQ(h.update(20, {14, 10}), Step::None);
  EXPECT_EQ(h.update(51, {14, 10}), Step::Up);
  EXPECT_FALSE(h.touching());
  EXPECT_EQ(h.update(45, {0, 0}), Step::None);  // between again: no new press
  EXPECT_EQ(h.lost(), Step::None);
  EXPECT_EQ(h.update(0, {0, 0}), Step::Down);
  EXPECT_EQ(h.lost(), Step::Up);
}

TEST(DeskCalibration, CirclesOnRenderedFramesMatchTheTruth) {
  auto src = open_source("sim:desk?circles=1&circle_frames=4&frames=40&seed=2");
  const StereoRig rig = rig_of(*src);
  geometry::ScreenCaptureOptions co;
  co.circle_frames = 4;
  co.settle_frames = 1;
  const auto circles = geometry::capture_screen_circles(*src, rig, {1024, 768}, co);
  ASSERT_EQ(circles.size(), 9u);
  // The truth of one frame per slot: circle index, screen point and both image points.
  auto truth_src = open_source("sim:desk?circles=1&circle_frames=4&frames=40&seed=2");
  Frame f;
  for (int64_t i = 0; truth_src->read(f); ++i) {
    if (i % 4 != 2) continue;
    const auto& c = f.truth["circle"];
    if (i < 4) {
      EXPECT_TRUE(c.is_null());
      continue;
    }
    const int k = c["index"].get<int>();
    ASSERT_EQ(k, i / 4 - 1);
    const auto& r = circles[static_cast<size_t>(k)];
    ASSERT_TRUE(r.found) << r.why;
    EXPECT_NEAR(r.screen.x, c["screen"][0].get<double>(), 1e-6);
    EXPECT_NEAR(r.screen.y, c["screen"][1].get<double>(), 1e-6);
    EXPECT_NEAR(r.left.x, c["left"][0].get<double>(), 0.5);
    EXPECT_NEAR(r.left.y, c["left"][1].get<double>(), 0.5);
    EXPECT_NEAR(r.right.x, c["right"][0].get<double>(), 0.5);
    EXPECT_NEAR(r.right.y, c["right"][1].get<double>(), 0.5);
  }
  const auto cal = geometry::solve_screen_calibration(rig, {1024, 768}, circles);
  EXPECT_LT(cal.residual_px, 1.5);
  // Against the simulator's plane (camera.yaml screen_plane).
  cv::FileStorage fs = src->info().calibration.open();
  cv::Mat plane;
  fs["screen_plane"] >> plane;
  ASSERT_EQ(plane.total(), 4u);
  plane.convertTo(plane, CV_64F);
  const cv::Vec3d n(plane.at<double>(0), plane.at<double>(1), plane.at<double>(2));
  EXPECT_GT(std::abs(cal.plane.normal.dot(n / cv::norm(n))), 0.9995);
}

TEST(DeskTracker, FollowsTheSimFingertipAndFindsAHandPresentAtStart) {
  const StereoRig rig = [] {
    auto s = open_source("sim:desk?frames=1");
    return rig_of(*s);
  }();
  const auto screen = calibrate_sim_desk_screen("sim:desk", 1);
  // Per frame of the first 60 (the hand is in view from frame 0): found, and screen error (px).
  auto follow = [&](int warmup, std::vector<int>& found, std::vector<double>& err, cv::Mat* pic) {
    Config c;
    c.set_override("background_warmup_frames", std::to_string(warmup));
    // The old start is the whole old picture model: learning under blobs off the screen's edge
    // at the outside rate (background_islands) also finds the hand sooner (14 of frames 0-29).
    if (warmup == 0) c.set_override("background_islands", "false");
    DeskTracker t(rig, screen, desk_app_schema().read(c));
    auto src = open_source("sim:desk?frames=90&seed=1");
    Frame f;
    while (src->read(f)) {
      t.process(f.color, f.right, f.timestamp);
      const auto& tip = f.truth["fingertip"];
      const DeskPointer* p = nullptr;  // the oldest fingertip still seen (as eval desk scores)
      for (const auto& q : t.pointers())
        if (!q.lost && (!p || q.track < p->track)) p = &q;
      const bool ok = tip.is_object() && tip["visible_left"].get<bool>() && p;
      found.push_back(ok);
      err.push_back(
          ok ? cv::norm(p->screen - cv::Point2d(tip["screen"][0].get<double>(), tip["screen"][1].get<double>())) : 0.0);
    }
    EXPECT_EQ(t.stages().size(), 5u);
    if (pic) {
      t.draw(f.color, f.right, *pic);
      EXPECT_EQ(pic->cols, 2 * f.color.cols);
      // Frames of another size are an error, not a crash.
      EXPECT_THROW(t.process(cv::Mat(240, 320, CV_8UC3), cv::Mat(240, 320, CV_8UC3), 10), InputError);
    }
  };
  auto count = [](const std::vector<int>& v, int a, int b) { return std::count(v.begin() + a, v.begin() + b, 1); };
  auto mean_err = [](const std::vector<int>& found, const std::vector<double>& e, int a, int b) {
    double s = 0;
    int n = 0;
    for (int i = a; i < b; ++i)
      if (found[static_cast<size_t>(i)]) s += e[static_cast<size_t>(i)], ++n;
    return n ? s / n : 1e9;
  };
  // Without a warm-up the first frame is the screen's picture, so a hand already in it is found once it
  // has moved off where it was (seed 1: from frame 53, when its arm has left the screen's edge);
  // from then on in every frame, within a few px.
  std::vector<int> f0;
  std::vector<double> e0;
  cv::Mat pic;
  follow(0, f0, e0, &pic);
  EXPECT_LE(count(f0, 0, 30), 10) << "a hand in the first frame is (mostly) learnt as the screen";
  EXPECT_GE(count(f0, 55, 90), 34);
  EXPECT_LT(mean_err(f0, e0, 55, 90), 6.0);
  // With a warm-up (the default) the first frame's dark pixels are left to the luminance rule:
  // found at once.
  std::vector<int> f1;
  std::vector<double> e1;
  follow(30, f1, e1, nullptr);
  EXPECT_GE(count(f1, 0, 30), 28);
  EXPECT_LT(mean_err(f1, e1, 0, 30), 10.0);
  EXPECT_LT(mean_err(f1, e1, 55, 90), 6.0);
}

// Seed 4's hand starts over two windows' title bars. Learnt as the screen in the first frame,
// they stayed "hand" after it left (the hand's guard kept them from being relearnt), joined its
// blob and gave a fingertip on the screen at 20 mm: a false touch at frames 104-111. With the
// warm-up, and no presses on unknown picture, no touch is reported while the truth has none.
TEST(DeskTracker, DarkScreenPartsUnderTheStartingHandMakeNoTouch) {
  auto src = open_source("sim:desk?content=windows&frames=1200&seed=4");  // eval desk's taps stream
  const StereoRig rig = rig_of(*src);
  const auto screen = calibrate_sim_desk_screen("sim:desk", 4);
  DeskTracker t(rig, screen, DeskAppOptions{});
  DeskAppOptions first_frame;  // the old start: the first frame is the picture everywhere
  first_frame.blob.background_warmup_frames = 0;
  first_frame.blob.skin = "";                   // (the skin model alone also avoids this false touch)
  first_frame.blob.close_px = 0;                // (... and so does the closing)
  first_frame.touch.require_hover = false;      // (... and so does the descent a press needs)
  first_frame.blob.background_islands = false;  // (... and so does relearning off the hand)
  DeskTracker old(rig, screen, first_frame);
  Frame f;
  auto touching = [](const DeskTracker& k) {
    for (const auto& p : k.pointers())
      if (p.touching && !p.lost) return true;
    return false;
  };
  // Touches as eval desk scores them: a found touch (a run of touching frames) is false when no
  // frame of it is touching in the truth (it presses at 40 mm, a little before the contact).
  struct Runs {
    bool down = false, overlaps = false;
    int false_touches = 0, touches = 0;
    void step(bool found, bool truth) {
      if (found && !down) ++touches, overlaps = false;
      if (found) overlaps = overlaps || truth;
      if (!found && down && !overlaps) ++false_touches;
      down = found;
    }
  } ours, first;
  int truth_frames = 0;
  for (int i = 0; i < 130 && src->read(f); ++i) {
    t.process(f.color, f.right, f.timestamp);
    old.process(f.color, f.right, f.timestamp);
    const auto& tip = f.truth["fingertip"];
    const bool truth = tip.is_object() && tip["touch"].get<bool>();
    truth_frames += truth;
    ours.step(touching(t), truth);
    first.step(touching(old), truth);
  }
  ours.step(false, false), first.step(false, false);
  ASSERT_GT(truth_frames, 0) << "the stream has a true touch in these frames";
  EXPECT_GE(first.false_touches, 1) << "the case: the first-frame picture makes a false touch here";
  EXPECT_EQ(ours.false_touches, 0);
  EXPECT_GE(ours.touches, 1) << "the true touch is found";
}

// Frames where the simulated fingertip rests on the screen (the truth's `touch` flag, below the
// touch height, or its scripted `touch` phase), and of those the frames where a touching pointer
// is within 15 px of it.
enum class Resting { TouchTruth, TouchPhase };
void count_resting_near(const std::string& spec, const geometry::ScreenCalibration& screen, const DeskAppOptions& o,
                        Resting which, int& resting, int& near) {
  auto src = open_source(spec);
  DeskTracker t(rig_of(*src), screen, o);
  Frame f;
  resting = near = 0;
  while (src->read(f)) {
    t.process(f.color, f.right, f.timestamp);
    const auto& tip = f.truth["fingertip"];
    if (!tip.is_object()) continue;
    if (which == Resting::TouchTruth ? !tip["touch"].get<bool>() : tip["phase"] != "touch") continue;
    ++resting;
    const cv::Point2d truth(tip["screen"][0].get<double>(), tip["screen"][1].get<double>());
    for (const auto& p : t.pointers())
      if (p.touching && !p.lost && cv::norm(p.screen - truth) < 15) {
        ++near;
        break;
      }
  }
}

TEST(DeskTracker, AFingertipRestingForSecondsIsNotLearntAsPicture) {
  // Seed 20's centre target with the fingertip resting on it for 8 s (240 frames). Learning the
  // picture under the hand (background_rate_hand) pulls the fingertip's pixels into the picture
  // until the tip drops out of the mask and the pointer jumps; the skin model keeps skin out of
  // that learning. Oracle: the simulator's fingertip on the screen.
  const std::string spec = "sim:desk?content=windows&seed=20&targets=512,384&hold_frames=240&frames=340";
  const auto screen = calibrate_sim_desk_screen("sim:desk", 20);
  auto run = [&](const std::string& skin, int& resting, int& near) {
    DeskAppOptions o;
    o.blob.skin = skin;
    // The closing (close_px) alone also keeps this tip (255 of 259 frames near without the skin
    // model); it is off here so that the case tests the picture learning.
    o.blob.close_px = 0;
    count_resting_near(spec, screen, o, Resting::TouchTruth, resting, near);
  };
  int resting = 0, near_skin = 0, near_without = 0;
  run(DeskBlobOptions{}.skin, resting, near_skin);
  run("", resting, near_without);
  ASSERT_GT(resting, 200) << "the stream rests the fingertip on the screen";
  // Measured: 247 of 259 with the skin model, 139 without (the first frames of the contact are
  // before the press).
  EXPECT_LT(near_without, 0.7 * resting) << "the case: without the skin model the resting tip is lost";
  EXPECT_GT(near_skin, 0.9 * resting);
}

TEST(DeskTracker, AFingerOverScreenContentOfItsOwnColourStaysOneBlob) {
  // Seed 18's centre target: the finger rests across a window's grey text lines, whose pixels
  // differ from the finger's by less than background_contrast. The picture test cuts the finger
  // into stripes there, the opening erases them and the fingertip is taken on the knuckles;
  // the closing within the luminance mask (close_px) joins the stripes again. Oracle: the
  // simulator's fingertip on the screen.
  const std::string spec = "sim:desk?content=windows&seed=18&targets=512,384&hold_frames=120&frames=220";
  const auto screen = calibrate_sim_desk_screen("sim:desk", 18);
  auto run = [&](int close_px, int& resting, int& near) {
    DeskAppOptions o;
    o.blob.close_px = close_px;
    count_resting_near(spec, screen, o, Resting::TouchPhase, resting, near);
  };
  int resting = 0, near_closed = 0, near_open = 0;
  run(DeskBlobOptions{}.close_px, resting, near_closed);
  run(0, resting, near_open);
  ASSERT_GT(resting, 100) << "the stream rests the fingertip on the screen";
  EXPECT_LT(near_open, 0.7 * resting) << "the case: without the closing the finger splits";
  EXPECT_GT(near_closed, 0.9 * resting);
  std::printf("resting %d, near with the closing %d, without %d\n", resting, near_closed, near_open);
}

TEST(DeskTracker, AWrongPictureOffTheHandIsRelearntNotHeldAsHand) {
  // Seed 38's taps stream: the finger lies across a window's title bar from the first frames,
  // before the bar was ever seen, so after the warm-up the picture there takes the finger's
  // colours. When the finger moves on (frame ~90), that strip of the bar differs from the
  // picture and is masked as hand; under the hand the picture is relearnt only slowly, so the
  // strip held itself for hundreds of frames (and joined the finger later: a missed tap at
  // 498-530). It does not enter from the screen's edge, so it is no hand, and the picture under
  // it follows the frames at the outside rate. Oracle: the same stream rendered without the
  // hand; a mask pixel where the frame equals that render (|dB|+|dG|+|dR| <= 60) is no hand.
  const std::string spec = "sim:desk?content=windows&frames=130&seed=38";
  const auto screen = calibrate_sim_desk_screen("sim:desk", 38);
  auto ghost_pixels = [&](bool islands) {
    auto src = open_source(spec), bare = open_source(spec + "&hand=0");
    DeskAppOptions o;
    o.blob.background_islands = islands;
    DeskTracker t(rig_of(*src), screen, o);
    Frame f, g;
    int ghosts = 0;
    for (int i = 0; src->read(f) && bare->read(g); ++i) {
      t.process(f.color, f.right, f.timestamp);
      if (i < 100) continue;
      for (int v = 0; v < 2; ++v) {
        cv::Mat d, sum, same;
        cv::absdiff(v ? f.right : f.color, v ? g.right : g.color, d);
        cv::transform(d, sum, cv::Matx13f(1, 1, 1));
        cv::compare(sum, 60, same, cv::CMP_LE);
        cv::bitwise_and(same, t.blob_mask(v), same);
        ghosts += cv::countNonZero(same);
      }
    }
    return ghosts;
  };
  const int held = ghost_pixels(false), relearnt = ghost_pixels(true);
  // Measured: 20 k without the rule (about 700 per frame), 0 with it.
  EXPECT_GT(held, 10000) << "the case: the wrong picture holds a strip of the title bar as hand";
  EXPECT_LT(relearnt, held / 20);
  std::printf("ghost mask pixels over frames 100-129: held %d, relearnt %d\n", held, relearnt);
}

TEST(DeskStereo, TheApexOfASphericalEndFromItsTwoSilhouettes) {
  // A sphere (the finger's end: radius 7 mm, centre C) over a desk plane, its axis along the
  // baseline and 30 degrees down towards the plane; the apex A = C + r a. Each view sees the
  // sphere's silhouette, whose end along the axis' image direction is where that camera's line
  // of sight grazes the sphere, not A. Oracle: the silhouette computed from the sphere's
  // tangent cone (3600 points of the tangency circle projected), and A itself.
  StereoRig rig;
  for (CameraModel* c : {&rig.left, &rig.right}) c->K = cv::Matx33d(600, 0, 320, 0, 600, 240, 0, 0, 1);
  rig.T = {-120, 0, 0};
  geometry::Plane plane;  // a desk seen from 45 degrees above, normal towards the cameras
  plane.normal = cv::normalize(cv::Vec3d(0, -1, -1));
  plane.d = -plane.normal.dot(cv::Vec3d(0, 0, 700));
  const double r = 7, pitch = 30 * CV_PI / 180;
  const cv::Vec3d n = plane.normal, C = cv::Vec3d(20, 0, 700) + n * r;
  const cv::Vec3d a = cv::normalize(std::cos(pitch) * cv::Vec3d(-1, 0, 0) - std::sin(pitch) * n);
  const cv::Vec3d A = C + a * r;
  desk::Tips tips;
  for (int v = 0; v < 2; ++v) {
    const CameraModel& cam = v == 0 ? rig.left : rig.right;
    const cv::Vec3d O = v == 0 ? cv::Vec3d(0, 0, 0) : cv::Vec3d(120, 0, 0);  // camera centre, left frame
    auto image = [&](const cv::Vec3d& P) {
      const cv::Point3d q = v == 0 ? cv::Point3d(P[0], P[1], P[2]) : rig.to_right(cv::Point3d(P[0], P[1], P[2]));
      return cam.project(q);
    };
    const cv::Point2d c = image(C);
    cv::Point2d u = image(C + a) - c;
    u *= 1.0 / cv::norm(u);
    const cv::Point2d w(-u.y, u.x);
    // Tangency circle of the cone from O: centre O + D (1 - r²/d²), radius r sqrt(1 - r²/d²).
    const cv::Vec3d D = C - O;
    const double d2 = D.dot(D), rho = r * std::sqrt(1 - r * r / d2);
    const cv::Vec3d q0 = O + D * (1 - r * r / d2), e1 = cv::normalize(D.cross(cv::Vec3d(0, 1, 0))),
                    e2 = cv::normalize(D.cross(e1));
    DeskTip t;
    double far = -1e9, wide = 0;
    for (int k = 0; k < 3600; ++k) {
      const double th = k * 2 * CV_PI / 3600;
      const cv::Point2d p = image(q0 + rho * (std::cos(th) * e1 + std::sin(th) * e2));
      if ((p - c).dot(u) > far) far = (p - c).dot(u), t.image = t.end = p;
      wide = std::max(wide, std::abs((p - c).dot(w)));
    }
    t.axis = u;
    t.half_width_px = wide;
    tips.views[static_cast<size_t>(v)].push_back(t);
  }
  auto measured = [&](bool cap) {
    DeskTrackOptions o;
    o.cap_model = cap;
    desk::StereoStage stage(o, rig, plane);
    desk::Tracks out;
    stage.set_time(0);
    stage.run(tips, out);
    EXPECT_EQ(out.tracks.size(), 1u);
    const cv::Point3d X = out.tracks.empty() ? cv::Point3d() : out.tracks[0].measured_apex;
    return cv::norm(cv::Vec3d(X.x, X.y, X.z) - A);
  };
  const double silhouettes = measured(false), apex = measured(true);
  EXPECT_GT(silhouettes, 2.0) << "the case: the silhouette ends triangulate off the apex";
  EXPECT_LT(apex, 0.5);
  std::printf("off the apex: silhouette ends %.2f mm, cap model %.2f mm\n", silhouettes, apex);
}

TEST(DeskTracker, TheFingersRoundEndPutsTheTipOnItsApex) {
  // Seed 40 (a subject with thick fingers) resting on the centre target, as in Table 1. The
  // contour mean of the tip lay up to a pixel inside the outline's end, differently in the two
  // views, and the two outline ends are different points of the round end: the triangulated
  // tip was 6.5 px (screen) and 3.4 mm (depth) off. The sub-pixel end of the outline (end_fit) and
  // the apex of a spherical end (cap_model) put it on the apex. Oracle: the simulator's tip.
  const std::string spec = "sim:desk?content=windows&seed=40&targets=512,384&hold_frames=120&frames=220";
  const auto screen = calibrate_sim_desk_screen("sim:desk", 40);
  struct Err {
    double x = 0, y = 0, dist = 0;
    int n = 0;
  };
  auto mean_error = [&](bool model) {
    DeskAppOptions o;
    o.fingertip.end_fit = o.track.cap_model = model;
    auto src = open_source(spec);
    DeskTracker t(rig_of(*src), screen, o);
    Frame f;
    Err e;
    for (int i = 0; src->read(f); ++i) {
      t.process(f.color, f.right, f.timestamp);
      const auto& tip = f.truth["fingertip"];
      if (!tip.is_object() || tip["phase"] != "touch" || t.pointers().empty()) continue;
      const DeskPointer& p = t.pointers().front();
      e.x += p.screen.x - tip["screen"][0].get<double>();
      e.y += p.screen.y - tip["screen"][1].get<double>();
      e.dist += p.plane_distance_mm - tip["distance_mm"].get<double>();
      ++e.n;
    }
    if (e.n > 0) e.x /= e.n, e.y /= e.n, e.dist /= e.n;
    return e;
  };
  const Err contour = mean_error(false), cap = mean_error(true);
  ASSERT_GT(cap.n, 100) << "the stream rests the fingertip on the screen";
  // Measured: x / y / depth +1.8 / +6.5 px / +3.4 mm from the contour's tips, +1.0 / +2.2 / +1.0
  // with both rules.
  EXPECT_GT(contour.y, 5.5) << "the case: the contour's tips are far off in depth";
  EXPECT_LT(std::abs(cap.x), 1.5);
  EXPECT_LT(std::abs(cap.y), 0.5 * contour.y);
  EXPECT_LT(std::abs(cap.dist), 3.0);
  std::printf("mean error x/y px, depth mm: contour %.2f/%.2f/%.2f, end fit + cap %.2f/%.2f/%.2f (%d frames)\n",
              contour.x, contour.y, contour.dist, cap.x, cap.y, cap.dist, cap.n);
}

TEST(DeskApp, MissingOrBadScreenFilesAreClearErrors) {
  const AppSpec* spec = find_app("desk");
  ASSERT_TRUE(spec && spec->create);
  auto src = open_source("sim:desk?frames=1");
  AppContext ctx;
  ctx.calibration = src->info().calibration;
  ctx.config.set_override("screen", tmp("missing.yml").string());
  try {
    spec->create(ctx);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
  AppContext none;  // no rig
  EXPECT_THROW(spec->create(none), InputError);
  AppContext real = ctx;  // a real source without a screen file
  real.config = Config();
  real.calibration.origin = "stereo:0,1";
  try {
    spec->create(real);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("calibrate screen"), std::string::npos) << e.what();
  }
  // Every option has a row (--help-config).
  bool has_mask = false;
  for (const auto& r : spec->options()) has_mask = has_mask || r.key == "mask";
  EXPECT_TRUE(has_mask);
}

TEST(DeskCli, CalibrateScreenWritesAndFailsCleanly) {
  const fs::path out = tmp("screen.yml");
  fs::remove(out);
  Result r = run("calibrate screen --source 'sim:desk?circles=1&frames=100' --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("RMS screen residual"), std::string::npos) << r.out;
  EXPECT_NO_THROW(geometry::ScreenCalibration::load(out.string()));

  const fs::path bad = tmp("bad_screen.yml");
  fs::remove(bad);
  // No circle changes enough: fewer than 6 circles, named, nothing written.
  r =
      run("calibrate screen --source 'sim:desk?circles=1&circle_frames=3&frames=30' --settle 1 --min-difference 250 "
          "--out " +
          bad.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("only 0 of 9 circles"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("circle 1 at screen"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(bad));
  // A rig for another image size.
  auto s = open_source("sim:desk?frames=1&width=320&height=240");
  std::ofstream(tmp("rig320.yml")) << s->info().calibration.yaml;
  r = run("calibrate screen --source 'sim:desk?circles=1&frames=30' --rig " + tmp("rig320.yml").string() + " --out " +
          bad.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("320x240"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(bad));
  // A missing rig file and a malformed one.
  r = run("calibrate screen --source 'sim:desk?circles=1' --rig " + tmp("nope.yml").string() + " --out " +
          bad.string());
  EXPECT_NE(r.code, 0);
  std::ofstream(tmp("junk.yml")) << "%YAML:1.0\n---\nfoo: 1\n";
  r = run("calibrate screen --source 'sim:desk?circles=1' --rig " + tmp("junk.yml").string() + " --out " +
          bad.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("M1"), std::string::npos) << r.out;
  // eval desk refuses a misspelt option key, as run does, before any work.
  r = run("eval desk -q --frames 5 --set backgroun_contrast=40");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("unknown option 'backgroun_contrast'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("background_contrast"), std::string::npos) << r.out;
  // The simulator shows circles only with circles=1.
  r = run("calibrate screen --source sim:desk --out " + bad.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("circles=1"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(bad));
  // The app runs with the screen file and lists its options (the hand is in the first frame:
  // with a warm-up it is found from there, see DeskTracker above).
  r = run("run desk --source 'sim:desk?frames=8' -q --calibration " + out.string() +
          " --set background_warmup_frames=30 --events file:" + tmp("ev.jsonl").string());
  EXPECT_EQ(r.code, 0) << r.out;
  std::ifstream ev(tmp("ev.jsonl"));
  std::string line;
  int fingertips = 0;
  while (std::getline(ev, line)) fingertips += line.find("\"type\":\"fingertip\"") != std::string::npos;
  EXPECT_GE(fingertips, 6);
  r = run("run desk --help-config");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("press_mm"), std::string::npos) << r.out;

  // run desk: no screen calibration names the command that makes one; nothing is written.
  const fs::path video = tmp("desk.avi");
  r = run("run desk --source 'sim:desk?frames=4' -q --video " + video.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("no screen calibration"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("handsight calibrate screen"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--calibration screen.yml"), std::string::npos) << r.out;
  r = run("run desk --source 'sim:desk?frames=4' -q --calibration " + tmp("nope.yml").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find(tmp("nope.yml").string()), std::string::npos) << r.out;
  // A screen file made with a rig for 320x240 images, run on 640x480 frames.
  const fs::path small = tmp("screen320.yml");
  r = run("calibrate screen --source 'sim:desk?circles=1&frames=100&width=320&height=240' --out " + small.string());
  ASSERT_EQ(r.code, 0) << r.out;
  r = run("run desk --source 'sim:desk?frames=4' -q --calibration " + small.string() + " --video " + video.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("320x240"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(video));
  // A bad graph file: named, no layout and no video written.
  std::ofstream(tmp("bad_graph.json")) << R"({"nodes":["a"],"edges":[["a","b"]]})";
  r = run("run desk --source 'sim:desk?frames=4' -q --calibration " + out.string() + " --graph " +
          tmp("bad_graph.json").string() + " --video " + video.string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("graph '" + tmp("bad_graph.json").string() + "'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown node"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(tmp("bad_graph.layout.json")));
  EXPECT_FALSE(fs::exists(video));
  // A good one: the final layout is written beside it, every node inside the screen.
  std::ofstream(tmp("g.json")) << R"({"nodes":["a","b","c","d"],"edges":[["a","b"],["b","c"],["c","d"],["d","a"]]})";
  r = run("run desk --source 'sim:desk?frames=6' -q --calibration " + out.string() + " --graph " +
          tmp("g.json").string() + " --events file:" + tmp("ev2.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream lj(tmp("g.layout.json"));
  ASSERT_TRUE(lj.good());
  const auto layout = nlohmann::json::parse(lj);
  ASSERT_EQ(layout["nodes"].size(), 4u);
  for (const auto& n : layout["nodes"]) {
    EXPECT_GE(n["x"].get<double>(), 0);
    EXPECT_LE(n["x"].get<double>(), 1024);
  }
  EXPECT_EQ(layout["frames"], 6);
  r = run("run view --source 'sim:testpattern?frames=1' -q --graph " + tmp("g.json").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("--graph is the desk app's"), std::string::npos) << r.out;
  fs::remove_all(out.parent_path());
}

}  // namespace

namespace {

// The touch stage's tests: the screen plane z = 1000 mm (normal towards the camera), screen
// point = (x + 500, y + 400), and a plain left camera.
geometry::ScreenCalibration touch_test_screen() {
  geometry::ScreenCalibration screen;
  screen.plane.normal = {0, 0, -1};
  screen.plane.d = 1000;
  screen.map.A = cv::Matx<double, 2, 4>(1, 0, 0, 500, 0, 1, 0, 400);
  return screen;
}

StereoRig touch_test_rig() {
  StereoRig rig;
  rig.left.K = cv::Matx33d(500, 0, 320, 0, 500, 240, 0, 0, 1);
  return rig;
}

using TrackAt = std::tuple<int, double, double, int>;  ///< id, x mm, height above the screen mm, hits

/// Fingertips measured this frame, each at (x, 0) and its height above touch_test_screen().
desk::Tracks measured_tracks(const std::vector<TrackAt>& tracks) {
  desk::Tracks in;
  for (const auto& [id, x, height, hits] : tracks) {
    DeskTrack t;
    t.id = id, t.measured = true, t.hits = hits, t.world = t.apex = {x, 0, 1000 - height};
    in.tracks.push_back(t);
  }
  return in;
}

}  // namespace

// The touch stage's gates around the hysteresis (seed 003 §5 thresholds): only measured frames
// of a confirmed fingertip press, and only after it was seen hovering.
TEST(DeskTouch, OnlyMeasuredConfirmedFingertipsThatHoveredPress) {
  const geometry::ScreenCalibration screen = touch_test_screen();
  const StereoRig rig = touch_test_rig();
  DeskTouchOptions o;  // press 40, release 60, 3 hits
  o.require_hover = true;
  desk::TouchStage stage(o, screen, rig);
  desk::Pointers out;
  auto frame = [&](int id, double height, bool measured, int hits) {
    desk::Tracks in;
    DeskTrack t;
    t.id = id;
    t.measured = measured;
    t.hits = hits;
    t.world = t.apex = {10, 20, 1000 - height};
    in.tracks.push_back(t);
    stage.run(in, out);
    EXPECT_NEAR(out.pointers.at(0).plane_distance_mm, height, 1e-9);
    EXPECT_NEAR(out.pointers.at(0).screen.x, 510, 1e-9);
    return out.steps.empty() ? TouchHysteresis::Step::None : out.steps[0].second;
  };
  // A track that starts at the screen never touches (a mismatched pair), however long it lasts.
  for (int h = 1; h < 10; ++h) EXPECT_EQ(frame(1, 10, true, h), Step::None);
  // A track that hovers, then comes down: presses on the first measured frame below 40 mm...
  EXPECT_EQ(frame(2, 80, true, 1), Step::None);
  EXPECT_EQ(frame(2, 60, true, 2), Step::None);
  EXPECT_EQ(frame(2, 20, false, 2), Step::None) << "a coasting prediction does not press";
  EXPECT_EQ(frame(2, 20, true, 3), Step::Down);
  EXPECT_TRUE(out.pointers[0].touching);
  // ... and does not release on a coasting frame above the release height.
  EXPECT_EQ(frame(2, 70, false, 3), Step::None);
  EXPECT_TRUE(out.pointers[0].touching);
  EXPECT_EQ(frame(2, 70, true, 4), Step::Up);
  // Too few hits: no press even after hovering.
  EXPECT_EQ(frame(3, 80, true, 1), Step::None);
  EXPECT_EQ(frame(3, 20, true, 2), Step::None);
  // require_hover off: a hand put down touching presses once confirmed.
  o.require_hover = false;
  desk::TouchStage eager(o, screen, rig);
  desk::Tracks in;
  DeskTrack t;
  t.id = 7, t.measured = true, t.hits = 3, t.world = t.apex = {0, 0, 990};
  in.tracks.push_back(t);
  eager.run(in, out);
  ASSERT_EQ(out.steps.size(), 1u);
  EXPECT_EQ(out.steps[0].second, Step::Down);
  // On picture not learnt yet (the start-up warm-up) a fingertip at the screen does not press;
  // once the picture under it is known it does, and a touch already down is not released by it.
  desk::TouchStage warming(o, screen, rig);
  t.picture_known = false;
  for (int i = 0; i < 5; ++i) {
    in.tracks = {t};
    warming.run(in, out);
    EXPECT_TRUE(out.steps.empty()) << "frame " << i;
  }
  t.picture_known = true;
  in.tracks = {t};
  warming.run(in, out);
  ASSERT_EQ(out.steps.size(), 1u);
  EXPECT_EQ(out.steps[0].second, Step::Down);
  t.picture_known = false;
  in.tracks = {t};
  warming.run(in, out);
  EXPECT_TRUE(out.steps.empty());
  EXPECT_TRUE(out.pointers.at(0).touching);
}

// A drag over dark screen content loses the fingertip's track for a few frames: the touch is
// held grace_frames, and a new track near its last point continues it (same id, no new press).
TEST(DeskTouch, ALostTouchIsContinuedByANearbyNewTrackWithinTheGrace) {
  const geometry::ScreenCalibration screen = touch_test_screen();
  const StereoRig rig = touch_test_rig();
  DeskTouchOptions o;  // press 40, release 60, 3 hits, rejoin 80 px
  o.grace_frames = 8;
  desk::Pointers out;
  struct Seen {
    std::vector<Step> steps;
    std::vector<int> touch_ids;  ///< of the touching pointers
  };
  auto frame = [&](desk::TouchStage& stage, const std::vector<TrackAt>& tracks) {
    stage.run(measured_tracks(tracks), out);
    Seen s;
    for (const auto& st : out.steps) s.steps.push_back(st.second);
    for (const auto& p : out.pointers)
      if (p.touching) s.touch_ids.push_back(p.touch_id);
    return s;
  };
  {
    desk::TouchStage stage(o, screen, rig);
    for (int h = 3; h <= 5; ++h) frame(stage, {{1, 0, 80, h}});
    const Seen down = frame(stage, {{1, 0, 10, 6}});
    ASSERT_EQ(down.steps, std::vector<Step>{Step::Down});
    const int id = down.touch_ids.at(0);
    for (int k = 0; k < 3; ++k) {  // lost: held, still touching, nothing happens
      const Seen held = frame(stage, {});
      EXPECT_TRUE(held.steps.empty());
      EXPECT_EQ(held.touch_ids, std::vector<int>{id});
    }
    // A new track 30 px away continues the touch, before and after it is confirmed.
    for (int h = 1; h <= 4; ++h) {
      const Seen cont = frame(stage, {{2, 30 + h, 10, h}});
      EXPECT_TRUE(cont.steps.empty() || cont.steps == std::vector<Step>{Step::Move});
      EXPECT_EQ(cont.touch_ids, std::vector<int>{id});
    }
    const Seen up = frame(stage, {{2, 35, 80, 5}});
    EXPECT_EQ(up.steps, std::vector<Step>{Step::Up});
    EXPECT_TRUE(up.touch_ids.empty());
  }
  {
    // No track comes back: touch_up after the grace; a far new track does not take the touch.
    desk::TouchStage stage(o, screen, rig);
    for (int h = 3; h <= 5; ++h) frame(stage, {{1, 0, 80, h}});
    ASSERT_EQ(frame(stage, {{1, 0, 10, 6}}).steps, std::vector<Step>{Step::Down});
    int frames_to_up = 0;
    for (int k = 1; k <= 20 && frames_to_up == 0; ++k)
      if (frame(stage, {{3, 300, 80, 1}}).steps == std::vector<Step>{Step::Up}) frames_to_up = k;
    EXPECT_EQ(frames_to_up, o.grace_frames + 1);
  }
  {
    // grace_frames 0: a lost touch ends on the frame its track ends (the seed's behaviour).
    o.grace_frames = 0;
    desk::TouchStage stage(o, screen, rig);
    for (int h = 3; h <= 5; ++h) frame(stage, {{1, 0, 80, h}});
    ASSERT_EQ(frame(stage, {{1, 0, 10, 6}}).steps, std::vector<Step>{Step::Down});
    EXPECT_EQ(frame(stage, {}).steps, std::vector<Step>{Step::Up});
  }
}

// require_hover (default): a press needs a descent of descent_mm below the track's highest
// measured point. A tip that starts at the screen and only rises (a finger first seen while it
// lifts) never presses; a track born near where another ended carries on that one's descent.
TEST(DeskTouch, APressNeedsADescentWhichANearbyNewTrackCarriesOn) {
  const geometry::ScreenCalibration screen = touch_test_screen();
  const StereoRig rig = touch_test_rig();
  DeskTouchOptions o;  // press 40, release 60, 3 hits, require_hover, descent 15 mm
  ASSERT_TRUE(o.require_hover);
  desk::Pointers out;
  // One frame of tracks {id, x mm, height mm, hits}: the steps it made.
  auto frame = [&](desk::TouchStage& stage, const std::vector<TrackAt>& tracks) {
    stage.run(measured_tracks(tracks), out);
    std::vector<Step> steps;
    for (const auto& st : out.steps) steps.push_back(st.second);
    return steps;
  };
  const std::vector<Step> none, down{Step::Down};
  {
    // First seen at the screen while lifting (sim:desk seed 29): below press_mm for five
    // confirmed frames, but each higher than the last.
    desk::TouchStage stage(o, screen, rig);
    int hits = 0;
    for (double h : {5.0, 3.6, 11.0, 16.0, 23.0, 28.0, 33.0}) EXPECT_EQ(frame(stage, {{1, 0, h, ++hits}}), none) << h;
  }
  {
    // Seen first low, then coming down descent_mm below that: presses then, not before.
    desk::TouchStage stage(o, screen, rig);
    EXPECT_EQ(frame(stage, {{1, 0, 35, 1}}), none);
    EXPECT_EQ(frame(stage, {{1, 0, 30, 2}}), none);
    EXPECT_EQ(frame(stage, {{1, 0, 21, 3}}), none) << "14 mm down: not yet";
    EXPECT_EQ(frame(stage, {{1, 0, 19, 4}}), down);
  }
  {
    // Hovering, lost for 5 frames on its way down, born again 20 px away below press_mm.
    desk::TouchStage stage(o, screen, rig);
    for (int h = 1; h <= 3; ++h) frame(stage, {{1, 0, 80, h}});
    for (int k = 0; k < 5; ++k) EXPECT_EQ(frame(stage, {}), none);
    EXPECT_EQ(frame(stage, {{2, 20, 10, 1}}), none);
    EXPECT_EQ(frame(stage, {{2, 20, 8, 2}}), none);
    EXPECT_EQ(frame(stage, {{2, 20, 6, 3}}), down) << "confirmed: presses on the carried descent";
  }
  {
    // ... but not from farther than descent_carry_px, nor later than descent_carry_frames.
    desk::TouchStage far(o, screen, rig);
    for (int h = 1; h <= 3; ++h) frame(far, {{1, 0, 80, h}});
    frame(far, {});
    for (int h = 1; h <= 5; ++h) EXPECT_EQ(frame(far, {{2, o.descent_carry_px + 5, 6, h}}), none);
    desk::TouchStage late(o, screen, rig);
    for (int h = 1; h <= 3; ++h) frame(late, {{1, 0, 80, h}});
    for (int k = 0; k <= o.descent_carry_frames; ++k) frame(late, {});
    for (int h = 1; h <= 5; ++h) EXPECT_EQ(frame(late, {{2, 0, 6, h}}), none);
  }
}
