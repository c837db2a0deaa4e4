// The one-pass run labeller against cv::connectedComponentsWithStats (4-connectivity, the seed's
// top + left neighbours) and cv::moments (each component's covariance), and the per-colour
// largest blob on drawn frames.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include <opencv2/imgproc.hpp>

#include "handsight/blobs/color_blobs.hpp"
#include "handsight/core/error.hpp"

using namespace handsight;

namespace {

Palette four_colors() {
  Palette p;
  p.colors = {{"red", 0, 5, 0.3, 1, 0.2, 1},
              {"green", 120, 5, 0.3, 1, 0.2, 1},
              {"blue", 240, 5, 0.3, 1, 0.2, 1},
              {"yellow", 60, 5, 0.3, 1, 0.2, 1}};
  return p;
}

// Random class image: smooth noise cut into `classes` levels (blob-like regions with holes and
// spirals) or, with smooth = false, independent pixels (many tiny components).
cv::Mat random_classes(cv::Size size, int classes, bool smooth, uint64_t seed) {
  cv::RNG rng(seed);
  cv::Mat noise(size, CV_32F);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  if (smooth) cv::GaussianBlur(noise, noise, cv::Size(0, 0), 3.0);
  cv::normalize(noise, noise, 0, 1, cv::NORM_MINMAX);
  cv::Mat cls(size, CV_8U);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      const int level = std::min(int(noise.at<float>(y, x) * (2 * classes)), 2 * classes - 1);
      cls.at<uint8_t>(y, x) = uint8_t(level % 2 == 1 ? (level / 2) + 1 : 0);  // every other band is background
    }
  return cls;
}

void expect_equals_opencv(const cv::Mat& cls, int classes) {
  const ColorLut lut(four_colors());
  ColorBlobExtractor ex(lut);
  std::vector<ColorBlob> comps;
  cv::Mat labels;
  ex.label_all(cls, comps, &labels);
  size_t total_cv = 0;
  for (int c = 1; c <= classes; ++c) {
    cv::Mat cv_labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(cls == c, cv_labels, stats, centroids, 4, CV_32S);
    total_cv += size_t(n - 1);
    // Labels equal up to renumbering: a bijection between our ids and OpenCV's on class c.
    std::map<int, int> ours_to_cv, cv_to_ours;
    for (int y = 0; y < cls.rows; ++y)
      for (int x = 0; x < cls.cols; ++x) {
        if (cls.at<uint8_t>(y, x) != c) continue;
        const int a = labels.at<int>(y, x), b = cv_labels.at<int>(y, x);
        ASSERT_GT(a, 0);
        auto [i1, new1] = ours_to_cv.emplace(a, b);
        auto [i2, new2] = cv_to_ours.emplace(b, a);
        ASSERT_EQ(i1->second, b) << "pixel " << x << "," << y;
        ASSERT_EQ(i2->second, a) << "pixel " << x << "," << y;
      }
    ASSERT_EQ(ours_to_cv.size(), size_t(n - 1));
    for (const auto& [a, b] : ours_to_cv) {
      const ColorBlob& blob = comps[size_t(a - 1)];
      EXPECT_EQ(blob.color, c - 1);
      EXPECT_EQ(blob.area, stats.at<int>(b, cv::CC_STAT_AREA));
      EXPECT_EQ(blob.bbox, cv::Rect(stats.at<int>(b, cv::CC_STAT_LEFT), stats.at<int>(b, cv::CC_STAT_TOP),
                                    stats.at<int>(b, cv::CC_STAT_WIDTH), stats.at<int>(b, cv::CC_STAT_HEIGHT)));
      EXPECT_NEAR(blob.centroid.x, centroids.at<double>(b, 0), 1e-9);
      EXPECT_NEAR(blob.centroid.y, centroids.at<double>(b, 1), 1e-9);
      // The shape: OpenCV's central moments of the component's pixels over its area.
      const cv::Moments m = cv::moments(cv_labels(blob.bbox) == b, true);
      const cv::Vec3d cov(m.mu20 / m.m00, m.mu11 / m.m00, m.mu02 / m.m00);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(blob.covariance[k], cov[k], 1e-6 * (1 + std::abs(cov[k])));
    }
  }
  EXPECT_EQ(comps.size(), total_cv);
  for (int y = 0; y < cls.rows; ++y) {
    for (int x = 0; x < cls.cols; ++x) {
      if (cls.at<uint8_t>(y, x) == 0) {
        ASSERT_EQ(labels.at<int>(y, x), 0);
      }
    }
  }
}

}  // namespace

TEST(RunLabeller, EqualsConnectedComponentsWithStatsOnSmoothRandomMasks) {
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    expect_equals_opencv(random_classes({160 + int(seed) * 7, 120}, 1, true, seed), 1);
    expect_equals_opencv(random_classes({97, 131}, 3, true, seed + 100), 3);
  }
}

TEST(RunLabeller, EqualsConnectedComponentsWithStatsOnPixelNoise) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    expect_equals_opencv(random_classes({64, 48}, 1, false, seed), 1);
    expect_equals_opencv(random_classes({80, 33}, 4, false, seed + 50), 4);
  }
}

TEST(RunLabeller, DiagonalPixelsAreSeparateComponents) {
  // 4-connectivity (seed §3.3.1 checks the top and left pixel only): a diagonal is not connected.
  cv::Mat cls = cv::Mat::zeros(4, 4, CV_8U);
  for (int i = 0; i < 4; ++i) cls.at<uint8_t>(i, i) = 1;
  const ColorLut lut(four_colors());
  ColorBlobExtractor ex(lut);
  std::vector<ColorBlob> comps;
  ex.label_all(cls, comps);
  EXPECT_EQ(comps.size(), 4u);
  // A U shape merges two provisional labels into one component (the seed's third case).
  cv::Mat u = cv::Mat::zeros(5, 5, CV_8U);
  u(cv::Rect(0, 0, 1, 5)).setTo(2);
  u(cv::Rect(4, 0, 1, 5)).setTo(2);
  u(cv::Rect(0, 4, 5, 1)).setTo(2);
  ex.label_all(u, comps);
  ASSERT_EQ(comps.size(), 1u);
  EXPECT_EQ(comps[0].area, 13);
  EXPECT_EQ(comps[0].color, 1);
  EXPECT_NEAR(comps[0].centroid.x, 2.0, 1e-12);
}

TEST(ColorBlobs, LargestPerColourOnADrawnGlove) {
  const Palette p = four_colors();
  const ColorLut lut(p);
  cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::ellipse(frame, {160, 120}, {90, 70}, 0, 0, 360, cv::Scalar(245, 245, 245), cv::FILLED);  // white glove
  cv::circle(frame, {120, 100}, 12, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_8);            // red
  cv::circle(frame, {200, 90}, 9, cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_8);              // green
  cv::circle(frame, {300, 20}, 3, cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_8);              // small green clutter
  cv::rectangle(frame, cv::Rect(150, 150, 20, 10), cv::Scalar(255, 0, 0), cv::FILLED);         // blue
  cv::rectangle(frame, cv::Rect(0, 200, 30, 40), cv::Scalar(0, 255, 255), cv::FILLED);         // yellow at the corner
  cv::circle(frame, {60, 40}, 3, cv::Scalar(255, 0, 0), cv::FILLED);                           // blue, 29 px < 50
  ColorBlobExtractor ex(lut);
  std::vector<ColorBlob> blobs;
  for (int rep = 0; rep < 2; ++rep) {  // the second call reuses every buffer
    ex.process(frame, blobs);
    ASSERT_EQ(blobs.size(), 4u);
    // Oracle: moments of each colour's drawn mask.
    auto moments_of = [&](const cv::Scalar& bgr, const cv::Rect& roi) {
      cv::Mat m;
      cv::inRange(frame, bgr, bgr, m);
      cv::Mat only = cv::Mat::zeros(m.size(), CV_8U);
      m(roi).copyTo(only(roi));
      return cv::moments(only, true);
    };
    const cv::Moments red = moments_of({0, 0, 255}, {0, 0, 320, 240});
    EXPECT_EQ(blobs[0].area, int64_t(red.m00));
    EXPECT_NEAR(blobs[0].centroid.x, red.m10 / red.m00, 1e-9);
    EXPECT_NEAR(blobs[0].centroid.y, red.m01 / red.m00, 1e-9);
    const cv::Moments green = moments_of({0, 255, 0}, {150, 50, 100, 100});
    EXPECT_EQ(blobs[1].area, int64_t(green.m00));
    EXPECT_NEAR(blobs[1].centroid.x, 200.0, 1e-9);
    EXPECT_EQ(blobs[2].area, 200);
    EXPECT_EQ(blobs[2].bbox, cv::Rect(150, 150, 20, 10));
    EXPECT_NEAR(blobs[2].centroid.x, 159.5, 1e-12);
    EXPECT_NEAR(blobs[2].centroid.y, 154.5, 1e-12);
    EXPECT_FALSE(blobs[2].touches_edge);
    EXPECT_EQ(blobs[3].area, 1200);
    EXPECT_TRUE(blobs[3].touches_edge);
  }
  // A mask removes the red patch; min_area raised above the green patch makes it missing.
  cv::Mat mask(frame.size(), CV_8U, cv::Scalar(255));
  cv::circle(mask, {120, 100}, 14, cv::Scalar(0), cv::FILLED);
  ColorBlobExtractor strict(lut, ColorBlobsConfig{300});
  strict.process(frame, blobs, mask);
  EXPECT_EQ(blobs[0].area, 0);
  EXPECT_EQ(blobs[1].area, 0);  // 253 px < 300
  EXPECT_EQ(blobs[3].area, 1200);
  EXPECT_THROW(strict.process(frame, blobs, cv::Mat(10, 10, CV_8U)), InputError);
  EXPECT_THROW(strict.process(cv::Mat(), blobs), InputError);
}

TEST(ColorBlobs, QuantisedLutGivesTheSameBlobsOnSaturatedPatches) {
  const Palette p = four_colors();
  const ColorLut full(p, 8), q6(p, 6);
  cv::Mat frame(120, 160, CV_8UC3, cv::Scalar(250, 250, 250));
  cv::circle(frame, {40, 60}, 15, cv::Scalar(10, 10, 230), cv::FILLED, cv::LINE_8);
  cv::circle(frame, {110, 50}, 20, cv::Scalar(200, 20, 30), cv::FILLED, cv::LINE_8);
  ColorBlobExtractor a(full), b(q6);
  std::vector<ColorBlob> ba, bb;
  a.process(frame, ba);
  b.process(frame, bb);
  ASSERT_EQ(ba.size(), bb.size());
  for (size_t i = 0; i < ba.size(); ++i) {
    EXPECT_EQ(ba[i].area, bb[i].area);
    EXPECT_EQ(ba[i].centroid, bb[i].centroid);
  }
  EXPECT_GT(ba[0].area, 0);
  EXPECT_GT(ba[2].area, 0);
}

TEST(ColorBlobs, FastScanEqualsLabellingTheClassImage) {
  // process() (word loads + chroma pre-filter, with and without a mask) must give exactly the
  // blobs of label_all() on the LUT's class image, for odd widths and tiny images too.
  Palette p = four_colors();
  p.colors[0].sat_min = 0.15;  // low floors: many pixels near the pre-filter threshold
  p.colors[1].val_min = 0.05;
  for (int bits : {8, 6}) {
    const ColorLut lut(p, bits);
    ColorBlobExtractor ex(lut, ColorBlobsConfig{1});
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(5, 3), cv::Size(7, 9), cv::Size(131, 77), cv::Size(640, 48)}) {
      SCOPED_TRACE(size);
      cv::Mat frame(size, CV_8UC3);
      cv::RNG rng(size.area() + bits);
      rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
      cv::Mat flat(size, CV_8UC3, cv::Scalar(128, 120, 125));
      if (size.width >= 2)
        flat(cv::Rect(0, 0, size.width / 2, size.height))
            .copyTo(frame(cv::Rect(0, 0, size.width / 2, size.height)));  // half low-chroma background
      cv::Mat mask(size, CV_8U);
      rng.fill(mask, cv::RNG::UNIFORM, 0, 2);
      for (bool masked : {false, true}) {
        cv::Mat cls;
        lut.classify_image(frame, cls);
        if (masked) cls.setTo(0, mask == 0);
        std::vector<ColorBlob> all, largest;
        ex.label_all(cls, all);
        ex.process(frame, largest, masked ? mask : cv::Mat());
        for (int c = 0; c < 4; ++c) {
          const ColorBlob* best = nullptr;
          for (const ColorBlob& b : all)
            if (b.color == c && (!best || b.area > best->area)) best = &b;
          if (!best) {
            EXPECT_EQ(largest[size_t(c)].area, 0);
            continue;
          }
          EXPECT_EQ(largest[size_t(c)].area, best->area);
          EXPECT_EQ(largest[size_t(c)].centroid, best->centroid);
          EXPECT_EQ(largest[size_t(c)].bbox, best->bbox);
        }
      }
    }
  }
}

TEST(ColorLut, TheCoarseBitOfABlockIsSetExactlyWhenSomeColourOfItIsAGloveColour) {
  // Every one of the 2^24 colours: its block's bit is set when it classifies non-zero; at 8 bits
  // a set bit also has some non-zero colour in its block (exact both ways), and most are clear.
  const Palette p = four_colors();
  for (int bits : {8, 4}) {  // 4: a quantised cell spans 2 blocks per channel
    SCOPED_TRACE(bits);
    const ColorLut lut(p, bits);
    std::vector<uint8_t> seen(size_t(1) << 15, 0);
    for (int r = 0; r < 256; ++r)
      for (int g = 0; g < 256; ++g)
        for (int b = 0; b < 256; ++b) {
          if (!lut.classify(uint8_t(b), uint8_t(g), uint8_t(r))) continue;
          const size_t i = ColorLut::coarse_index(uint32_t(b), uint32_t(g), uint32_t(r));
          seen[i] = 1;
          ASSERT_TRUE((lut.coarse()[i >> 6] >> (i & 63)) & 1u) << b << "," << g << "," << r;
        }
    size_t set = 0, both = 0;
    for (size_t i = 0; i < seen.size(); ++i) {
      const bool bit = (lut.coarse()[i >> 6] >> (i & 63)) & 1u;
      set += bit;
      both += bit && seen[i];
    }
    EXPECT_EQ(set, both);  // no block marked without a glove colour in it
    EXPECT_LT(set, seen.size() / 2);
  }
}

TEST(ColorLut, MinChromaIsAnExactPrefilter) {
  Palette p = four_colors();
  p.colors[2].sat_min = 0.2;
  p.colors[2].val_min = 0.1;
  for (int bits : {8, 7, 5}) {
    const ColorLut lut(p, bits);
    EXPECT_GT(lut.min_chroma(), 0);
    // The bound is tight to within one quantisation cell.
    EXPECT_LE(lut.min_chroma(), int(0.2 * 0.1 * 255) + 1);
    cv::RNG rng(bits);
    for (int i = 0; i < 200000; ++i) {
      const int b = rng.uniform(0, 256), g = rng.uniform(0, 256), r = rng.uniform(0, 256);
      if (std::max({b, g, r}) - std::min({b, g, r}) < lut.min_chroma()) {
        ASSERT_EQ(lut.classify(uint8_t(b), uint8_t(g), uint8_t(r)), 0) << b << "," << g << "," << r;
      }
    }
  }
}

TEST(ColorBlobs, ComponentsInABoxEqualOpenCvOnTheBoxsClassImage) {
  // components(frame, roi, mask): every component of the box in frame coordinates. Oracle:
  // cv::connectedComponentsWithStats (4-connectivity) per colour on the LUT's class image of the
  // box, shifted by the box corner; touches_edge is the frame's border, not the box's.
  const Palette p = four_colors();
  const ColorLut lut(p);
  ColorBlobExtractor ex(lut, ColorBlobsConfig{1});
  cv::Mat frame(96, 160, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  for (const cv::Rect roi :
       {cv::Rect(0, 0, 160, 96), cv::Rect(17, 9, 61, 40), cv::Rect(100, 50, 60, 46), cv::Rect(150, 90, 40, 40)}) {
    SCOPED_TRACE(roi);
    const cv::Rect box = roi & cv::Rect(0, 0, frame.cols, frame.rows);
    cv::Mat mask(box.size(), CV_8U);
    rng.fill(mask, cv::RNG::UNIFORM, 0, 2);
    cv::Mat cls;
    lut.classify_image(frame(box), cls);
    cls.setTo(0, mask == 0);
    std::vector<ColorBlob> ours;
    ex.components(frame, roi, mask, ours);
    size_t expected = 0;
    for (int c = 0; c < 4; ++c) {
      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(cls == c + 1, labels, stats, centroids, 4, CV_32S);
      for (int k = 1; k < n; ++k) {
        ++expected;
        const cv::Rect bb(stats.at<int>(k, cv::CC_STAT_LEFT) + box.x, stats.at<int>(k, cv::CC_STAT_TOP) + box.y,
                          stats.at<int>(k, cv::CC_STAT_WIDTH), stats.at<int>(k, cv::CC_STAT_HEIGHT));
        const auto it = std::find_if(ours.begin(), ours.end(), [&](const ColorBlob& b) {
          return b.color == c && b.bbox == bb && b.area == stats.at<int>(k, cv::CC_STAT_AREA);
        });
        ASSERT_NE(it, ours.end()) << "colour " << c << " component " << k;
        EXPECT_NEAR(it->centroid.x, centroids.at<double>(k, 0) + box.x, 1e-9);
        EXPECT_NEAR(it->centroid.y, centroids.at<double>(k, 1) + box.y, 1e-9);
        EXPECT_EQ(it->touches_edge, bb.x == 0 || bb.y == 0 || bb.br().x == frame.cols || bb.br().y == frame.rows);
      }
    }
    EXPECT_EQ(ours.size(), expected);
  }
}

TEST(ColorBlobs, ComponentsReadThroughChannelTablesEqualThoseOfTheCorrectedFrame) {
  // tables: each pixel is read through per-channel byte tables (a white balance) before the LUT.
  // Oracle: the frame corrected by OpenCV's cv::LUT (one table per channel), scanned as it is.
  const Palette p = four_colors();
  const ColorLut exact(p), quantised(p, 6);  // the byte-word scan and the generic one
  cv::Mat frame(96, 160, CV_8UC3);
  cv::RNG rng(13);
  rng.fill(frame, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(frame, frame, {5, 5}, 1.5);  // patches, not only single pixels
  ChannelTables tables;
  cv::Mat lut3(1, 256, CV_8UC3);
  const double gains[3] = {1.35, 0.8, 1.1};
  for (int v = 0; v < 256; ++v)
    for (int c = 0; c < 3; ++c) lut3.at<cv::Vec3b>(0, v)[c] = tables[c][v] = cv::saturate_cast<uint8_t>(v * gains[c]);
  cv::Mat corrected;
  cv::LUT(frame, lut3, corrected);
  for (const ColorLut* lut : {&exact, &quantised}) {
    ColorBlobExtractor ex(*lut, ColorBlobsConfig{1});
    for (const cv::Rect roi : {cv::Rect(0, 0, 160, 96), cv::Rect(17, 9, 61, 40), cv::Rect(130, 60, 30, 36)}) {
      for (const bool masked : {false, true}) {
        SCOPED_TRACE(::testing::Message() << roi << (masked ? " masked" : "") << " bits " << lut->bits());
        cv::Mat mask;
        if (masked) {
          mask.create(roi.size(), CV_8U);
          rng.fill(mask, cv::RNG::UNIFORM, 0, 2);
          mask *= 255;
        }
        std::vector<ColorBlob> through, oracle;
        ex.components(frame, roi, mask, through, &tables);
        ex.components(corrected, roi, mask, oracle);
        ASSERT_GT(oracle.size(), 3u);
        ASSERT_EQ(through.size(), oracle.size());
        for (size_t i = 0; i < oracle.size(); ++i) {
          EXPECT_EQ(through[i].color, oracle[i].color);
          EXPECT_EQ(through[i].area, oracle[i].area);
          EXPECT_EQ(through[i].bbox, oracle[i].bbox);
          EXPECT_DOUBLE_EQ(through[i].centroid.x, oracle[i].centroid.x);
          EXPECT_DOUBLE_EQ(through[i].centroid.y, oracle[i].centroid.y);
        }
      }
    }
  }
}
