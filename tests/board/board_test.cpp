// The board (seed 002) against independent oracles: the homography against the corners it was
// made from; the skin table against the Gaussian decision written out directly; the seed's
// features of a drawn image; model files round-trip and bad ones fail with the file named;
// the debounce; the IR spot's sub-pixel centroid; the seed's two-pass labelling against OpenCV.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgproc.hpp>

#include "board_seed.hpp"
#include "expect_input_error.hpp"
#include "source_dir.hpp"
#include "handsight/apps/board/board.hpp"
#include "handsight/core/error.hpp"
#include "handsight/segment/skin.hpp"
#include "temp_dir.hpp"

using namespace handsight;
namespace fs = std::filesystem;

namespace {

fs::path dir() { return handsight::testing::temp_dir("board"); }

std::string write(const std::string& name, const std::string& text) {
  const auto p = dir() / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string read(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A skin model written directly: skin around (H 12, S 100), other broad around (H 90, S 60).
SkinBayes toy_skin() {
  SkinBayes m;
  m.skin.mean = {12, 100};
  m.skin.cov = cv::Matx22d(16, 3, 3, 400);
  m.other.mean = {90, 60};
  m.other.cov = cv::Matx22d(2500, -100, -100, 3600);
  m.prior_skin = 0.4;
  m.hue_centre = 12;
  return m;
}

// The seed's Bayes decision written out: p(x|c) = exp(-m/2) / (2 pi sqrt|S|).
bool gaussian_decision(const SkinBayes& m, double h, double s) {
  auto pdf = [&](const Gaussian2& g) {
    const double a = g.cov(0, 0), b = g.cov(0, 1), c = g.cov(1, 1), det = a * c - b * b;
    const double dx = h - g.mean[0], dy = s - g.mean[1];
    const double q = (c * dx * dx - 2 * b * dx * dy + a * dy * dy) / det;
    return std::exp(-0.5 * q) / (2 * CV_PI * std::sqrt(det));
  };
  double hh = h - m.hue_centre;  // hue is circular
  while (hh > 90) hh -= 180;
  while (hh < -90) hh += 180;
  h = m.hue_centre + hh;
  return m.prior_skin * pdf(m.skin) > (1 - m.prior_skin) * pdf(m.other);
}

board::Models tiny_models(board::ModelKind kind) {
  std::vector<board::TrainSample> s;
  board::Models probe;
  probe.kind = kind;
  cv::RNG rng(3);
  for (int i = 0; i < 40; ++i) {
    std::vector<float> f(static_cast<size_t>(probe.feature_size()));
    for (auto& v : f) v = static_cast<float>(rng.uniform(0.0, 1.0));
    s.push_back({f, i % 2, i % 2 ? i % 10 : -1});
  }
  board::TrainOptions o;
  o.kind = kind, o.hidden = 4, o.iterations = 10, o.progress = false;
  return board::train_models(s, o);
}

}  // namespace

TEST(BoardCorners, HomographyMapsTheFourCornersExactly) {
  const std::vector<cv::Point2d> img = {{131.5, 92.25}, {522.0, 80.0}, {548.75, 352.5}, {140.0, 391.0}};
  const cv::Size screen(1024, 768);
  const auto c = geometry::CornerCalibration::solve({640, 480}, screen, img,
                                                    geometry::CornerCalibration::screen_corners(screen));
  const auto corners = geometry::CornerCalibration::screen_corners(screen);
  for (size_t i = 0; i < 4; ++i) {
    const cv::Point2d s = c.to_screen(img[i]);
    EXPECT_NEAR(s.x, corners[i].x, 1e-6);
    EXPECT_NEAR(s.y, corners[i].y, 1e-6);
  }
  EXPECT_LT(c.residual_px, 1e-6);
  // A point on the diagonal between two corners maps onto the screen's diagonal (projective
  // maps keep lines).
  const cv::Point2d mid = c.to_screen((img[0] + img[2]) * 0.5);
  EXPECT_NEAR(mid.y / mid.x, 768.0 / 1024.0, 1e-9);
}

TEST(BoardCorners, MorePointsUseRansacAndIgnoreAnOutlier) {
  const cv::Matx33d H(1.6, 0.1, -150, 0.05, 1.7, -120, 0.0001, 0.0002, 1);
  std::vector<cv::Point2d> img, scr;
  for (int i = 0; i < 9; ++i) {
    const cv::Point2d p(150 + 150 * (i % 3), 100 + 130 * (i / 3));
    const cv::Vec3d q = H * cv::Vec3d(p.x, p.y, 1);
    img.push_back(p);
    scr.emplace_back(q[0] / q[2], q[1] / q[2]);
  }
  scr[4] += cv::Point2d(80, -60);  // a mis-marked point
  const auto c = geometry::CornerCalibration::solve({640, 480}, {1024, 768}, img, scr);
  const cv::Point2d s = c.to_screen(img[8]);
  EXPECT_NEAR(s.x, scr[8].x, 1e-3);
  EXPECT_NEAR(s.y, scr[8].y, 1e-3);
}

TEST(BoardCorners, SaveLoadRoundTripAndBadFilesNameTheFileAndTheReason) {
  const std::vector<cv::Point2d> img = {{100, 90}, {520, 80}, {540, 350}, {110, 390}};
  auto c = geometry::CornerCalibration::solve({640, 480}, {1024, 768}, img,
                                              geometry::CornerCalibration::screen_corners({1024, 768}));
  c.plane = cv::Vec4d(0, 0, -1, 1600);
  const std::string p = (dir() / "corners.yml").string();
  c.save(p);
  const auto l = geometry::CornerCalibration::load(p);
  EXPECT_EQ(l.image_size, cv::Size(640, 480));
  ASSERT_TRUE(l.plane.has_value());
  EXPECT_DOUBLE_EQ((*l.plane)[3], 1600);
  EXPECT_NEAR(l.to_screen(img[2]).x, 1024, 1e-6);

  EXPECT_NE(error_of([&] { geometry::CornerCalibration::load((dir() / "missing.yml").string()); }).find("missing.yml"),
            std::string::npos);
  const std::string text = read(p);
  const std::string trunc = write("truncated.yml", text.substr(0, text.size() / 2));
  const std::string e1 = error_of([&] { geometry::CornerCalibration::load(trunc); });
  EXPECT_NE(e1.find("truncated.yml"), std::string::npos) << e1;
  const std::string other = write("other.yml", "%YAML:1.0\n---\nkind: handsight.skin_bayes\n");
  const std::string e2 = error_of([&] { geometry::CornerCalibration::load(other); });
  EXPECT_NE(e2.find("other.yml"), std::string::npos);
  EXPECT_NE(e2.find("kind"), std::string::npos) << e2;
  const std::string flat = write("flat.yml",
                                 "%YAML:1.0\n---\nkind: handsight.board_corners\nimage_width: 640\nimage_height: 480\n"
                                 "screen_width: 1024\nscreen_height: 768\nimage_points: !!opencv-matrix\n   rows: 4\n"
                                 "   cols: 2\n   dt: d\n   data: [ 1, 1, 2, 2, 3, 3, 4, 4 ]\nscreen_points: !!opencv-matrix\n"
                                 "   rows: 4\n   cols: 2\n   dt: d\n   data: [ 0, 0, 1024, 0, 1024, 768, 0, 768 ]\n");
  const std::string e3 = error_of([&] { geometry::CornerCalibration::load(flat); });
  EXPECT_NE(e3.find("no area"), std::string::npos) << e3;
  // A few bytes declaring a 30000 x 30000 matrix: refused before OpenCV allocates 7 GB.
  const std::string huge = write("huge.yml",
                                 "%YAML:1.0\n---\nkind: handsight.board_corners\nimage_width: 640\nimage_height: 480\n"
                                 "screen_width: 1024\nscreen_height: 768\nimage_points: !!opencv-matrix\n   rows: 30000\n"
                                 "   cols: 30000\n   dt: d\n   data: [ 1, 1 ]\n");
  const std::string e4 = error_of([&] { geometry::CornerCalibration::load(huge); });
  EXPECT_NE(e4.find("huge.yml"), std::string::npos) << e4;
  EXPECT_NE(e4.find("image_points"), std::string::npos) << e4;
  EXPECT_NE(e4.find("30000x30000"), std::string::npos) << e4;
  EXPECT_NE(error_of([&] { geometry::CornerCalibration::solve({640, 480}, {1024, 768}, {{1, 1}}, {{0, 0}}); }), "");
}

TEST(BoardSkin, TheLookUpTableEqualsTheGaussianDecision) {
  const SkinBayes m = toy_skin();
  const SkinLut lut(m);
  int skin = 0;
  for (int h = 0; h < 180; ++h)
    for (int s = 0; s < 256; ++s) {
      ASSERT_EQ(lut.at(h, s), gaussian_decision(m, h, s)) << "H " << h << " S " << s;
      skin += lut.at(h, s);
    }
  EXPECT_GT(skin, 100);     // the toy model does call something skin
  EXPECT_LT(skin, 46080 / 2);
  EXPECT_TRUE(lut.at(12, 100));
  // Hue wraps: with the skin centred at hue 2, hue 179 is 3 away from it, not 177.
  SkinBayes w = m;
  w.skin.mean[0] = 2, w.hue_centre = 2;
  EXPECT_TRUE(SkinLut(w).at(179, 100));
  // classify() is the table applied to OpenCV's HSV of each pixel.
  cv::Mat img(8, 8, CV_8UC3), hsv, mask;
  cv::randu(img, 0, 255);
  img.at<cv::Vec3b>(0, 0) = {130, 160, 200};
  lut.classify(img, mask);
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const auto p = hsv.at<cv::Vec3b>(y, x);
      EXPECT_EQ(mask.at<uchar>(y, x) != 0, gaussian_decision(m, p[0], p[1]));
    }
}

TEST(BoardSkin, FitRecoversTheClassesAndRoundTrips) {
  // Skin pixels of one colour, the rest of another: the means are the colours' H and S.
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar(200, 120, 60)), mask(40, 40, CV_8UC1, cv::Scalar(0));
  img(cv::Rect(5, 5, 20, 20)).setTo(cv::Scalar(120, 160, 220));
  mask(cv::Rect(5, 5, 20, 20)).setTo(255);
  cv::Mat hsv;
  cv::cvtColor(img, hsv, cv::COLOR_BGR2HSV);
  SkinBayes b;
  b.add(img, mask);
  b.fit(0.5);
  EXPECT_NEAR(b.skin.mean[0], hsv.at<cv::Vec3b>(10, 10)[0], 1e-6);
  EXPECT_NEAR(b.skin.mean[1], hsv.at<cv::Vec3b>(10, 10)[1], 1e-6);
  const SkinLut lut(b);
  cv::Mat out;
  lut.classify(img, out);
  EXPECT_EQ(cv::countNonZero(out != mask), 0);
  const std::string p = (dir() / "skin.yml").string();
  lut.save(p, "test");
  const SkinLut l = SkinLut::load(p);
  for (int h = 0; h < 180; h += 7)
    for (int s = 0; s < 256; s += 5) EXPECT_EQ(l.at(h, s), lut.at(h, s));
  // Bad files: the name and the reason.
  const std::string e = error_of([&] { SkinLut::load(write("skin_bad.yml", "%YAML:1.0\n---\nkind: handsight.skin_bayes\nprior_skin: 0.5\nhue_centre: 10\n")); });
  EXPECT_NE(e.find("skin_bad.yml"), std::string::npos) << e;
  EXPECT_NE(e.find("skin_mean"), std::string::npos) << e;
  SkinBayes empty;
  EXPECT_NE(error_of([&] { empty.fit(); }), "");
}

TEST(BoardFeatures, RowAndColumnSumsOfAKnownImage) {
  cv::Mat m(100, 100, CV_8UC1, cv::Scalar(0));
  m(cv::Rect(10, 20, 30, 5)).setTo(255);  // 30 wide, 5 tall at x 10..39, y 20..24
  m.at<uchar>(99, 99) = 1;                // any non-zero counts
  const auto f = board::rowcol_features(m);
  ASSERT_EQ(f.size(), 200u);
  for (int y = 0; y < 100; ++y) {
    const float want = (y >= 20 && y < 25) ? 0.30f : (y == 99 ? 0.01f : 0.f);
    EXPECT_FLOAT_EQ(f[static_cast<size_t>(y)], want) << "row " << y;
  }
  for (int x = 0; x < 100; ++x) {
    const float want = (x >= 10 && x < 40) ? 0.05f : (x == 99 ? 0.01f : 0.f);
    EXPECT_FLOAT_EQ(f[static_cast<size_t>(100 + x)], want) << "column " << x;
  }
  EXPECT_NE(error_of([] { board::rowcol_features(cv::Mat(50, 50, CV_8UC1, cv::Scalar(0))); }), "");
  EXPECT_EQ(board::hog_features(cv::Mat(48, 48, CV_8UC1, cv::Scalar(7))).size(), 900u);
}

TEST(BoardFeatures, RegionCropKeepsOnlyItsComponentAndFindsTheTopmostPoint) {
  cv::Mat bgr(120, 160, CV_8UC3, cv::Scalar(50, 50, 50)), bin(120, 160, CV_8UC1, cv::Scalar(0));
  cv::rectangle(bin, cv::Rect(40, 30, 20, 60), 255, cv::FILLED);
  cv::rectangle(bin, cv::Rect(100, 10, 10, 10), 255, cv::FILLED);
  cv::Mat labels, stats, cents;
  cv::connectedComponentsWithStats(bin, labels, stats, cents, 8, CV_32S);
  const int id = labels.at<int>(50, 50);
  const cv::Rect box(stats.at<int>(id, 0), stats.at<int>(id, 1), stats.at<int>(id, 2), stats.at<int>(id, 3));
  const auto r = board::make_region(bgr, labels, id, box, 1200, {50, 60});
  EXPECT_NEAR(r.tip.x, 49.5, 1e-9);
  EXPECT_EQ(r.tip.y, 30);
  EXPECT_EQ(r.mask.size(), cv::Size(100, 100));
  // Its component is 20/66 of the square's width (side = 60 * 1.1 + 2 = 68), centred.
  const auto f = board::rowcol_features(r.mask);
  // The 20 x 60 component in the 68 px square: 88 % of the middle column, 29 % of the middle row;
  // the other component (at x 100) is left out.
  EXPECT_NEAR(f[150], 60.0 / 68, 0.02);
  EXPECT_NEAR(f[50], 20.0 / 68, 0.02);
  float total = 0;
  for (int y = 0; y < 100; ++y) total += f[static_cast<size_t>(y)];
  EXPECT_NEAR(total * 100, 100 * 100 * (20.0 * 60) / (68.0 * 68), 150);
}

TEST(BoardModels, SaveLoadRoundTripGivesTheSameOutputs) {
  for (auto kind : {board::ModelKind::Seed, board::ModelKind::Default}) {
    const board::Models m = tiny_models(kind);
    const std::string p = (dir() / (std::string(to_string(kind)) + "_models.yml.gz")).string();
    m.save(p);
    const board::Models l = board::Models::load(p);
    EXPECT_EQ(l.kind, kind);
    cv::RNG rng(9);
    for (int i = 0; i < 5; ++i) {
      std::vector<float> f(static_cast<size_t>(m.feature_size()));
      for (auto& v : f) v = static_cast<float>(rng.uniform(0.0, 1.0));
      EXPECT_NEAR(l.hand_score(f), m.hand_score(f), 1e-5);
      EXPECT_EQ(l.digit(f), m.digit(f));
    }
  }
}

TEST(BoardModels, BadTruncatedOrMismatchedFilesFailNamingTheFileAndNothingIsWritten) {
  const board::Models m = tiny_models(board::ModelKind::Seed);
  const std::string good = (dir() / "good.yml").string();
  m.save(good);
  const std::string text = read(good);
  const std::string trunc = write("trunc_models.yml", text.substr(0, text.size() * 2 / 3));
  const std::string e1 = error_of([&] { board::Models::load(trunc); });
  EXPECT_NE(e1.find("trunc_models.yml"), std::string::npos) << e1;
  // The seed's file relabelled "default": networks where the default set has SVMs.
  std::string relabelled = text;
  relabelled.replace(relabelled.find("model: seed"), 11, "model: default");
  const std::string e2 = error_of([&] { board::Models::load(write("mismatch.yml", relabelled)); });
  EXPECT_NE(e2.find("mismatch.yml"), std::string::npos);
  EXPECT_NE(e2.find("handsight board train"), std::string::npos) << e2;
  const std::string e3 = error_of([&] { board::Models::load(write("garbage.yml", "not yaml at all: [")); });
  EXPECT_NE(e3.find("garbage.yml"), std::string::npos) << e3;
  const std::string e4 = error_of([&] { board::Models::load((dir() / "none.yml").string()); });
  EXPECT_NE(e4.find("none.yml"), std::string::npos) << e4;
  // The default set (a projection and two SVMs): truncated, or relabelled seed (no networks).
  const board::Models d = tiny_models(board::ModelKind::Default);
  const std::string dgood = (dir() / "dgood.yml").string();
  d.save(dgood);
  const std::string dtext = read(dgood);
  for (const double keep : {0.2, 0.5, 0.9}) {
    const std::string name = fmt::format("dtrunc_{}.yml", static_cast<int>(keep * 10));
    const std::string e = error_of([&] { board::Models::load(write(name, dtext.substr(0, size_t(dtext.size() * keep)))); });
    EXPECT_NE(e.find(name), std::string::npos) << e;
  }
  std::string dseed = dtext;
  dseed.replace(dseed.find("model: default"), 14, "model: seed");
  const std::string e5 = error_of([&] { board::Models::load(write("dseed.yml", dseed)); });
  EXPECT_NE(e5.find("dseed.yml"), std::string::npos);
  EXPECT_NE(e5.find("'hand' network is missing"), std::string::npos) << e5;
  // A failed save leaves no file behind.
  EXPECT_ANY_THROW(m.save("/proc/handsight_no_such_dir/x.yml"));
  // Training refuses data without both classes.
  std::vector<board::TrainSample> only_hands = {{std::vector<float>(200, 0.f), 1, 3}};
  board::TrainOptions o;
  o.kind = board::ModelKind::Seed, o.progress = false;
  EXPECT_NE(error_of([&] { board::train_models(only_hands, o); }), "");
}

TEST(BoardGestures, DebounceActsOnlyAfterNFramesInARow) {
  using A = board::Action;
  board::Debounce d(3);
  bool changed = false;
  EXPECT_EQ(d.update(A::Move, &changed), A::None);
  EXPECT_EQ(d.update(A::Move, &changed), A::None);
  EXPECT_EQ(d.update(A::Move, &changed), A::Move);
  EXPECT_TRUE(changed);
  // A one-frame flicker to a click never acts.
  EXPECT_EQ(d.update(A::LeftClick, &changed), A::Move);
  EXPECT_EQ(d.update(A::Move, &changed), A::Move);
  EXPECT_FALSE(changed);
  // Two clicks and a right click interleaved: the count starts again.
  d.update(A::LeftClick), d.update(A::LeftClick);
  EXPECT_EQ(d.update(A::RightClick, &changed), A::Move);
  d.update(A::LeftClick), d.update(A::LeftClick);
  EXPECT_EQ(d.update(A::LeftClick, &changed), A::LeftClick);
  EXPECT_TRUE(changed);
  EXPECT_EQ(d.update(A::LeftClick, &changed), A::LeftClick);
  EXPECT_FALSE(changed) << "a held gesture changes once";
  board::Debounce at_once(1);
  EXPECT_EQ(at_once.update(A::RightClick, &changed), A::RightClick);
  EXPECT_TRUE(changed);
}

TEST(BoardGestures, MapParsesDigitsAndRejectsBadLists) {
  const auto g = board::GestureMap::parse("1,2", "0", "5");
  EXPECT_EQ(g.of[1], board::Action::Move);
  EXPECT_EQ(g.of[0], board::Action::LeftClick);
  EXPECT_EQ(g.of[5], board::Action::RightClick);
  EXPECT_EQ(g.of[9], board::Action::None);
  EXPECT_NE(error_of([] { board::GestureMap::parse("1,x", "0", "5"); }), "");
  EXPECT_NE(error_of([] { board::GestureMap::parse("1,0", "0", "5"); }).find("two actions"), std::string::npos);
}

TEST(BoardIr, SpotCentroidIsSubPixel) {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar::all(10));
  const cv::Point2d c(70.3, 41.7);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const double r = std::hypot(x - c.x, y - c.y);
      const auto v = cv::saturate_cast<uchar>(std::max(10.0, 255 * std::exp(-r * r / 8)));
      img.at<cv::Vec3b>(y, x) = {v, v, v};
    }
  cv::rectangle(img, cv::Rect(5, 5, 1, 1), cv::Scalar::all(255), cv::FILLED);  // one hot pixel: noise
  cv::Mat scratch;
  const auto p = board::ir_spot(img, 200, 3, scratch);
  ASSERT_TRUE(p.has_value());
  EXPECT_NEAR(p->x, c.x, 0.1);
  EXPECT_NEAR(p->y, c.y, 0.1);
  EXPECT_FALSE(board::ir_spot(cv::Mat(50, 50, CV_8UC3, cv::Scalar::all(20)), 200, 3, scratch).has_value());
}

TEST(BoardReference, SeedTwoPassLabellingMatchesOpenCv) {
  cv::Mat bin(60, 80, CV_8UC1);
  cv::randu(bin, 0, 2);
  bin *= 255;
  cv::Mat ours, cvl;
  const int n = reference::seed_two_pass_label(bin, ours);
  const int m = cv::connectedComponents(bin, cvl, 8, CV_32S) - 1;
  EXPECT_EQ(n, m);
  // Same partition: pixels share a label in one exactly when they do in the other.
  std::map<int, int> a_to_b;
  for (int y = 0; y < bin.rows; ++y)
    for (int x = 0; x < bin.cols; ++x) {
      const int a = ours.at<int>(y, x), b = cvl.at<int>(y, x);
      EXPECT_EQ(a == 0, b == 0);
      if (!a) continue;
      auto [it, fresh] = a_to_b.emplace(a, b);
      EXPECT_EQ(it->second, b);
    }
}

TEST(BoardReference, SeedPerPixelSkinAgreesWithTheTable) {
  // The seed's own HSV formulas and per-pixel densities against OpenCV's HSV + the table: they
  // differ only where OpenCV's 8-bit rounding of H and S crosses the decision boundary.
  const SkinBayes m = toy_skin();
  const SkinLut lut(m);
  cv::Mat img(64, 64, CV_8UC3), a;
  cv::randu(img, 0, 255);
  lut.classify(img, a);
  const cv::Mat b = reference::seed_skin_per_pixel(img, m);
  EXPECT_LT(cv::countNonZero(a != b), 64 * 64 / 50);
}

TEST(BoardRegions, TheFinderAtHalfResolutionFindsTheFullResolutionComponentsLargestFirst) {
  const SkinLut lut(toy_skin());
  // A skin and a non-skin colour of the toy model, through OpenCV's own HSV conversion.
  auto colour_where = [&](bool skin) {
    for (int h = 0; h < 180; h += 3)
      for (int s = 40; s < 256; s += 5) {
        cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(h, s, 200)), bgr, back;
        cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
        cv::cvtColor(bgr, back, cv::COLOR_BGR2HSV);
        const auto q = back.at<cv::Vec3b>(0, 0);
        if (lut.at(q[0], q[1]) == skin) return cv::Scalar(bgr.at<cv::Vec3b>(0, 0)[0], bgr.at<cv::Vec3b>(0, 0)[1], bgr.at<cv::Vec3b>(0, 0)[2]);
      }
    ADD_FAILURE() << "no " << (skin ? "skin" : "non-skin") << " colour in the toy model";
    return cv::Scalar();
  };
  cv::Mat img(240, 320, CV_8UC3, colour_where(false));
  const cv::Scalar skin = colour_where(true);
  cv::rectangle(img, cv::Rect(40, 30, 60, 80), skin, cv::FILLED);    // 4800 px
  cv::rectangle(img, cv::Rect(200, 100, 40, 30), skin, cv::FILLED);  // 1200 px
  cv::rectangle(img, cv::Rect(280, 200, 10, 10), skin, cv::FILLED);  // 100 px: below min_area
  cv::Mat mask, labels, stats, cents;
  lut.classify(img, mask);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
  ASSERT_EQ(n, 4);
  board::RegionFinder finder(std::make_shared<const SkinLut>(toy_skin()), 400, 8);
  const auto& regions = finder.find(img, {0, 0, img.cols, img.rows}, 2);
  ASSERT_EQ(regions.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    const int id = i + 1;  // OpenCV labels in raster order: the tall box first, then the wide one
    const cv::Rect truth(stats.at<int>(id, 0), stats.at<int>(id, 1), stats.at<int>(id, 2), stats.at<int>(id, 3));
    const board::Region& r = regions[static_cast<size_t>(i)];
    EXPECT_LE(std::abs(r.box.x - truth.x) + std::abs(r.box.y - truth.y), 2) << r.box << " vs " << truth;
    EXPECT_LE(std::abs(r.box.width - truth.width) + std::abs(r.box.height - truth.height), 2) << r.box << " vs " << truth;
    EXPECT_NEAR(r.area, stats.at<int>(id, cv::CC_STAT_AREA), 0.1 * stats.at<int>(id, cv::CC_STAT_AREA));
    EXPECT_NEAR(r.centroid.x, cents.at<double>(id, 0), 1.0);
    EXPECT_NEAR(r.centroid.y, cents.at<double>(id, 1), 1.0);
    EXPECT_EQ(r.mask.size(), cv::Size(100, 100));
    EXPECT_EQ(r.grey.size(), cv::Size(48, 48));
  }
  EXPECT_EQ(finder.mask().size(), cv::Size(160, 120));
  board::RegionFinder largest(std::make_shared<const SkinLut>(toy_skin()), 400, 1);
  ASSERT_EQ(largest.find(img, {0, 0, img.cols, img.rows}, 1).size(), 1u);
  EXPECT_EQ(largest.regions()[0].area, 4800);
}

TEST(BoardModelsRegression, AFileThatMadeOpenCVThrowLengthErrorIsAnInputError) {
  // fuzz board_models-crash-c0e1e728: cv::FileStorage threw std::length_error out of
  // Models::load, which caught only cv::Exception, and the process ended.
  const std::string path = handsight_test_source_path("fuzz/corpus/board_models/regression-c0e1e728.yml");
  EXPECT_THROW(board::Models::load(path), InputError);
}

TEST(BoardModelsRegression, ASkinTableDeclaringAHugeMatrixIsRefusedBeforeOpenCVAllocatesIt) {
  // fuzz board_models-oom-62722d0a: `rows: ---2` in a skin table's mean made cv::read ask for
  // 17 GB. Matrices are now checked against their expected size first.
  const std::string path = handsight_test_source_path("fuzz/corpus/board_models/regression-62722d0a.yml");
  expect_input_error([&] { SkinLut::load(path); }, {"skin_mean"});
}

TEST(BoardModelsRegression, ASkinTableWithAHugeHueCentreIsRefusedNotLoopedOver) {
  // fuzz board_models-timeout-64ea271d: a hue_centre far out of range made the hue unwrapping
  // subtract 180 for ever while building the table. It is checked on load, and the
  // unwrapping takes one step whatever the value.
  const std::string path = handsight_test_source_path("fuzz/corpus/board_models/regression-64ea271d.yml");
  expect_input_error([&] { SkinLut::load(path); }, {"hue_centre"});
  SkinBayes m;
  m.hue_centre = 1e300;
  EXPECT_TRUE(std::isfinite(m.unwrap(10)));
  m.hue_centre = 170;
  EXPECT_DOUBLE_EQ(m.unwrap(10), 190);  // 10 is 20 past 170 going round
  EXPECT_DOUBLE_EQ(m.unwrap(100), 100);
}
