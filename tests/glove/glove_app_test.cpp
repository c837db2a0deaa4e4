// The glove app end to end: tracker on drawn frames (exact oracle), on sim:glove frames,
// bad files, `handsight run glove --events tcp:PORT` read by a client socket with a haptic
// command answered on the same connection, and the library CLI round trip.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>
#include <tuple>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/app.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/pipeline.hpp"
#include "handsight/core/source.hpp"
#include "handsight/eval/glove_capture.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/segment/glove_mask.hpp"
#include "handsight/sim/glove.hpp"
#include "local_socket.hpp"

using namespace handsight;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  auto d = fs::temp_directory_path() / ("handsight_glove_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

/// A white "glove" blob on a grey background with one disc per palette colour at `pts`.
cv::Mat draw_glove(const std::vector<cv::Point2d>& pts, const std::vector<bool>& shown,
                   const std::vector<int>& radii = {}) {
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Point2d c{0, 0};
  for (const auto& p : pts) c += p;
  c *= 1.0 / pts.size();
  cv::circle(img, c, 150, cv::Scalar(235, 235, 235), cv::FILLED);
  const auto& pal = sim::default_glove_palette();
  for (size_t i = 0; i < pts.size(); ++i)
    if (shown[i])
      cv::circle(img, pts[i], radii.empty() ? 11 : radii[i], cv::Scalar(pal[i].bgr[0], pal[i].bgr[1], pal[i].bgr[2]),
                 cv::FILLED);
  return img;
}

std::vector<cv::Point2d> layout(int variant) {
  // Distinct layouts ("poses") of the 8 patches around the centre (320, 240).
  std::vector<cv::Point2d> p;
  for (int i = 0; i < 8; ++i) {
    const double a = i * 2 * M_PI / 8 + variant * 0.35 * (i % 3), r = 60 + 15 * ((i + variant) % 4);
    p.emplace_back(320 + r * std::cos(a), 240 + r * std::sin(a));
  }
  return p;
}

std::vector<cv::Point2d> transformed(const std::vector<cv::Point2d>& p, double s, double deg, cv::Point2d t) {
  const double th = deg * M_PI / 180;
  std::vector<cv::Point2d> out;
  for (const auto& q : p) {
    const cv::Point2d d = q - cv::Point2d(320, 240);
    out.emplace_back(320 + s * (std::cos(th) * d.x - std::sin(th) * d.y) + t.x,
                     240 + s * (std::sin(th) * d.x + std::cos(th) * d.y) + t.y);
  }
  return out;
}

/// A library entry captured (through the real blob path) from one drawn frame, centre (320, 240).
PoseLibraryEntry drawn_entry(const Palette& pal, const GloveTrackerOptions& o, const cv::Mat& frame,
                             const std::string& pose, cv::Vec3d rotation = {0, 0, 0}) {
  ColorLut lut(pal);
  ColorBlobExtractor ex(lut, ColorBlobsConfig{o.min_area});
  std::vector<ColorBlob> blobs;
  std::vector<ColorObservation> obs;
  PoseIdentifier id;
  ex.process(frame, blobs);
  GloveTracker::observations(blobs, obs);
  compute_identifier(obs, o.min_area, id);
  const cv::Point2d center(320, 240);
  return PoseLibraryEntry::from_identifier(id, pose, rotation, &center);
}

PoseLibrary drawn_library(const Palette& pal, GloveTrackerOptions o,
                          std::vector<bool> shown = std::vector<bool>(8, true)) {
  // Library entries from drawn frames of 4 layouts.
  PoseLibrary lib;
  for (const auto& c : pal.colors) lib.color_names.push_back(c.name);
  for (int v = 0; v < 4; ++v) lib.add(drawn_entry(pal, o, draw_glove(layout(v), shown), "layout" + std::to_string(v)));
  return lib;
}

}  // namespace

TEST(GloveTracker, DrawnFramesGiveTheirLayoutCentreScaleAndAngle) {
  const Palette pal = palette_from_sim_glove();
  GloveTrackerOptions o;
  o.background_frames = 0;
  GloveTracker tracker(pal, drawn_library(pal, o), o);
  GloveResult r;
  for (int v = 0; v < 4; ++v) {
    // Moved, shrunk and slightly rolled; one patch hidden.
    std::vector<bool> shown(8, true);
    shown[(v + 3) % 8] = false;
    const auto pts = transformed(layout(v), 0.8, 4.0, {-40, 25});
    tracker.process(draw_glove(pts, shown), r);
    ASSERT_TRUE(r.match.valid());
    EXPECT_EQ(tracker.library().entries[r.match.entry].pose, "layout" + std::to_string(v));
    EXPECT_EQ(r.identifier.colors_present(), 7);
    ASSERT_TRUE(r.placement.valid);
    EXPECT_NEAR(r.placement.center.x, 320 - 40, 1.0);
    EXPECT_NEAR(r.placement.center.y, 240 + 25, 1.0);
    EXPECT_NEAR(r.placement.scale, 0.8, 0.02);
    EXPECT_NEAR(r.placement.angle_deg, 4.0, 0.5);
  }
}

TEST(GloveTracker, WhiteBalanceFindsThePatchesAgainAfterAWarmLightStep) {
  // The light turns warm mid-stream (blue x0.8, red x1.2 on every pixel, the drawn cloth still
  // white enough to be found): with the palette alone some patches fall out of their hue
  // windows; the white balance measures the cast on the glove's cloth and, within a few
  // frames, every patch is found again and the layout matched.
  const Palette pal = palette_from_sim_glove();
  const auto run = [&](bool balance, int& found_last, bool& matched_last) {
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.white_balance = balance;
    GloveTracker tracker(pal, drawn_library(pal, o), o);
    GloveResult r;
    for (int f = 0; f < 40; ++f) {
      cv::Mat img = draw_glove(layout(1), std::vector<bool>(8, true));
      if (f >= 10) cv::multiply(img, cv::Scalar(0.8, 1.0, 1.2), img);
      tracker.process(img, r);
    }
    found_last = r.identifier.colors_present();
    matched_last = r.match.valid() && tracker.library().entries[r.match.entry].pose == "layout1";
    bool listed = false;  // timed like the others
    for (const Stage* st : tracker.stages()) listed = listed || st->name() == "balance";
    EXPECT_EQ(listed, balance);
  };
  int without = 0, with = 0;
  bool matched_without = false, matched_with = false;
  run(false, without, matched_without);
  run(true, with, matched_with);
  EXPECT_LT(without, 8) << "the cast must push a patch out of the palette for this test to mean anything";
  EXPECT_EQ(with, 8);
  EXPECT_TRUE(matched_with);
}

TEST(GloveTracker, GloveMaskRejectsAWhiteRingedDecoyAwayFromTheGlove) {
  // A bigger red disc on its own white card far from the glove: its ring is white cloth, so
  // the ring score alone prefers it; the glove mask keeps the red patch on the glove region
  // (the white region ringing the most colours), and so does the compactness re-choice.
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  const auto pts = transformed(layout(1), 0.6, 0.0, {-120, 0});
  cv::Mat img = draw_glove(pts, std::vector<bool>(8, true));
  cv::rectangle(img, cv::Rect(520, 180, 100, 120), cv::Scalar(235, 235, 235), cv::FILLED);
  cv::circle(img, {570, 240}, 30, cv::Scalar(paint[0].bgr[0], paint[0].bgr[1], paint[0].bgr[2]), cv::FILLED);
  // Either the glove mask or the compactness re-choice (the decoy is far from the other
  // patches) rejects the decoy; the control has neither.
  for (const auto& [mask, compact] :
       {std::pair{true, false}, std::pair{false, true}, std::pair{true, true}, std::pair{false, false}}) {
    SCOPED_TRACE(std::string("glove_mask=") + (mask ? "true" : "false") + " compact=" + (compact ? "true" : "false"));
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.glove_mask = mask;
    o.compact = compact;
    o.layout_refine = false;  // this test is about the two stages before it
    GloveTracker tracker(pal, drawn_library(pal, o), o);
    GloveResult r;
    tracker.process(img, r);
    ASSERT_GT(r.blobs[0].area, 0);
    if (mask || compact) {
      EXPECT_NEAR(r.blobs[0].centroid.x, pts[0].x, 1.0);
      EXPECT_NEAR(r.blobs[0].centroid.y, pts[0].y, 1.0);
    } else {
      EXPECT_NEAR(r.blobs[0].centroid.x, 570, 1.0);  // the control: the ring score alone prefers the decoy
    }
  }
}

TEST(GloveTracker, TemporalPriorKeepsThePatchWhenALargerSameColourBlobAppearsNearby) {
  // Frame A: the glove alone. Frame B: the same glove plus a bigger red disc at its centre (on
  // the white cloth, so its ring is white too, and nearer the patches' median). Without the
  // prior the compactness re-choice takes the disc; with it, last frame's red patch stays.
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  const auto pts = layout(1);
  const cv::Mat a = draw_glove(pts, std::vector<bool>(8, true));
  cv::Mat b = a.clone();
  cv::circle(b, {320, 240}, 14, cv::Scalar(paint[0].bgr[0], paint[0].bgr[1], paint[0].bgr[2]), cv::FILLED);
  for (const double weight : {0.0, 2.0}) {
    SCOPED_TRACE("track_weight " + std::to_string(weight));
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.track_weight = weight;
    o.layout_refine = false;  // this test is about the prior alone (the refine: the next test)
    GloveTracker tracker(pal, drawn_library(pal, o), o);
    GloveResult r;
    tracker.process(a, r);
    EXPECT_NEAR(r.blobs[0].centroid.x, pts[0].x, 1.0);
    tracker.process(b, r);
    if (weight > 0) {
      EXPECT_NEAR(r.blobs[0].centroid.x, pts[0].x, 1.0);
      EXPECT_NEAR(r.blobs[0].centroid.y, pts[0].y, 1.0);
    } else {
      EXPECT_NEAR(r.blobs[0].centroid.x, 320, 1.0);  // the control: the bigger, more central disc wins
      EXPECT_NEAR(r.blobs[0].centroid.y, 240, 1.0);
    }
  }
}

namespace {

/// 7 colours on a circle of radius 25 around (320, 200), rolled by `deg`, colour 7 (the
/// "wrist band") 110 px below the circle's centre: a fist's layout.
std::vector<cv::Point2d> fist_layout(double deg) {
  std::vector<cv::Point2d> p;
  for (int i = 0; i < 7; ++i) {
    const double a = (i * 360.0 / 7 + deg) * M_PI / 180;
    p.emplace_back(320 + 25 * std::cos(a), 200 + 25 * std::sin(a));
  }
  p.emplace_back(320, 310);
  return p;
}

/// `entries` library entries of the fist layout rolled by 3 degrees each (point observations).
PoseLibrary fist_library(const Palette& pal, int entries) {
  PoseLibrary lib;
  for (const auto& c : pal.colors) lib.color_names.push_back(c.name);
  PoseIdentifier id;
  for (int k = 0; k < entries; ++k) {
    std::vector<ColorObservation> obs;
    for (const auto& q : fist_layout(3.0 * k)) obs.push_back({q, 300});
    compute_identifier(obs, 50, id);
    const cv::Point2d center(320, 240);
    lib.add(PoseLibraryEntry::from_identifier(id, "fist", {0, 0, 0}, &center));
  }
  return lib;
}

/// A pale room, where the glove's white region is the whole backdrop: the colours `shown` of
/// fist_layout(0) and the `decoys` (colour, place) as 10-px discs (about fist_library's 300 px,
/// so by their areas the hand is the library's size) on white.
cv::Mat fist_on_white(const std::vector<int>& shown, const std::vector<std::pair<int, cv::Point2d>>& decoys) {
  const auto& paint = sim::default_glove_palette();
  const auto pts = fist_layout(0);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(235, 235, 235));
  auto disc = [&](cv::Point2d p, int c) {
    cv::circle(img, p, 10, cv::Scalar(paint[c].bgr[0], paint[c].bgr[1], paint[c].bgr[2]), cv::FILLED);
  };
  for (int c : shown) disc(pts[c], c);
  for (const auto& [c, p] : decoys) disc(p, c);
  return img;
}

/// One frame through a tracker on fist_library(20), without the background model and the
/// layout refine (the detect stage's own choice).
GloveResult track_one(const Palette& pal, const cv::Mat& img, GloveTrackerOptions o) {
  o.background_frames = 0;
  o.layout_refine = false;
  GloveTracker tracker(pal, fist_library(pal, 20), o);
  GloveResult r;
  tracker.process(img, r);
  return r;
}

/// Each colour in `colours` is reported within 1 px of where it was drawn.
void expect_blobs_at(const GloveResult& r, const std::vector<int>& colours, const std::vector<cv::Point2d>& pts) {
  for (int c : colours) {
    ASSERT_GT(r.blobs[c].area, 0) << c;
    EXPECT_LT(cv::norm(r.blobs[c].centroid - pts[c]), 1.0) << c;
  }
}

}  // namespace

TEST(GloveTracker, CompactReachIsTheLibrarysDistanceRatioQuantile) {
  // Oracle: the definition written out on fist_layout's points — per entry the per-axis
  // median (the upper one of 8 values), each colour's distance to it over the median distance;
  // per colour the sorted ratios' element floor(0.9 * 20), at least 2.
  const Palette pal = palette_from_sim_glove();
  const auto reach = compact_reach_for(fist_library(pal, 20), 0.9);
  ASSERT_EQ(reach.size(), 8u);
  std::vector<std::vector<double>> ratios(8);
  for (int k = 0; k < 20; ++k) {
    const auto p = fist_layout(3.0 * k);
    std::vector<double> xs, ys, ds;
    for (const auto& q : p) xs.push_back(q.x), ys.push_back(q.y);
    std::sort(xs.begin(), xs.end()), std::sort(ys.begin(), ys.end());
    const cv::Point2d m(xs[4], ys[4]);
    for (const auto& q : p) ds.push_back(cv::norm(q - m));
    std::sort(ds.begin(), ds.end());
    for (int c = 0; c < 8; ++c) ratios[c].push_back(cv::norm(p[c] - m) / ds[4]);
  }
  for (int c = 0; c < 8; ++c) {
    std::sort(ratios[c].begin(), ratios[c].end());
    EXPECT_NEAR(reach[c], std::max(2.0, ratios[c][18]), 1e-6) << c;
  }
  EXPECT_GT(reach[7], 2.5);                                   // the band lies far out of the cluster ...
  for (int c = 0; c < 7; ++c) EXPECT_EQ(reach[c], 2.0) << c;  // ... the others within 2 median distances
  // Fewer than 20 entries: too few to say, every colour gets 2.
  for (double r : compact_reach_for(fist_library(pal, 19), 0.9)) EXPECT_EQ(r, 2.0);
}

TEST(GloveTracker, CompactReachKeepsAFarWristBandAgainstANearerSmallerDecoy) {
  // The band (colour 7, big) lies 110 px from a tight cluster of the other colours; a smaller
  // disc of its colour lies 50 px from the cluster. Both are ringed by white cloth, so the
  // ring score chooses the band; the compactness re-choice with the fixed reach of 2 median
  // distances flips to the decoy, with the library's reach for colour 7 it keeps the band.
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  const auto pts = fist_layout(0);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::ellipse(img, {320, 250}, {110, 120}, 0, 0, 360, cv::Scalar(235, 235, 235), cv::FILLED);
  auto disc = [&](cv::Point2d p, int r, int c) {
    cv::circle(img, p, r, cv::Scalar(paint[c].bgr[0], paint[c].bgr[1], paint[c].bgr[2]), cv::FILLED);
  };
  for (int c = 0; c < 7; ++c) disc(pts[c], 7, c);
  disc(pts[7], 16, 7);
  disc({375, 200}, 9, 7);
  for (const double q : {0.0, 0.9}) {
    SCOPED_TRACE("compact_reach_quantile " + std::to_string(q));
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.compact_reach_quantile = q;
    // The drawn discs hold half the library's 300 px: by their areas the hand is 0.7 of the
    // library's, and its reach too short for the band. This test is about the reach quantile.
    o.compact_hand_limit = 0;
    o.rerank_drop = -1;  // nor the re-rank's colour drop, whose match lets refine take the band back
    // The band's lead is its size (3.2 x the decoy's pixels); at ring_area_power 0.75 it is 2.4 x,
    // which this distance no longer outweighs: the area counts fully here.
    o.ring_area_power = 1.0;
    GloveTracker tracker(pal, fist_library(pal, 20), o);
    GloveResult r;
    tracker.process(img, r);
    ASSERT_GT(r.blobs[7].area, 0);
    const cv::Point2d want = q > 0 ? pts[7] : cv::Point2d(375, 200);
    EXPECT_NEAR(r.blobs[7].centroid.x, want.x, 1.0);
    EXPECT_NEAR(r.blobs[7].centroid.y, want.y, 1.0);
  }
}

TEST(GloveTracker, CompactMaxDistanceRejectsTheOnlyBlobOfAColourFarFromTheGlove) {
  // The fist of fist_layout with colour 2's patch hidden, and a small disc of colour 2 in a
  // grey hole of the white cloth, about 190 px from the patches' median (almost four Gaussian
  // radii of 50 px) but inside the searched box. Without white around it the glove-region gate
  // drops it; the compact re-choice, where every component competes, takes it as its colour's
  // only component unless compact_max_distance (3 radii) rules it out.
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  const auto pts = fist_layout(0);
  const cv::Point2d decoy(480, 100);
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::ellipse(img, {320, 250}, {230, 230}, 0, 0, 360, cv::Scalar(235, 235, 235), cv::FILLED);
  cv::circle(img, decoy, 20, cv::Scalar(90, 90, 90), cv::FILLED);
  auto disc = [&](cv::Point2d p, int r, int c) {
    cv::circle(img, p, r, cv::Scalar(paint[c].bgr[0], paint[c].bgr[1], paint[c].bgr[2]), cv::FILLED);
  };
  for (int c = 0; c < 7; ++c)
    if (c != 2) disc(pts[c], 7, c);
  disc(pts[7], 16, 7);
  disc(decoy, 6, 2);
  for (const double limit : {0.0, 3.0}) {
    SCOPED_TRACE("compact_max_distance " + std::to_string(limit));
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.compact_max_distance = limit;
    o.compact_support = 0;  // the centre from every first choice, and no drop after the match:
    o.hand_reach = 0;       // this test is about the distance limit alone
    o.rerank_drop = -1;     // (with hand_reach off, refine would take the decoy back by layout)
    GloveTracker tracker(pal, fist_library(pal, 20), o);
    GloveResult r;
    tracker.process(img, r);
    ASSERT_GT(r.blobs[7].area, 0);  // the glove itself is found either way
    if (limit > 0) {
      EXPECT_EQ(r.blobs[2].area, 0);
    } else {
      ASSERT_GT(r.blobs[2].area, 0);
      EXPECT_NEAR(r.blobs[2].centroid.x, decoy.x, 1.0);
      EXPECT_NEAR(r.blobs[2].centroid.y, decoy.y, 1.0);
    }
  }
}

TEST(GloveTracker, ClutterRingRejectsAPieceOfClutterTheGloveHidWhileTheModelLearned) {
  // A disc of colour 2 (the glove hides its own colour-2 patch) half behind the glove's white
  // cloth while the background model learns; then the glove moves 24 px left and uncovers a
  // strip of the disc. Those cells were never learned (white cloth lay there), so the strip is
  // open, touching the glove and inside its searched box: by its white ring alone it is colour
  // 2's patch. Its ring runs on
  // into the learned, masked rest of the disc in its own colour: with clutter_ring it is clutter
  // and colour 2 is missing. The control has the rule off.
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  std::vector<bool> shown(8, true);
  shown[2] = false;
  const cv::Point2d moved(-24, 0);
  const auto pts = transformed(layout(0), 1.0, 0.0, moved);
  const cv::Scalar c2(paint[2].bgr[0], paint[2].bgr[1], paint[2].bgr[2]);
  auto scene = [&](bool glove) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
    cv::circle(img, {470, 240}, 50, c2, cv::FILLED);
    if (!glove) {
      cv::circle(img, {320, 240}, 150, cv::Scalar(235, 235, 235), cv::FILLED);  // the cloth alone, still
      return img;
    }
    cv::circle(img, cv::Point2d(320, 240) + moved, 150, cv::Scalar(235, 235, 235), cv::FILLED);
    for (int c = 0; c < 8; ++c)
      if (shown[c])
        cv::circle(img, pts[c], 11, cv::Scalar(paint[c].bgr[0], paint[c].bgr[1], paint[c].bgr[2]), cv::FILLED);
    return img;
  };
  const cv::Mat learning = scene(false), frame = scene(true);
  for (const double rule : {0.0, 0.2}) {
    SCOPED_TRACE("clutter_ring " + std::to_string(rule));
    GloveTrackerOptions o;
    o.clutter_ring = rule;
    o.background_late_frames = 0;
    o.layout_refine = false;  // the detect stage's choice itself
    GloveTracker tracker(pal, drawn_library(pal, o), o);
    GloveResult r;
    for (int f = 0; f < o.background_frames; ++f) tracker.process(learning, r);
    tracker.process(frame, r);
    for (int c : {0, 1, 3, 4, 5, 6, 7}) {
      ASSERT_GT(r.blobs[c].area, 0) << c;
      EXPECT_LT(cv::norm(r.blobs[c].centroid - pts[c]), 1.0) << c;
    }
    if (rule > 0) {
      EXPECT_EQ(r.blobs[2].area, 0) << r.blobs[2].centroid << " " << r.blobs[2].bbox;
    } else {
      ASSERT_GT(r.blobs[2].area, 0);
      EXPECT_GT(r.blobs[2].centroid.x, 446);  // the uncovered strip, beside the cloth
      EXPECT_LT(r.blobs[2].centroid.x, 470);
    }
  }
}

TEST(GloveTracker, CompactSupportCentresOnTheGloveWhenHalfTheColoursAreClutter) {
  // A white backdrop (the glove region is everything) with the fist of fist_layout showing
  // colours 0, 1, 5 and its wrist band 7, and far to the right four discs of the colours it
  // hides (2, 3, 4, 6), 120 px apart. Half the first choices are clutter, all on one side: the
  // per-axis median puts the cluster's centre on the clutter and every blob stays. With
  // compact_support the centre is the first choice with the most others within a hand's reach
  // (the hand's size from the discs' areas): the glove's, and the four far discs are dropped.
  const Palette pal = palette_from_sim_glove();
  const auto pts = fist_layout(0);
  const std::vector<std::pair<int, cv::Point2d>> decoys = {
      {2, {580, 60}}, {3, {580, 180}}, {4, {580, 300}}, {6, {580, 420}}};
  const cv::Mat img = fist_on_white({0, 1, 5, 7}, decoys);
  for (const double support : {0.0, 1.0}) {
    SCOPED_TRACE("compact_support " + std::to_string(support));
    GloveTrackerOptions o;
    o.compact_support = support;
    o.hand_reach = 0;
    const GloveResult r = track_one(pal, img, o);
    expect_blobs_at(r, {0, 1, 5, 7}, pts);
    for (const auto& [c, p] : decoys) {
      if (support > 0) {
        EXPECT_EQ(r.blobs[c].area, 0) << c;
      } else {
        ASSERT_GT(r.blobs[c].area, 0) << c;
        EXPECT_LT(cv::norm(r.blobs[c].centroid - p), 1.0) << c;
      }
    }
  }
}

TEST(GloveTracker, CompactHandLimitRejectsABlobBeyondTheHandsReachOfTheCentre) {
  // Four patches of the fist's fingertip circle (colours 0, 1, 3, 5) and a disc of colour 2,
  // which the glove hides, 160 px right of the circle. With compact_max_distance off, the
  // compact re-choice's Gaussian only damps the disc, and it stays its colour's only blob.
  // compact_hand_limit bounds it: no patch lies farther than the hand's reach (the library's 70
  // px at the hand's size, 1 by the discs' areas) from the hand's centre, nor the cluster's
  // centre farther than that from the hand's, so 2 x 70 px from the cluster's centre bounds
  // every patch.
  const Palette pal = palette_from_sim_glove();
  const auto pts = fist_layout(0);
  const cv::Point2d decoy(480, 200);
  const cv::Mat img = fist_on_white({0, 1, 3, 5}, {{2, decoy}});
  for (const double limit : {0.0, 2.0}) {
    SCOPED_TRACE("compact_hand_limit " + std::to_string(limit));
    GloveTrackerOptions o;
    o.compact_hand_limit = limit;
    o.compact_max_distance = 0;  // the Gaussian alone: every component in the frame competes
    o.hand_reach = 0;
    const GloveResult r = track_one(pal, img, o);
    expect_blobs_at(r, {0, 1, 3, 5}, pts);
    if (limit > 0) {
      EXPECT_EQ(r.blobs[2].area, 0);
    } else {
      ASSERT_GT(r.blobs[2].area, 0);
      EXPECT_LT(cv::norm(r.blobs[2].centroid - decoy), 1.0);
    }
  }
}

TEST(GloveTracker, HandReachDropsABlobBeyondThePlacedHand) {
  // The fist with colour 2 hidden and a disc of colour 2 in the white cloth 200 px from the
  // patches; the compact re-choice is off, so the detector reports the disc. The matched fist
  // is placed at its own scale: no patch of it lies farther from its centre than the library's
  // reach (70 px here), so with hand_reach the disc is dropped and the rest matched again.
  const Palette pal = palette_from_sim_glove();
  const cv::Point2d decoy(520, 200);
  const cv::Mat img = fist_on_white({0, 1, 3, 4, 5, 6, 7}, {{2, decoy}});
  const PoseLibrary lib = fist_library(pal, 20);
  EXPECT_NEAR(hand_proportions(lib).reach, 70.0, 1e-9);  // the wrist band, (320, 310) from (320, 240)
  for (const double reach : {0.0, 1.5}) {
    SCOPED_TRACE("hand_reach " + std::to_string(reach));
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.compact = false;
    o.hand_reach = reach;
    GloveTracker tracker(pal, lib, o);
    GloveResult r;
    tracker.process(img, r);
    ASSERT_TRUE(r.match.valid());
    EXPECT_EQ(lib.entries[r.match.entry].pose, "fist");
    if (reach > 0) {
      EXPECT_EQ(r.blobs[2].area, 0);
      EXPECT_FALSE(r.identifier.color_present[2]);
    } else {
      ASSERT_GT(r.blobs[2].area, 0);
      EXPECT_LT(cv::norm(r.blobs[2].centroid - decoy), 1.0);
    }
  }
}

TEST(HandProportions, AreTheMedianAreaPerScaleSquaredAndTheFarthestPatch) {
  // Three entries written by hand: the oracle is the definition itself.
  PoseLibrary lib;
  lib.color_names = {"a", "b"};
  auto entry = [](double scale, cv::Point2d a, double area_a, cv::Point2d b, double area_b) {
    PoseLibraryEntry e;
    e.pose = "p";
    e.scale = scale;
    e.center = {100, 100};
    e.centroids = {a, b};
    e.color_present = {1, 1};
    e.areas = {area_a, area_b};
    return e;
  };
  lib.entries = {entry(2.0, {110, 100}, 40, {100, 130}, 400), entry(1.0, {104, 103}, 30, {100, 90}, 0),
                 entry(4.0, {100, 60}, 320, {100, 140}, 800)};
  const HandProportions h = hand_proportions(lib);
  ASSERT_EQ(h.area_per_scale2.size(), 2u);
  EXPECT_DOUBLE_EQ(h.area_per_scale2[0], 20.0);   // median of 40/4, 30/1, 320/16
  EXPECT_DOUBLE_EQ(h.area_per_scale2[1], 100.0);  // upper median of 400/4, 800/16 (an area of 0 is not recorded)
  EXPECT_DOUBLE_EQ(h.reach, 15.0);  // entry 0's b: 30 px at scale 2 (entry 1: 5 and 10, entry 2: 10 and 10)
}

TEST(GloveTracker, SpeckleRatioRejectsAFragmentAmongManyOfItsColour) {
  // The fist of fist_layout with colour 2's patch hidden; where it would be, a grey hole with a
  // 7x7 square of colour 2 (49 px, above min_area) among 3x3 fragments of the same colour, one
  // grey pixel apart (not 4-connected): what sensor noise makes of a dark object of a glove
  // colour. Off, the square is colour 2's blob; with speckle_ratio 0.3 the fragments around it
  // (far more than 0.3 x 49 px within the ring's width) mark it as noise. The same square
  // alone is kept: only a fragment among fragments is dropped. (In a real frame the noise sits on
  // an object whose 1/4-size picture has the colour, so its pixels are looked up; here the cloth
  // mask is off so that they are.)
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  const auto pts = fist_layout(0);
  const cv::Scalar colour2(paint[2].bgr[0], paint[2].bgr[1], paint[2].bgr[2]);
  const cv::Point at(static_cast<int>(pts[2].x), static_cast<int>(pts[2].y));
  for (const bool fragments : {true, false}) {
    cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
    cv::ellipse(img, {320, 250}, {230, 230}, 0, 0, 360, cv::Scalar(235, 235, 235), cv::FILLED);
    cv::rectangle(img, cv::Rect(at.x - 15, at.y - 15, 30, 30), cv::Scalar(90, 90, 90), cv::FILLED);
    for (int c = 0; c < 7; ++c)
      if (c != 2) cv::circle(img, pts[c], 7, cv::Scalar(paint[c].bgr[0], paint[c].bgr[1], paint[c].bgr[2]), cv::FILLED);
    cv::circle(img, pts[7], 16, cv::Scalar(paint[7].bgr[0], paint[7].bgr[1], paint[7].bgr[2]), cv::FILLED);
    const cv::Rect square(at.x - 3, at.y - 3, 7, 7);
    if (fragments)
      for (int y = at.y - 15; y < at.y + 12; y += 4)
        for (int x = at.x - 15; x < at.x + 12; x += 4) {
          const cv::Rect frag(x, y, 3, 3);
          if ((frag & cv::Rect(square.x - 1, square.y - 1, square.width + 2, square.height + 2)).empty())
            cv::rectangle(img, frag, colour2, cv::FILLED);
        }
    cv::rectangle(img, square, colour2, cv::FILLED);
    for (const double ratio : {0.0, 0.3}) {
      SCOPED_TRACE(std::string(fragments ? "among fragments" : "alone") + ", speckle_ratio " + std::to_string(ratio));
      GloveTrackerOptions o;
      o.background_frames = 0;
      o.speckle_ratio = ratio;
      o.glove_mask = false;  // every pixel looked up: the 1/4-size look would average the grid away
      GloveTracker tracker(pal, fist_library(pal, 20), o);
      GloveResult r;
      tracker.process(img, r);
      ASSERT_GT(r.blobs[7].area, 0);  // the glove itself is found either way
      if (fragments && ratio > 0) {
        EXPECT_EQ(r.blobs[2].area, 0);
      } else {
        ASSERT_EQ(r.blobs[2].area, 49);
        EXPECT_NEAR(r.blobs[2].centroid.x, at.x, 1e-9);
        EXPECT_NEAR(r.blobs[2].centroid.y, at.y, 1e-9);
      }
    }
  }
}

TEST(GloveTracker, PatchAreaProportionsChooseTheTurnedEntryOfTheSameLayout) {
  // A turned hand shows some patches smaller than others, which a similarity fit of the
  // centroids cannot see. Two entries of one pose: "facing" (all discs radius 11, the frame's
  // layout) and "turned" (0, 35, 0: four discs radius 7, one of them 3 px off). The frame is
  // drawn with the turned radii at the facing layout, shifted. By layout alone the facing
  // entry wins; with the area term the turned one, and its score is its layout-only score
  // plus w * area_log_stats(...).spread.
  const Palette pal = palette_from_sim_glove();
  const std::vector<bool> all(8, true);
  const std::vector<int> turned_radii = {11, 7, 11, 7, 11, 7, 11, 7};
  GloveTrackerOptions o;
  o.background_frames = 0;
  o.track_weight = 0;
  o.rerank_shape = 0;  // the area term alone (every patch is a disc)
  PoseLibrary lib;
  for (const auto& c : pal.colors) lib.color_names.push_back(c.name);
  for (const bool turned : {false, true}) {
    auto pts = layout(2);
    if (turned) pts[3] += cv::Point2d(3, 0);
    lib.add(drawn_entry(pal, o, draw_glove(pts, all, turned ? turned_radii : std::vector<int>{}), "layout2",
                        turned ? cv::Vec3d(0, 35, 0) : cv::Vec3d(0, 0, 0)));
  }
  const cv::Mat frame = draw_glove(transformed(layout(2), 1.0, 0.0, {-30, 20}), all, turned_radii);
  auto match = [&](const PoseLibrary& l, double w, GloveResult& r) {
    o.rerank_area_spread = w;
    GloveTracker tracker(pal, l, o);
    tracker.process(frame, r);
    EXPECT_TRUE(r.match.valid()) << "w " << w;
    return r.match.valid() ? l.entries[r.match.entry].rotation : cv::Vec3d(-1, -1, -1);
  };
  GloveResult r0, r1, alone;
  EXPECT_EQ(match(lib, 0.0, r0), cv::Vec3d(0, 0, 0));
  EXPECT_EQ(match(lib, 1.0, r1), cv::Vec3d(0, 35, 0));
  const AreaLogStats facing = area_log_stats(lib.entries[0], r1.identifier);
  const AreaLogStats turned = area_log_stats(lib.entries[1], r1.identifier);
  EXPECT_EQ(facing.count, 8);
  EXPECT_GT(facing.spread, 0.1);  // ln(49/121) on half the colours: variance about 0.2
  EXPECT_LT(turned.spread, 0.01);
  PoseLibrary only_turned = lib;
  only_turned.entries.erase(only_turned.entries.begin());
  EXPECT_EQ(match(only_turned, 0.0, alone), cv::Vec3d(0, 35, 0));
  EXPECT_NEAR(r1.match.distance, alone.match.distance + 1.0 * turned.spread, 1e-9);
}

TEST(GloveTracker, LayoutRefineReChoosesThePatchWhereTheMatchedLayoutPutsIt) {
  // One frame: the glove of layout 1 plus a bigger red disc at its centre (white ring, nearer
  // the patches' median), no temporal prior. The selection takes the disc; the matched entry,
  // placed on the image, puts red on the true patch, and the re-chosen blobs match better.
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  const auto pts = layout(1);
  cv::Mat img = draw_glove(pts, std::vector<bool>(8, true));
  cv::circle(img, {320, 240}, 14, cv::Scalar(paint[0].bgr[0], paint[0].bgr[1], paint[0].bgr[2]), cv::FILLED);
  for (const bool refine : {false, true}) {
    SCOPED_TRACE(std::string("layout_refine ") + (refine ? "true" : "false"));
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.track_weight = 0;
    o.layout_refine = refine;
    GloveTracker tracker(pal, drawn_library(pal, o), o);
    GloveResult r;
    tracker.process(img, r);
    ASSERT_TRUE(r.match.valid());
    const cv::Point2d want = refine ? pts[0] : cv::Point2d(320, 240);
    EXPECT_NEAR(r.blobs[0].centroid.x, want.x, 1.0);
    EXPECT_NEAR(r.blobs[0].centroid.y, want.y, 1.0);
    EXPECT_EQ(tracker.layout_refinements(), refine ? 1 : 0);
    if (refine) {
      EXPECT_EQ(tracker.library().entries[r.match.entry].pose, "layout1");
      EXPECT_LT(r.match.distance, 0.05);  // the drawn layout itself: a near-exact fit
    }
  }
}

TEST(GloveTracker, AColourNoLibraryEntryShowsIsIgnored) {
  // The library never shows orange (a patch on the back of the hand); a frame that shows it
  // gets no orange blob unless library_colors_only is off.
  const Palette pal = palette_from_sim_glove();
  std::vector<bool> no_orange(8, true);
  no_orange[6] = false;
  const cv::Mat img = draw_glove(layout(2), std::vector<bool>(8, true));
  for (const bool only : {true, false}) {
    SCOPED_TRACE(std::string("library_colors_only ") + (only ? "true" : "false"));
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.library_colors_only = only;
    GloveTracker tracker(pal, drawn_library(pal, o, no_orange), o);
    GloveResult r;
    tracker.process(img, r);
    ASSERT_TRUE(r.match.valid());
    EXPECT_EQ(tracker.library().entries[r.match.entry].pose, "layout2");
    EXPECT_EQ(r.identifier.color_present[6] != 0, !only);
    EXPECT_EQ(r.identifier.colors_present(), only ? 7 : 8);
  }
}

TEST(GloveMask, WhiteRegionsMatchAThresholdedDownsampledOracle) {
  // Two white cards on grey: two regions at 1/4 resolution, labels looked up at full resolution.
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::rectangle(img, cv::Rect(40, 40, 120, 80), cv::Scalar(230, 235, 240), cv::FILLED);
  cv::rectangle(img, cv::Rect(400, 300, 160, 120), cv::Scalar(200, 200, 200), cv::FILLED);
  cv::rectangle(img, cv::Rect(300, 40, 100, 100), cv::Scalar(40, 40, 220), cv::FILLED);  // saturated red: not white
  GloveMask m;
  m.compute(img);
  EXPECT_EQ(m.regions(), 2);
  const int a = m.label_at(100, 80), b = m.label_at(480, 360);
  EXPECT_GT(a, 0);
  EXPECT_GT(b, 0);
  EXPECT_NE(a, b);
  EXPECT_EQ(m.label_at(350, 90), 0);
  EXPECT_EQ(m.label_at(250, 250), 0);
  EXPECT_EQ(m.area(a), 30 * 20);
  EXPECT_EQ(m.area(b), 40 * 30);
  EXPECT_EQ(m.bbox(a), cv::Rect(40, 40, 120, 80));
  EXPECT_EQ(m.bbox(b), cv::Rect(400, 300, 160, 120));
  EXPECT_TRUE(m.bbox(0).empty());
  EXPECT_THROW(GloveMask(GloveMaskConfig{0}), InputError);
}

TEST(GloveMask, AWhiteBalanceIsAppliedToTheReducedFrameOnly) {
  // A card under a warm light ((max - min) / max = 0.35 > 0.3: not white): with gains that undo
  // the cast the card is one white region again; small() is the reduced frame through the gains
  // (the per-pixel formula), and the caller's frame is left as it was.
  cv::Mat img(480, 640, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::rectangle(img, cv::Rect(40, 40, 120, 80), cv::Scalar(150, 190, 230), cv::FILLED);
  const cv::Mat before = img.clone();
  GloveMask plain;
  plain.compute(img);
  EXPECT_EQ(plain.regions(), 0);
  WhiteBalance wb({1.0, 0.0, 0.9, 20});
  std::vector<cv::Vec3b> card(100, cv::Vec3b(150, 190, 230));
  ASSERT_TRUE(wb.observe(card));
  GloveMask balanced;
  balanced.compute(img, &wb);
  EXPECT_EQ(balanced.regions(), 1);
  EXPECT_EQ(balanced.bbox(balanced.label_at(100, 80)), cv::Rect(40, 40, 120, 80));
  EXPECT_EQ(cv::norm(img, before, cv::NORM_INF), 0.0);
  const cv::Vec3b p = balanced.small().at<cv::Vec3b>(20, 20), q = plain.small().at<cv::Vec3b>(20, 20);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(p[c], cv::saturate_cast<uchar>(q[c] * wb.gains()[c]));
}

TEST(GloveTracker, HysteresisKeepsThePoseUntilAnotherWinsForHoldFrames) {
  const Palette pal = palette_from_sim_glove();
  GloveTrackerOptions o;
  o.background_frames = 0;
  o.hold_frames = 2;
  o.hold_margin = 0.01;
  GloveTracker tracker(pal, drawn_library(pal, o), o);
  GloveResult r;
  const std::vector<bool> all(8, true);
  auto pose = [&](int v) {
    tracker.process(draw_glove(layout(v), all), r);
    EXPECT_TRUE(r.match.valid());
    return r.match.valid() ? tracker.library().entries[r.match.entry].pose : std::string();
  };
  EXPECT_EQ(pose(0), "layout0");
  EXPECT_EQ(pose(0), "layout0");
  EXPECT_EQ(pose(2), "layout0");  // one frame of another pose: held
  EXPECT_EQ(pose(0), "layout0");
  EXPECT_EQ(pose(2), "layout0");
  EXPECT_EQ(pose(2), "layout2");  // the second consecutive win switches
  EXPECT_EQ(pose(2), "layout2");
}

TEST(GloveTracker, NoGloveAndEdgeAreReported) {
  const Palette pal = palette_from_sim_glove();
  GloveTrackerOptions o;
  o.background_frames = 0;
  GloveTracker tracker(pal, drawn_library(pal, o), o);
  GloveResult r;
  tracker.process(cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)), r);
  EXPECT_FALSE(r.visible);
  EXPECT_FALSE(r.match.valid());
  tracker.process(draw_glove(transformed(layout(0), 1.0, 0, {-262, 0}), std::vector<bool>(8, true)), r);
  EXPECT_TRUE(r.at_edge);
}

TEST(GloveTracker, PaletteAndLibraryColoursMustAgree) {
  const Palette pal = palette_from_sim_glove();
  PoseLibrary lib = drawn_library(pal, {});
  lib.color_names[0] = "crimson";
  EXPECT_THROW(GloveTracker(pal, lib, {}), InputError);
}

TEST(GloveTracker, BadConfigFilesAreInputErrors) {
  const auto dir = temp_dir("badcfg");
  Config c;
  c.set_override("library", (dir / "nope.yaml").string());
  EXPECT_THROW(make_glove_tracker(c), InputError);
  std::ofstream(dir / "bad.yaml") << "%YAML:1.0\n---\nformat: handsight-glove-library\ncolors: [a]\n";
  c.set_override("library", (dir / "bad.yaml").string());
  EXPECT_THROW(make_glove_tracker(c), InputError);
  std::ofstream(dir / "badpal.yaml") << "this is : not [ a palette\n";
  c.set_override("library", kDefaultGloveLibrary);
  c.set_override("palette", (dir / "badpal.yaml").string());
  EXPECT_THROW(make_glove_tracker(c), InputError);
  fs::remove_all(dir);
}

TEST(GloveTracker, ConfigKeysAreReadAndOutOfRangeValuesNameTheKey) {
  {
    Config c;
    c.set_override("rerank", "64");
    c.set_override("mask_max_saturation", "0.25");
    c.set_override("compact", "false");
    const GloveTracker t = make_glove_tracker(c);
    EXPECT_EQ(t.options().rerank, 64);
    EXPECT_DOUBLE_EQ(t.options().mask_max_saturation, 0.25);
    EXPECT_FALSE(t.options().compact);
  }
  for (const auto& [key, value] :
       {std::pair{"min_area", "0"}, std::pair{"min_colors", "1"}, std::pair{"background_scale", "9"},
        std::pair{"lut_bits", "5"}, std::pair{"roi_margin", "-3"}, std::pair{"hold_frames", "-1"},
        std::pair{"mask_min_value", "300"}, std::pair{"mask_max_saturation", "1.5"}, std::pair{"rerank_weight", "-1"},
        std::pair{"rerank_missing", "nan"}, std::pair{"select", "biggest"}}) {
    Config c;
    c.set_override(key, value);
    try {
      make_glove_tracker(c);
      ADD_FAILURE() << key << "=" << value << " accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  }
}

TEST(GloveTracker, SimFramesOfACleanStaticPoseLocateTheHand) {
  // The committed sim library (other seeds and subjects) on plain-lit static poses (the
  // backdrop photo is still there): the pose, and the hand centre from the matched entry's
  // similarity fit within 40 px of the truth.
  Config c;
  c.set_override("background_frames", "0");
  GloveTracker tracker = make_glove_tracker(c);
  for (const char* pose : {"point", "open_palm", "fist"}) {
    auto src = open_source(std::string("sim:glove?pose=") + pose + "&frames=4&clutter=0&drift=0&noise=0&seed=7");
    Frame f;
    GloveResult r;
    int n = 0;
    while (src->read(f)) {
      tracker.process(f.color, r);
      ++n;
      ASSERT_TRUE(r.match.valid()) << pose;
      ASSERT_TRUE(r.placement.valid) << pose;
      const cv::Point2d t(f.truth["hand"]["center"][0].get<double>(), f.truth["hand"]["center"][1].get<double>());
      EXPECT_LT(cv::norm(r.placement.center - t), 40.0) << pose << " frame " << f.index;
      EXPECT_EQ(tracker.library().entries[size_t(r.match.entry)].pose, pose) << "frame " << f.index;
    }
    EXPECT_EQ(n, 4);
  }
}

// ----------------------------------------------------------------------------- CLI

namespace {
using handsight::testing::connect_local;
using handsight::testing::free_port;
int run_cli(const std::string& args) { return std::system((std::string(HANDSIGHT_CLI) + " " + args).c_str()); }
}  // namespace

TEST(GloveCli, RunStreamsTextBlocksAndPosesOverTcpAndAcksHaptics) {
  const int port = free_port();
  const auto dir = temp_dir("tcp");
  const std::string cmd =
      // 400 frames: the sim is not paced, and under a loaded machine 120 frames could end before
      // this client had connected and sent its command (seen once in a parallel ctest).
      std::string(HANDSIGHT_CLI) + " run glove --source 'sim:glove?frames=400' --events tcp:" + std::to_string(port) +
      " -q --set haptics=wav:" + (dir / "haptics").string() + " > " + (dir / "log.txt").string() + " 2>&1";
  std::thread runner([&] { std::system(cmd.c_str()); });
  const int s = connect_local(port, 400, 25);
  ASSERT_GE(s, 0) << "could not connect to the glove app on port " << port;
  const std::string command = "{\"haptic\":\"heartbeat\",\"duration\":0.25}\n";
  ASSERT_EQ(::send(s, command.data(), command.size(), 0), static_cast<ssize_t>(command.size()));
  std::string all;
  char buf[65536];
  ssize_t got;
  while ((got = ::recv(s, buf, sizeof buf, 0)) > 0) all.append(buf, static_cast<size_t>(got));
  ::close(s);
  runner.join();
  int text_lines = 0, poses = 0, blocks = 0, acks = 0;
  size_t a = 0;
  while (a < all.size()) {
    size_t b = all.find('\n', a);
    if (b == std::string::npos) b = all.size();
    const std::string line = all.substr(a, b - a);
    a = b + 1;
    if (line.empty()) {
      ++blocks;
    } else if (line[0] == '{') {
      const auto j = nlohmann::json::parse(line);
      if (j.contains("ack")) {
        ++acks;
        EXPECT_TRUE(j["ok"].get<bool>()) << line;
        EXPECT_EQ(j["effect"], "heartbeat");
      } else if (j.value("type", "") == "pose") {
        ++poses;
        EXPECT_TRUE(j.contains("label") && j.contains("image") && j["data"].contains("rotation"));
      }
    } else {
      int i = -1, k = -1;
      double ang = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "%d %d %lf", &i, &k, &ang), 3) << line;
      EXPECT_LT(i, k);
      ++text_lines;
    }
  }
  EXPECT_EQ(acks, 1);
  EXPECT_GT(poses, 0);
  EXPECT_GT(text_lines, poses);
  EXPECT_GT(blocks, 0);
  EXPECT_TRUE(fs::exists(dir / "haptics" / "haptics.jsonl"));
  fs::remove_all(dir);
}

TEST(GloveCli, LibraryAddMergeShow) {
  const auto dir = temp_dir("cli");
  const std::string a = (dir / "a.yaml").string(), b = (dir / "b.json").string(), c = (dir / "c.yaml").string();
  ASSERT_EQ(run_cli("glove library add --pose fist --rotation 0,0,0 --frames 1 --library " + a + " > /dev/null 2>&1"),
            0);
  ASSERT_EQ(run_cli("glove library add --pose point --rotation 0,35,0 --frames 1 --library " + b + " > /dev/null 2>&1"),
            0);
  ASSERT_EQ(run_cli("glove library merge " + a + " " + b + " --out " + c + " > /dev/null 2>&1"), 0);
  const PoseLibrary lib = PoseLibrary::load(c);
  ASSERT_EQ(lib.entries.size(), 2u);
  EXPECT_EQ(lib.entries[0].pose, "fist");
  EXPECT_EQ(lib.entries[1].rotation[1], 35);
  EXPECT_EQ(run_cli("glove library show " + c + " > /dev/null 2>&1"), 0);
  EXPECT_NE(run_cli("glove library show " + (dir / "missing.yaml").string() + " > /dev/null 2>&1"), 0);
  EXPECT_NE(run_cli("glove library add --pose fist --rotation 1,2 --library " + a + " > /dev/null 2>&1"), 0);
  fs::remove_all(dir);
}

TEST(GloveCli, CalibratePaletteFromASamplesFile) {
  // Two images of a red and a blue patch under two lights; the samples file lists boxes of
  // both, a comment, and one box on white cloth (dropped). The palette accepts both lights'
  // pixels of each colour and neither colour's pixels as the other.
  const auto dir = temp_dir("samples");
  const cv::Scalar red_a(40, 30, 215), red_b(30, 40, 200), blue_a(210, 90, 20), blue_b(220, 110, 35);
  for (const auto& [name, red, blue] : {std::tuple{"a.png", red_a, blue_a}, std::tuple{"b.png", red_b, blue_b}}) {
    cv::Mat img(60, 120, CV_8UC3, cv::Scalar(235, 235, 235));
    cv::rectangle(img, cv::Rect(10, 10, 30, 30), red, cv::FILLED);
    cv::rectangle(img, cv::Rect(70, 10, 30, 30), blue, cv::FILLED);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), img));
  }
  {
    std::ofstream s(dir / "boxes.tsv");
    s << "# image name box\n"
      << "a.png red 15,15,20,20\n"
      << "b.png\tred\t15,15,20,20\n"
      << "a.png red 100,45,10,10   # white cloth: no coloured pixel, skipped\n"
      << "a.png blue 75,15,20,20\n"
      << "b.png blue 75,15,20,20\n";
  }
  const std::string pal = (dir / "pal.yaml").string();
  ASSERT_EQ(run_cli("calibrate palette --samples " + (dir / "boxes.tsv").string() + " --palette " + pal +
                    " > /dev/null 2>&1"),
            0);
  const Palette p = Palette::load(pal);
  ASSERT_EQ(p.colors.size(), 2u);
  EXPECT_EQ(p.colors[0].name, "red");
  EXPECT_EQ(p.colors[1].name, "blue");
  for (const auto& [c, want] : {std::pair{red_a, 1}, std::pair{red_b, 1}, std::pair{blue_a, 2}, std::pair{blue_b, 2}})
    EXPECT_EQ(classify_direct(p, uint8_t(c[0]), uint8_t(c[1]), uint8_t(c[2])), want) << c;
  EXPECT_EQ(classify_direct(p, 235, 235, 235), 0);
  // Bad files: a malformed line names the file and line; a missing image; both modes at once.
  {
    std::ofstream s(dir / "bad.tsv");
    s << "a.png red 15,15,20,20\n"
      << "a.png red\n";
  }
  const std::string err = (dir / "err.txt").string();
  EXPECT_NE(run_cli("calibrate palette --samples " + (dir / "bad.tsv").string() + " --palette " + pal + " > " + err +
                    " 2>&1"),
            0);
  std::ifstream e(err);
  const std::string text((std::istreambuf_iterator<char>(e)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("bad.tsv' line 2"), std::string::npos) << text;
  {
    std::ofstream s(dir / "missing.tsv");
    s << "nope.png red 1,1,2,2\n";
  }
  EXPECT_NE(run_cli("calibrate palette --samples " + (dir / "missing.tsv").string() + " --palette " + pal +
                    " > /dev/null 2>&1"),
            0);
  EXPECT_NE(run_cli("calibrate palette --samples " + (dir / "boxes.tsv").string() + " --image a.png --palette " + pal +
                    " > /dev/null 2>&1"),
            0);
  EXPECT_EQ(Palette::load(pal).colors.size(), 2u);  // the failed runs left the palette as it was
  fs::remove_all(dir);
}

namespace {

/// A grey textured backdrop (never glove-coloured, never white cloth) with a red clutter disc,
/// seen through a 640x480 window at horizontal offset `pan` of a wider canvas.
cv::Mat panned_backdrop(int pan, bool glove, const std::vector<cv::Point2d>& pts, const std::vector<bool>& shown) {
  static const cv::Mat canvas = [] {
    cv::Mat c(480, 700, CV_8UC3);
    cv::RNG rng(7);
    cv::Mat grey(480, 700, CV_8U);
    rng.fill(grey, cv::RNG::UNIFORM, 30, 100);
    cv::GaussianBlur(grey, grey, cv::Size(0, 0), 2.0);
    cv::cvtColor(grey, c, cv::COLOR_GRAY2BGR);
    const auto& paint = sim::default_glove_palette();
    // Touches the glove's cloth (radius 150 around (320, 240)) once the window has panned by 12.
    cv::circle(c, {320 + 150 + 16 + 12, 240}, 16, cv::Scalar(paint[0].bgr[0], paint[0].bgr[1], paint[0].bgr[2]),
               cv::FILLED);
    return c;
  }();
  cv::Mat img = canvas(cv::Rect(pan, 0, 640, 480)).clone();
  if (!glove) return img;
  cv::circle(img, {320, 240}, 150, cv::Scalar(235, 235, 235), cv::FILLED);
  const auto& pal = sim::default_glove_palette();
  for (size_t i = 0; i < pts.size(); ++i)
    if (shown[i]) cv::circle(img, pts[i], 11, cv::Scalar(pal[i].bgr[0], pal[i].bgr[1], pal[i].bgr[2]), cv::FILLED);
  return img;
}

}  // namespace

TEST(GloveTracker, BackgroundPanKeepsLearnedClutterMaskedWhenTheBackdropShifts) {
  // The background is learned with a red clutter disc on the backdrop; then the camera pans by
  // 12 px and the glove appears with its red patch hidden, the disc now touching its cloth.
  // Following the pan, the disc stays masked (red missing); with the mask left where it was
  // learned, the disc is taken for the hidden patch.
  const Palette pal = palette_from_sim_glove();
  const auto pts = layout(1);
  std::vector<bool> shown(8, true);
  shown[0] = false;
  for (const bool pan : {false, true}) {
    SCOPED_TRACE(pan ? "background_pan on" : "background_pan off");
    GloveTrackerOptions o;
    o.background_pan = pan;
    GloveTracker tracker(pal, drawn_library(pal, o), o);
    GloveResult r;
    for (int i = 0; i < o.background_frames; ++i) tracker.process(panned_backdrop(0, false, pts, shown), r);
    for (int p = 1; p <= 12; ++p) tracker.process(panned_backdrop(p, false, pts, shown), r);
    for (int i = 0; i < 3; ++i) tracker.process(panned_backdrop(12, true, pts, shown), r);
    ASSERT_TRUE(r.visible);
    EXPECT_NEAR(r.blobs[1].centroid.x, pts[1].x, 1.5);  // the glove itself is found either way
    if (pan)
      EXPECT_EQ(r.blobs[0].area, 0) << "the clutter disc at " << r.blobs[0].centroid;
    else
      EXPECT_GT(r.blobs[0].area, 0) << "control: without following the pan the disc is the red patch";
  }
}

TEST(GloveApp, PicturesAreDrawnOnlyWhenAskedAndOutsideTheTimedProcess) {
  // handsight run without --video asks for no picture: the app's process() draws nothing and
  // App::annotate is not called; with pictures on it is, after process() returned.
  for (const bool pictures : {false, true}) {
    SCOPED_TRACE(pictures ? "pictures" : "no pictures");
    auto src = open_source("sim:glove?frames=3&seed=1");
    AppContext ctx;
    const auto app = glove_app_spec().create(ctx);
    SinkSet sinks;
    PipelineOptions opt;
    opt.progress = false;
    opt.pictures = pictures;
    int annotated = 0, frames = 0;
    opt.on_output = [&](const Frame&, const AppOutput& out) { ++frames, annotated += !out.annotated.empty(); };
    const PipelineStats st = run_pipeline(*src, *app, sinks, opt);
    EXPECT_TRUE(st.error.empty()) << st.error;
    EXPECT_EQ(frames, 3);
    EXPECT_EQ(annotated, pictures ? 3 : 0);
    // The app itself (what the pipeline times) never draws.
    Frame f;
    auto again = open_source("sim:glove?frames=1&seed=1");
    ASSERT_TRUE(again->read(f));
    AppOutput out;
    app->process(f, out);
    EXPECT_TRUE(out.annotated.empty());
  }
}

TEST(GloveCli, EvalRefusesAMisspeltKeyAndPassesTheStreamsOwn) {
  // A misspelt tracker key is an error, as in `run`; drift and clutter choose the stream.
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("hs_glove_eval_keys_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string out = dir + "/out.txt", js = dir + "/e.json";
  EXPECT_NE(run_cli("eval glove -q --frames 2 --set min_colour=3 > " + out + " 2>&1"), 0);
  std::ifstream f(out);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("unknown option 'min_colour'"), std::string::npos) << text;
  ASSERT_EQ(run_cli("eval glove -q --frames 2 --set drift=2 --set clutter=0 --json " + js + " > /dev/null 2>&1"), 0);
  std::ifstream j(js);
  const std::string json((std::istreambuf_iterator<char>(j)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("drift=2&clutter=0"), std::string::npos) << json.substr(0, 400);
  // drift=2 streams are broken down by the light (the exposure starts at the camera's own).
  EXPECT_NE(json.find("\"top1_by_light\""), std::string::npos) << json.substr(0, 400);
  EXPECT_NE(json.find("\"ev 0\""), std::string::npos) << json.substr(0, 400);
  std::filesystem::remove_all(dir);
}

TEST(GloveMatcher, RerankDropForgivesOneClutterBlobAsTheScoreWrittenDirectlySays) {
  // Entry A is the fist; the query is A with colour 3 replaced by a clutter blob far off. Entry
  // B ("near") is the query's own layout, jittered: it explains the clutter blob but fits every
  // patch a little worse. Oracle: the re-rank score written directly,
  //   angle distance D* (the index's leave-one-out) + rerank_weight * residual,
  // where with rerank_drop the residual may be min over c of the residual without c + drop.
  // A jitter is chosen for which the formula puts B first without the drop and A with it; the
  // matcher must agree both ways.
  const Palette pal = palette_from_sim_glove();
  GloveTrackerOptions base;
  base.background_frames = 0;
  base.rerank_area_spread = 0;  // equal areas anyway; keep the formula to the two terms
  auto identifier_of = [](const std::vector<cv::Point2d>& pts) {
    std::vector<ColorObservation> obs;
    for (const auto& p : pts) obs.push_back({p, 300});
    PoseIdentifier id;
    compute_identifier(obs, 50, id);
    return id;
  };
  const auto a_pts = fist_layout(0);
  auto q_pts = a_pts;
  q_pts[3] += cv::Point2d(130, -95);
  const PoseIdentifier q = identifier_of(q_pts);
  auto score = [&](const PoseLibraryEntry& e, double angle, double drop) {
    double res = layout_residual(e, q).residual;
    if (drop >= 0)
      for (int c = 0; c < q.num_colors; ++c) res = std::min(res, layout_residual(e, q, c).residual + drop);
    return base.rerank_angle_weight * angle + base.rerank_weight * res;
  };
  const cv::Point2d center(320, 240);
  bool found = false;
  for (int seed = 1; seed <= 40 && !found; ++seed)
    for (const double jitter : {4.0, 6.0, 8.0, 10.0, 12.0, 16.0}) {
      std::mt19937 rng(static_cast<unsigned>(seed));
      std::normal_distribution<double> noise(0, jitter);
      auto b_pts = q_pts;
      for (auto& p : b_pts) p += cv::Point2d(noise(rng), noise(rng));
      PoseLibrary lib;
      for (const auto& c : pal.colors) lib.color_names.push_back(c.name);
      lib.add(PoseLibraryEntry::from_identifier(identifier_of(a_pts), "fist", {0, 0, 0}, &center));
      lib.add(PoseLibraryEntry::from_identifier(identifier_of(b_pts), "near", {0, 0, 0}, &center));
      PoseIndex index;
      index.build(lib);
      std::vector<PoseMatch> d;
      index.match_k_leave_one_out(q, 2, base.outlier_penalty, d);
      double angle[2];
      for (const auto& m : d) angle[m.entry] = m.distance;
      const bool b_without = score(lib.entries[1], angle[1], -1) < score(lib.entries[0], angle[0], -1);
      const bool a_with = score(lib.entries[0], angle[0], 0.1) < score(lib.entries[1], angle[1], 0.1);
      if (!b_without || !a_with) continue;
      found = true;
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " jitter " << jitter);
      for (const double drop : {-1.0, 0.1}) {
        GloveTrackerOptions o = base;
        o.rerank_drop = drop;
        GloveTracker tracker(pal, lib, o);
        GloveResult r;
        tracker.match_identifier(q, r);
        ASSERT_TRUE(r.match.valid());
        EXPECT_EQ(tracker.library().entries[r.match.entry].pose, drop < 0 ? "near" : "fist") << drop;
        EXPECT_NEAR(r.match.distance, score(lib.entries[r.match.entry], angle[r.match.entry], drop), 1e-4);
      }
      break;
    }
  ASSERT_TRUE(found) << "no jitter made the drop decide; the case needs another clutter offset";
}

TEST(GloveTracker, ALargeClutterObjectTouchingTheClothDoesNotOutweighARingedPatch) {
  // The glove (layout 1) and a red box of 100 x 60 px reaching 15 px into the glove's white
  // cloth from the right: a quarter of its ring is white, against all of the red patch's. By
  // area x (0.02 + ring)^2 the box (what of it lies in the glove's search box) outweighs the
  // patch's 380 px; with the area to the power 0.75 the ring decides. (Compact re-choice, layout refine and the reach
  // rule are off: this is the ring score alone.)
  const Palette pal = palette_from_sim_glove();
  const auto& paint = sim::default_glove_palette();
  const auto pts = layout(1);
  cv::Mat img = draw_glove(pts, std::vector<bool>(8, true));
  cv::Point2d c{0, 0};
  for (const auto& p : pts) c += p;
  c *= 1.0 / pts.size();
  const cv::Rect box(static_cast<int>(c.x) + 150 - 15, static_cast<int>(c.y) - 30, 100, 60);
  cv::rectangle(img, box, cv::Scalar(paint[0].bgr[0], paint[0].bgr[1], paint[0].bgr[2]), cv::FILLED);
  ASSERT_GT(cv::norm(pts[0] - cv::Point2d(box.x, c.y)), 20.0);  // the patch is clear of the box
  for (const double power : {1.0, 0.75}) {
    SCOPED_TRACE(power);
    GloveTrackerOptions o;
    o.background_frames = 0;
    o.compact = false;
    o.layout_refine = false;
    o.hand_reach = 0;
    o.ring_area_power = power;
    GloveTracker tracker(pal, drawn_library(pal, o), o);
    GloveResult r;
    tracker.process(img, r);
    ASSERT_GT(r.blobs[0].area, 0);
    if (power == 1.0) {
      EXPECT_GT(cv::norm(r.blobs[0].centroid - pts[0]), 20.0);  // the box (the part in the glove's box)
    } else {
      EXPECT_NEAR(r.blobs[0].centroid.x, pts[0].x, 1.0);  // the patch
      EXPECT_NEAR(r.blobs[0].centroid.y, pts[0].y, 1.0);
    }
  }
}
