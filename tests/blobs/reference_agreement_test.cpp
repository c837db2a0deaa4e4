// The fast path (LUT + one-pass labeller), the seed's appendix-A algorithm and the plain OpenCV
// chain find the same glove patches on drawn frames; the drawn patch masks are the ground truth.
#include <gtest/gtest.h>

#include "glove_appendix_a.hpp"
#include "glove_test_frames.hpp"
#include "handsight/blobs/color_blobs.hpp"
#include "opencv_glove_chain.hpp"

using namespace handsight;
using namespace handsight::reference;

namespace {
/// The three implementations under comparison, built on the drawn frames' palette.
struct ThreeWays {
  // The seed has no saturation test: with the default chroma floor (30) the drawn skin-coloured
  // ellipse (S = 0.27) is "orange" for appendix A. A floor of 60 keeps it out, as the fast path's
  // S >= 0.35 does.
  static AppendixAOptions seed_options() {
    AppendixAOptions o;
    o.chroma_min = 60;
    return o;
  }
  const Palette p = glove_test_palette();
  const ColorLut lut{p};
  ColorBlobExtractor fast{lut};
  const AppendixAGlove seed{p, seed_options()};
  OpenCvGloveChain chain{p};

  struct Blobs {
    std::vector<ColorBlob> fast, seed, chain;
  };
  /// The largest blob per colour from each implementation, on the same frame.
  Blobs run(const cv::Mat& bgr) {
    Blobs r;
    fast.process(bgr, r.fast);
    r.seed = seed.process(bgr);
    chain.process(bgr, r.chain);
    return r;
  }
};
}  // namespace

TEST(GloveReferences, HardEdgedFramesGiveIdenticalBlobsAndTheDrawnTruth) {
  ThreeWays w;
  const Palette& p = w.p;
  for (uint64_t s = 1; s <= 3; ++s) {
    SCOPED_TRACE(s);
    GloveTestFrameOptions opt;
    opt.antialias = false;
    const GloveTestFrame f = draw_glove_test_frame(s, opt);
    const auto [a, b, c] = w.run(f.bgr);
    ASSERT_EQ(a.size(), p.colors.size());
    ASSERT_EQ(b.size(), a.size());
    ASSERT_EQ(c.size(), a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      SCOPED_TRACE(p.colors[i].name);
      ASSERT_GT(f.patch_area[i], 0);
      EXPECT_EQ(a[i].area, f.patch_area[i]);
      EXPECT_NEAR(a[i].centroid.x, f.patch_centroid[i].x, 1e-9);
      EXPECT_NEAR(a[i].centroid.y, f.patch_centroid[i].y, 1e-9);
      EXPECT_EQ(b[i].area, a[i].area);
      EXPECT_EQ(b[i].centroid, a[i].centroid);
      EXPECT_EQ(b[i].bbox, a[i].bbox);
      EXPECT_EQ(c[i].area, a[i].area);
      EXPECT_NEAR(c[i].centroid.x, a[i].centroid.x, 1e-9);
      EXPECT_NEAR(c[i].centroid.y, a[i].centroid.y, 1e-9);
    }
  }
}

TEST(GloveReferences, AntialiasedNoisyFramesAgreeWithinHalfAPixel) {
  ThreeWays w;
  const Palette& p = w.p;
  for (uint64_t s = 11; s <= 13; ++s) {
    SCOPED_TRACE(s);
    GloveTestFrameOptions opt;
    opt.noise = true;
    const GloveTestFrame f = draw_glove_test_frame(s, opt);
    const auto [a, b, c] = w.run(f.bgr);
    for (size_t i = 0; i < a.size(); ++i) {
      SCOPED_TRACE(p.colors[i].name);
      ASSERT_GT(a[i].area, 0);
      EXPECT_LT(cv::norm(a[i].centroid - f.patch_centroid[i]), 0.5);
      EXPECT_LT(cv::norm(b[i].centroid - a[i].centroid), 0.5);
      EXPECT_LT(cv::norm(c[i].centroid - a[i].centroid), 0.5);
      EXPECT_NEAR(double(a[i].area), double(f.patch_area[i]), 0.15 * double(f.patch_area[i]));
    }
  }
}
