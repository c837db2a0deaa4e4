// Palette and colour LUT: the LUT against an independent HSV oracle (OpenCV's float cvtColor),
// hue wrap at 0/360, calibration from a box, YAML round trip and bad palette files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/segment/palette.hpp"

namespace fs = std::filesystem;
using namespace handsight;

namespace {

Palette test_palette() {
  Palette p;
  p.hue_sigmas = 2.5;
  // Means/stds are deliberately not round: with round numbers (e.g. 185 +- 2.5*4) many 8-bit
  // colours lie exactly on a boundary (hue = 60*k/c is rational), where float (OpenCV) and double
  // arithmetic may legitimately disagree.
  p.colors = {{"red", 358.37, 6.11, 0.3517, 1.0, 0.2013, 1.0},  // straddles the 0/360 wrap
              {"yellow", 55.29, 5.07, 0.3011, 1.0, 0.2507, 1.0},
              {"green", 125.13, 8.03, 0.3021, 1.0, 0.1511, 1.0},
              {"cyan", 185.41, 4.09, 0.3031, 0.9013, 0.2017, 0.9513},
              {"blue", 232.17, 7.13, 0.2533, 1.0, 0.1519, 1.0},
              {"magenta", 300.23, 6.07, 0.3041, 1.0, 0.2023, 1.0},
              {"orange", 24.31, 5.03, 0.4027, 1.0, 0.3011, 1.0}};  // overlaps red and yellow: nearest wins
  return p;
}

// Oracle: OpenCV converts the pixel (float BGR in [0,1] -> H degrees, S, V in [0,1]); the palette
// rule is written out again here.
uint8_t oracle(const Palette& p, const cv::Vec3f& hsv) {
  const double h = hsv[0], s = hsv[1], v = hsv[2];
  int best = -1;
  double best_score = 1e9;
  for (size_t i = 0; i < p.colors.size(); ++i) {
    const auto& c = p.colors[i];
    if (s < c.sat_min - 1e-9 || s > c.sat_max + 1e-9 || v < c.val_min - 1e-9 || v > c.val_max + 1e-9) continue;
    double d = std::fabs(h - c.hue_mean);
    d = std::min(d, 360.0 - d);
    if (d > p.hue_sigmas * c.hue_std) continue;
    if (d / c.hue_std < best_score) best = int(i), best_score = d / c.hue_std;
  }
  return uint8_t(best + 1);
}

// 100k random pixels, biased so that many land near colour boundaries (saturated, mid value).
cv::Mat random_pixels(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> u(0, 255);
  cv::Mat m(1, n, CV_8UC3);
  for (int i = 0; i < n; ++i) m.at<cv::Vec3b>(0, i) = cv::Vec3b(uint8_t(u(rng)), uint8_t(u(rng)), uint8_t(u(rng)));
  return m;
}

size_t count_mismatches(const ColorLut& lut, const Palette& p, const cv::Mat& px, size_t* matched = nullptr) {
  cv::Mat f, hsv;
  px.convertTo(f, CV_32FC3, 1.0 / 255);
  cv::cvtColor(f, hsv, cv::COLOR_BGR2HSV);
  size_t bad = 0, hit = 0;
  for (int i = 0; i < px.cols; ++i) {
    const cv::Vec3b c = px.at<cv::Vec3b>(0, i);
    const uint8_t want = oracle(p, hsv.at<cv::Vec3f>(0, i));
    if (lut.classify(c[0], c[1], c[2]) != want) ++bad;
    if (want) ++hit;
  }
  if (matched) *matched = hit;
  return bad;
}

}  // namespace

TEST(ColorLut, FullResolutionEqualsDirectHsvOn100kRandomPixels) {
  const Palette p = test_palette();
  const ColorLut lut(p, 8);
  EXPECT_EQ(lut.size_bytes(), size_t(1) << 24);
  size_t matched = 0;
  EXPECT_EQ(count_mismatches(lut, p, random_pixels(100000, 7), &matched), 0u);
  EXPECT_GT(matched, 5000u);  // the test covers many glove-coloured pixels, not only "none"
}

TEST(ColorLut, QuantisedTablesAreNearExact) {
  const Palette p = test_palette();
  const cv::Mat px = random_pixels(100000, 11);
  const ColorLut lut7(p, 7), lut6(p, 6);
  EXPECT_EQ(lut7.size_bytes(), size_t(1) << 21);
  EXPECT_EQ(lut6.size_bytes(), size_t(1) << 18);
  // Measured: 7 bits ~1% and 6 bits ~2% of random pixels change class (all near boundaries).
  EXPECT_LT(count_mismatches(lut7, p, px), 2000u);
  EXPECT_LT(count_mismatches(lut6, p, px), 4000u);
}

TEST(ColorLut, HueWrapsAtZero) {
  Palette p;
  p.colors = {{"red", 358.0, 4.0, 0.3, 1.0, 0.2, 1.0}};
  const ColorLut lut(p);
  // hue 0 (pure red) and hue ~5.6 are within 2.5 * 4 = 10 degrees of 358 across the wrap.
  EXPECT_EQ(lut.classify(0, 0, 255), 1);
  EXPECT_EQ(lut.classify(0, 24, 255), 1);     // h = 60*24/255 = 5.6
  EXPECT_EQ(lut.classify(20, 0, 255), 1);     // h = 360 - 4.7
  EXPECT_EQ(lut.classify(0, 40, 255), 0);     // h = 9.4 + 2 = 11.4 > 10
  EXPECT_EQ(lut.classify(255, 255, 255), 0);  // white: no saturation
  EXPECT_EQ(lut.classify(0, 0, 30), 0);       // too dark (v = 0.12)
}

TEST(ColorLut, ClassifyImageMatchesPerPixel) {
  const Palette p = test_palette();
  const ColorLut lut(p);
  cv::Mat img(37, 53, CV_8UC3);
  cv::randu(img, 0, 256);
  cv::Mat cls;
  lut.classify_image(img, cls);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b c = img.at<cv::Vec3b>(y, x);
      ASSERT_EQ(cls.at<uint8_t>(y, x), classify_direct(p, c[0], c[1], c[2]));
    }
}

TEST(Palette, FromRegionMeasuresThePatch) {
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(255, 255, 255));
  // Box covers a magenta-ish patch (hue 300) half on white cloth: white pixels are ignored.
  cv::rectangle(img, cv::Rect(20, 20, 30, 40), cv::Scalar(220, 40, 220), cv::FILLED);
  const PaletteColor c = Palette::from_region(img, cv::Rect(10, 10, 40, 40), "magenta");
  EXPECT_EQ(c.name, "magenta");
  EXPECT_NEAR(c.hue_mean, 300.0, 0.01);
  EXPECT_NEAR(c.hue_std, 1.5, 1e-9);  // one colour: the floor
  EXPECT_LE(c.sat_min, (220.0 - 40) / 220);
  // Red straddling the wrap: the circular mean is ~0, not ~180.
  cv::Mat red(10, 20, CV_8UC3);
  red(cv::Rect(0, 0, 10, 10)).setTo(cv::Scalar(0, 20, 255));   // h = 4.7
  red(cv::Rect(10, 0, 10, 10)).setTo(cv::Scalar(20, 0, 255));  // h = 355.3
  const PaletteColor r = Palette::from_region(red, cv::Rect(0, 0, 20, 10), "red");
  EXPECT_LT(std::min(r.hue_mean, 360 - r.hue_mean), 0.01);
  EXPECT_NEAR(r.hue_std, 60.0 * 20 / 255, 1e-6);
}

TEST(Palette, FromRegionsPoolsBoxesAndIgnoresAStrayBox) {
  // Ten boxes of one colour under ten lights (hue 200..218 deg, S 0.8, V 0.4..0.85), and one
  // stray box that landed on a green patch (hue 120): the window covers the ten, not the stray.
  std::vector<std::pair<cv::Mat, cv::Rect>> boxes;
  std::vector<double> hues, sats, vals;
  for (int k = 0; k < 10; ++k) {
    cv::Mat hsv(6, 6, CV_32FC3, cv::Scalar(200 + 2 * k, 0.8, 0.4 + 0.05 * k)), bgr32, bgr;
    cv::cvtColor(hsv, bgr32, cv::COLOR_HSV2BGR);
    bgr32.convertTo(bgr, CV_8UC3, 255.0);
    boxes.emplace_back(bgr, cv::Rect(0, 0, 6, 6));
    const cv::Vec3b px = bgr.at<cv::Vec3b>(0, 0);
    double h, s, v;
    bgr_to_hsv(px[0], px[1], px[2], h, s, v);  // the oracle: the 8-bit pixels' own HSV
    hues.push_back(h), sats.push_back(s), vals.push_back(v);
  }
  cv::Mat green(6, 6, CV_8UC3, cv::Scalar(30, 200, 40));
  boxes.emplace_back(green, cv::Rect(0, 0, 3, 3));  // 9 of 369 pixels
  const PaletteColor c = Palette::from_regions(boxes, "blue", 3.0);
  const double lo = *std::min_element(hues.begin(), hues.end()), hi = *std::max_element(hues.begin(), hues.end());
  // Window = [lo - 2, hi + 2] (0.5 / 99.5 percentiles of 360 pixels at 10 hues are the extremes).
  EXPECT_NEAR(c.hue_mean, (lo + hi) / 2, 1e-6);
  EXPECT_NEAR(3.0 * c.hue_std, (hi - lo) / 2 + 2.0, 1e-6);
  EXPECT_NEAR(c.sat_min, *std::min_element(sats.begin(), sats.end()) - 0.05, 1e-9);
  EXPECT_NEAR(c.val_min, 0.8 * *std::min_element(vals.begin(), vals.end()), 1e-9);
  Palette p;
  p.hue_sigmas = 3.0;
  p.colors = {c};
  EXPECT_EQ(classify_direct(p, 30, 200, 40), 0) << "the stray green box widened the window";
  for (const auto& [img, box] : boxes)
    if (img.data != green.data) {
      const cv::Vec3b px = img.at<cv::Vec3b>(0, 0);
      EXPECT_EQ(classify_direct(p, px[0], px[1], px[2]), 1);
    }
  EXPECT_THROW(Palette::from_regions({{green, cv::Rect(4, 4, 4, 4)}}, "x", 3.0), InputError);  // leaves the image
  cv::Mat white(4, 4, CV_8UC3, cv::Scalar(250, 250, 250));
  EXPECT_THROW(Palette::from_regions({{white, cv::Rect(0, 0, 4, 4)}}, "x", 3.0), InputError);  // no coloured pixel
}

TEST(Palette, FromRegionRejectsBadBoxes) {
  cv::Mat img(100, 100, CV_8UC3, cv::Scalar(250, 250, 250));
  EXPECT_THROW(Palette::from_region(img, cv::Rect(90, 90, 20, 20), "x"), InputError);
  EXPECT_THROW(Palette::from_region(img, cv::Rect(-1, 0, 10, 10), "x"), InputError);
  EXPECT_THROW(Palette::from_region(img, cv::Rect(0, 0, 0, 10), "x"), InputError);
  try {
    Palette::from_region(img, cv::Rect(0, 0, 10, 10), "x");
    FAIL() << "white box accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no saturated pixel"), std::string::npos) << e.what();
  }
}

class PaletteFiles : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("handsight_palette_test_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
  static std::string error_of(const std::string& path) {
    try {
      Palette::load(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(PaletteFiles, RoundTrip) {
  Palette p = test_palette();
  p.hue_sigmas = 3.0;
  const std::string path = (dir / "p.yaml").string();
  p.save(path);
  const Palette q = Palette::load(path);
  ASSERT_EQ(q.colors.size(), p.colors.size());
  EXPECT_EQ(q.hue_sigmas, 3.0);
  for (size_t i = 0; i < p.colors.size(); ++i) {
    EXPECT_EQ(q.colors[i].name, p.colors[i].name);
    EXPECT_DOUBLE_EQ(q.colors[i].hue_mean, p.colors[i].hue_mean);
    EXPECT_DOUBLE_EQ(q.colors[i].hue_std, p.colors[i].hue_std);
    EXPECT_DOUBLE_EQ(q.colors[i].sat_min, p.colors[i].sat_min);
    EXPECT_DOUBLE_EQ(q.colors[i].val_max, p.colors[i].val_max);
  }
  // add_or_replace keeps the index of an existing name.
  Palette r = q;
  PaletteColor g = r.colors[2];
  g.hue_mean = 130;
  EXPECT_EQ(r.add_or_replace(g), 2);
  EXPECT_EQ(r.colors.size(), q.colors.size());
  EXPECT_EQ(r.add_or_replace(PaletteColor{"white-ish", 10, 3, 0.1, 1, 0.1, 1}), int(q.colors.size()));
}

TEST_F(PaletteFiles, BadFilesGiveClearErrors) {
  EXPECT_NE(error_of((dir / "missing.yaml").string()).find("does not exist"), std::string::npos);
  const std::string malformed = write("bad.yaml", "%YAML:1.0\ncolors: [ {name: red, hue_mean: 3\n");
  EXPECT_NE(error_of(malformed).find("bad.yaml"), std::string::npos);
  const std::string hue = write("hue.yaml", "%YAML:1.0\ncolors:\n  - {name: red, hue_mean: 400, hue_std: 5}\n");
  EXPECT_NE(error_of(hue).find("hue_mean must be in [0, 360)"), std::string::npos) << error_of(hue);
  const std::string nolist = write("nolist.yaml", "%YAML:1.0\nhue_sigmas: 2\n");
  EXPECT_NE(error_of(nolist).find("no 'colors' list"), std::string::npos);
  const std::string sat =
      write("sat.yaml", "%YAML:1.0\ncolors:\n  - {name: red, hue_mean: 4, sat_min: 0.9, sat_max: 0.5}\n");
  EXPECT_NE(error_of(sat).find("sat_min/sat_max"), std::string::npos) << error_of(sat);
  const std::string dup =
      write("dup.yaml", "%YAML:1.0\ncolors:\n  - {name: red, hue_mean: 4}\n  - {name: red, hue_mean: 8}\n");
  EXPECT_NE(error_of(dup).find("name used twice"), std::string::npos);
  const std::string text = write("text.yaml", "%YAML:1.0\ncolors:\n  - {name: red, hue_mean: reddish}\n");
  EXPECT_NE(error_of(text).find("must be a number"), std::string::npos) << error_of(text);
}

TEST(Palette, MergeWidensTheHueArcAcrossTheWrap) {
  Palette p;
  p.hue_sigmas = 2;
  p.add_or_merge(PaletteColor{"red", 356, 2, 0.4, 1, 0.3, 1});              // accepts [352, 360)
  const int i = p.add_or_merge(PaletteColor{"red", 4, 1, 0.3, 1, 0.5, 1});  // accepts [2, 6]
  ASSERT_EQ(i, 0);
  ASSERT_EQ(p.colors.size(), 1u);
  // Union arc [352, 6]: centre 359, half-width 7 = 2 * 3.5.
  EXPECT_NEAR(p.colors[0].hue_mean, 359, 1e-9);
  EXPECT_NEAR(p.colors[0].hue_std, 3.5, 1e-9);
  EXPECT_DOUBLE_EQ(p.colors[0].sat_min, 0.3);
  EXPECT_DOUBLE_EQ(p.colors[0].val_min, 0.3);
  // A contained interval changes nothing.
  p.add_or_merge(PaletteColor{"red", 0, 1, 0.5, 1, 0.5, 1});
  EXPECT_NEAR(p.colors[0].hue_mean, 359, 1e-9);
  EXPECT_NEAR(p.colors[0].hue_std, 3.5, 1e-9);
}
