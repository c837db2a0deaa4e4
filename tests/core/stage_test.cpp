// Stages: run() times every call; the clock's quantiles agree with core/stats over its window.
#include <gtest/gtest.h>

#include <thread>

#include "handsight/core/stage.hpp"
#include "handsight/core/stats.hpp"

namespace handsight {
namespace {

class Doubler final : public StageOf<int, int> {
 public:
  Doubler() : StageOf("double") {}
  void draw_debug(const cv::Mat& frame, cv::Mat& out) const override { out = frame.clone(); }

 protected:
  void process(const int& in, int& out) override {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
    out = 2 * in;
  }
};

TEST(Stage, RunProcessesAndTimesEveryCall) {
  Doubler d;
  int out = 0;
  for (int i = 1; i <= 5; ++i) {
    d.run(i, out);
    EXPECT_EQ(out, 2 * i);
  }
  EXPECT_EQ(d.name(), "double");
  EXPECT_EQ(d.clock().calls(), 5);
  EXPECT_GE(d.clock().last_ms(), 0.2);  // it slept 200 us: the clock saw at least that
  EXPECT_GE(d.clock().median_ms(), 0.2);
  const auto times = stage_times({&d});
  ASSERT_EQ(times.size(), 1u);
  EXPECT_EQ(times[0].name, "double");
  EXPECT_EQ(times[0].calls, 5);
  cv::Mat pic;
  d.draw_debug(cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)), pic);
  EXPECT_EQ(pic.size(), cv::Size(4, 4));
}

TEST(StageClock, QuantilesAreThoseOfTheLastWindowOfCalls) {
  StageClock c;
  EXPECT_EQ(c.median_ms(), 0.0);
  std::vector<double> recent;
  const size_t n = StageClock::kWindow + 500;
  for (size_t i = 0; i < n; ++i) {
    const double ms = static_cast<double>((i * 7919) % 1000) / 100.0;  // exact in float
    c.add(ms);
    if (i >= n - StageClock::kWindow) recent.push_back(ms);
  }
  EXPECT_EQ(c.calls(), static_cast<int64_t>(n));
  EXPECT_NEAR(c.median_ms(), median(recent), 1e-5);
  EXPECT_NEAR(c.quantile_ms(0.9), quantile(recent, 0.9), 1e-5);
}

}  // namespace
}  // namespace handsight
