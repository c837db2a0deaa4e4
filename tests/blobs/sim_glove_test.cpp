// The fast path on the simulator's glove frames (sim:glove: mural background with glove-coloured
// clutter, lighting drift, noise, blur) with config/glove/sim_palette.yaml (made by
// scripts/make_sim_palette.sh with `handsight calibrate palette`): blob centroids against the
// rendered patch centroids, and the seed's appendix-A reference against the fast path.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>

#include "glove_appendix_a.hpp"
#include "handsight/blobs/color_blobs.hpp"
#include "handsight/core/frame.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/core/source.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/segment/background.hpp"

using namespace handsight;

namespace {

Palette sim_palette() { return Palette::load(resolve_data_path("config/glove/sim_palette.yaml")); }

struct Score {
  int patches = 0, within_3px = 0;
};

// Patches of >= 150 px in the truth; a patch counts when its colour's blob is within 3 px.
Score score_clip(const std::string& spec, bool background) {
  const Palette p = sim_palette();
  const ColorLut lut(p);
  ColorBlobExtractor ex(lut);
  BackgroundConfig bcfg;
  bcfg.static_ratio = 0.35;
  bcfg.learn_frames = 30;  // > the simulator's pose hold: a resting glove is not learned as clutter
  BackgroundModel bg(lut, bcfg);
  auto src = open_source(spec);
  Frame f;
  std::vector<ColorBlob> blobs;
  Score s;
  int index = 0;
  while (src->read(f)) {
    if (background) bg.update(f.color);
    ex.process(f.color, blobs, background ? bg.mask() : cv::Mat());
    if (background && index++ < bcfg.learn_frames) continue;
    for (const auto& patch : f.truth["hand"]["patches"]) {
      if (patch["pixels"].get<int>() < 150) continue;
      const int c = patch["color"].get<int>();
      const cv::Point2d truth(patch["centroid"][0].get<double>(), patch["centroid"][1].get<double>());
      ++s.patches;
      if (blobs[size_t(c)].area > 0 && cv::norm(blobs[size_t(c)].centroid - truth) <= 3.0)
        ++s.within_3px;
      else if (std::getenv("HANDSIGHT_DEBUG"))
        std::printf("  miss %s: truth %d px at %.1f,%.1f; blob %lld px at %.1f,%.1f\n",
                    patch["name"].get<std::string>().c_str(), patch["pixels"].get<int>(), truth.x, truth.y,
                    (long long)blobs[size_t(c)].area, blobs[size_t(c)].centroid.x, blobs[size_t(c)].centroid.y);
    }
  }
  return s;
}

}  // namespace

TEST(SimGlove, PaletteFileHasTheSimulatorsColourOrder) {
  const Palette p = sim_palette();
  const std::vector<std::string> order = {"red", "green", "blue", "yellow", "magenta", "cyan", "orange", "purple"};
  ASSERT_EQ(p.colors.size(), order.size());
  for (size_t i = 0; i < order.size(); ++i) EXPECT_EQ(p.colors[i].name, order[i]);
}

// Measured regression guards (not targets): the figures are printed; glovematch's `eval glove`
// measures the whole app. Known weakness: sim:glove clutter that is not static during the first
// 30 frames (and mural regions whose hue drifts across a palette boundary) is not learned, and
// then wins "largest component" over small patches.
TEST(SimGlove, CentroidsWithin3pxWithoutClutterObjects) {
  const Score plain = score_clip("sim:glove?frames=40&seed=21&clutter=0", false);
  const Score masked = score_clip("sim:glove?frames=40&seed=21&clutter=0", true);
  std::printf("sim:glove clutter=0: %d of %d patches within 3 px; with the background model %d of %d\n",
              plain.within_3px, plain.patches, masked.within_3px, masked.patches);
  ASSERT_GT(plain.patches, 40);
  EXPECT_GE(plain.within_3px, int(0.6 * plain.patches));
  EXPECT_GE(masked.within_3px, int(0.9 * masked.patches));  // measured 46 of 47 (seed 21)
}

TEST(SimGlove, BackgroundModelWithClutter) {
  const Score plain = score_clip("sim:glove?frames=60&seed=22", false);
  const Score masked = score_clip("sim:glove?frames=60&seed=22", true);
  std::printf("sim:glove clutter=1: %d of %d within 3 px without the background model, %d of %d with it\n",
              plain.within_3px, plain.patches, masked.within_3px, masked.patches);
  ASSERT_GT(masked.patches, 40);
  // Measured (seed 22): 104/221 without, 50/134 with the model - clutter=1 is NOT solved yet.
  EXPECT_GE(masked.within_3px, int(0.3 * masked.patches));
}

TEST(SimGlove, AppendixAReferenceFindsTheSamePatches) {
  const Palette p = sim_palette();
  const ColorLut lut(p);
  ColorBlobExtractor ex(lut);
  reference::AppendixAOptions opt;
  opt.chroma_min = 60;  // the seed has no saturation test (see reference_agreement_test.cpp)
  const reference::AppendixAGlove seed(p, opt);
  auto src = open_source("sim:glove?frames=4&seed=23&clutter=0");
  Frame f;
  std::vector<ColorBlob> fast;
  int compared = 0, close = 0;
  while (src->read(f)) {
    ex.process(f.color, fast);
    const std::vector<ColorBlob> ref = seed.process(f.color);
    for (const auto& patch : f.truth["hand"]["patches"]) {
      if (patch["pixels"].get<int>() < 300) continue;
      const size_t c = size_t(patch["color"].get<int>());
      ++compared;
      if (fast[c].area > 0 && ref[c].area > 0 && cv::norm(fast[c].centroid - ref[c].centroid) < 1.5) ++close;
    }
  }
  std::printf("appendix A vs fast path on sim:glove: %d of %d large patches within 1.5 px\n", close, compared);
  ASSERT_GT(compared, 8);
  // Measured 12 of 20: without a saturation test the seed's classifier also takes mural pixels,
  // so some of its largest components are elsewhere.
  EXPECT_GE(close, int(0.5 * compared));
}
