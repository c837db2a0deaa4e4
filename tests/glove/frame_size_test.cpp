// The glove tracker on frames of any size (issue: an OpenCV assertion on a 720x528 video):
// every size a webcam or a file can deliver, odd ones and ones that are not multiples of the
// 1/4 grid or the background model's cells, with and without a glove in view.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "handsight/apps/glove/glove.hpp"
#include "handsight/eval/entries.hpp"
#include "handsight/io/sources.hpp"

using namespace handsight;

namespace {

/// A sim:glove frame (a glove in clutter) resized to `size`, so every size sees glove colours,
/// white cloth and clutter where the tracker's regions, cells and boxes fall.
cv::Mat glove_frame(cv::Size size, int index) {
  static std::vector<cv::Mat> frames = [] {
    std::vector<cv::Mat> v;
    auto src = open_source("sim:glove?frames=40&seed=3&clutter=1");
    Frame f;
    while (src->read(f)) v.push_back(f.color.clone());
    return v;
  }();
  cv::Mat out;
  cv::resize(frames[static_cast<size_t>(index) % frames.size()], out, size, 0, 0, cv::INTER_AREA);
  return out;
}

const std::vector<cv::Size>& sizes() {
  static const std::vector<cv::Size> s = {{1, 1},     {2, 3},     {7, 5},      {15, 16},    {16, 16},   {33, 17},
                                          {160, 120}, {321, 241}, {320, 240},  {322, 242},  {640, 480}, {641, 479},
                                          {720, 528}, {800, 600}, {1279, 719}, {1280, 720}, {1283, 722}};
  return s;
}

}  // namespace

TEST(GloveFrameSize, EverySizeRunsWithoutAnError) {
  for (const char* select : {"glove", "largest"}) {
    Config c;
    c.set_override("select", select);
    GloveTracker tracker = make_glove_tracker(c);
    GloveResult r;
    for (const cv::Size& size : sizes()) {
      SCOPED_TRACE(std::string(select) + " " + std::to_string(size.width) + "x" + std::to_string(size.height));
      // The background model learns over the first frames, then tracks: both phases at each size,
      // and the size changes from one frame to the next (a camera switching modes).
      for (int i = 0; i < 35; ++i) EXPECT_NO_THROW(tracker.process(glove_frame(size, i), r));
      if (size.area() < 64 * 48) {
        EXPECT_FALSE(r.visible);  // nothing can be found in a thumbnail
      }
    }
  }
}

TEST(GloveFrameSize, NoiseAndFlatFramesOfOddSizesRunWithoutAnError) {
  GloveTracker tracker = make_glove_tracker(Config());
  GloveResult r;
  cv::RNG rng(7);
  for (const cv::Size& size : sizes()) {
    cv::Mat noise(size, CV_8UC3), flat(size, CV_8UC3, cv::Scalar(255, 255, 255));
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    EXPECT_NO_THROW(tracker.process(noise, r)) << size;
    EXPECT_NO_THROW(tracker.process(flat, r)) << size;
  }
}

TEST(GloveFrameSize, SmallAndLargeFramesOfTheSameSceneScoreAsWellAs640x480) {
  // `eval glove` (simulator truth) on one stream seed (3, the one whose 320x240 figure was the
  // last to come within the margin) at 640x480, 320x240 and 1280x720: the
  // same glove at the same place in the field of view (the simulator draws the same scene at
  // every size) is recognised as well at the other sizes, within the 0.03 of top-1, and
  // placed as precisely once the error is scaled to 640 px width (within 0.5 px).
  const RunEntry* eval = nullptr;
  for (const auto& e : eval_entries())
    if (e.name == "glove") eval = &e;
  ASSERT_NE(eval, nullptr);
  auto score = [&](int w, int h) {
    RunOptions o;
    o.source = "sim:glove?seed=3&width=" + std::to_string(w) + "&height=" + std::to_string(h);
    o.frames = 400;
    o.progress = false;
    return eval->run(o);
  };
  const auto base = score(640, 480);
  for (const cv::Size size : {cv::Size(320, 240), cv::Size(1280, 720)}) {
    const auto other = score(size.width, size.height);
    const double to_640 = 640.0 / size.width;
    EXPECT_GE(other["top1_accuracy"].get<double>(), base["top1_accuracy"].get<double>() - 0.03) << size;
    EXPECT_NEAR(other["position_error_px"].get<double>() * to_640, base["position_error_px"].get<double>(), 0.5)
        << size;
  }
}
