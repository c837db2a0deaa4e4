// The soak's counts against an independent count: the event file parsed line by line.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "handsight/apps/registry.hpp"
#include "handsight/apps/soak.hpp"
#include "handsight/core/error.hpp"
#include "run_cli.hpp"
#include "temp_dir.hpp"

namespace handsight {
namespace {

/// Every line of the file parsed as JSON; the count of valid event lines.
int64_t parsed_events(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  int64_t n = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(j.contains("type")) << line;
    ++n;
  }
  return n;
}

TEST(Soak, CountsMatchTheEventFileParsedIndependently) {
  const auto dir = testing::temp_dir("soak");
  for (const char* app : {"glove", "gestures"}) {
    SoakOptions o;
    o.frames = 40;
    o.sample_every = 10;
    o.progress = false;
    o.events_path = dir / (std::string(app) + ".jsonl");
    const SoakResult r = run_soak(*find_app(app), o);
    EXPECT_EQ(r.frames, 40) << app;
    EXPECT_EQ(r.rss_mb.size(), 4u) << app;  // after 10, 20, 30, 40
    for (double mb : r.rss_mb) EXPECT_GT(mb, 1.0) << app;
    EXPECT_GT(r.events_emitted, 0) << app;
    EXPECT_EQ(r.events_written, parsed_events(o.events_path)) << app;
    EXPECT_EQ(r.events_lost, 0) << app;
    EXPECT_EQ(r.frames_dropped, 0) << app;
    EXPECT_DOUBLE_EQ(r.rss_growth_ratio, r.rss_mb.back() / r.rss_mb.front() - 1.0) << app;
  }
}

TEST(Soak, SimSourceGetsTheFrameCount) {
  EXPECT_EQ(source_with_frames("sim:glove", 7), "sim:glove?frames=7");
  EXPECT_EQ(source_with_frames("sim:depth?motion=1", 7), "sim:depth?motion=1&frames=7");
  EXPECT_EQ(source_with_frames("sim:glove?frames=3", 7), "sim:glove?frames=3");
  EXPECT_EQ(source_with_frames("images:/tmp/x", 7), "images:/tmp/x");
}

TEST(Soak, CountLinesCountsNewlines) {
  const auto p = testing::temp_dir("soak") / "lines.txt";
  std::ofstream(p) << "a\nb\n\nc\n";
  EXPECT_EQ(count_lines(p), 4);
  EXPECT_THROW(count_lines(p.string() + ".missing"), InputError);
}

TEST(Soak, PacedAtTheSourceRateDropsNothingForAFastApp) {
  SoakOptions o;
  o.frames = 12;
  o.progress = false;
  o.source = "sim:testpattern";  // 30 fps
  o.pace_live = true;
  const SoakResult r = run_soak(*find_app("view"), o);
  EXPECT_TRUE(r.paced);
  EXPECT_EQ(r.frames + r.frames_dropped, 12);
  EXPECT_GE(r.wall_seconds, 11.0 / 30.0 * 0.9);  // paced: no faster than the source's rate
}

TEST(Soak, CliWritesTheJsonReport) {
  const auto out = testing::temp_dir("soak") / "soak.json";
  const auto r = testing::run_cli("soak view --source sim:testpattern --frames 25 --sample-every 10 -q --json " +
                                  out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  for (const char* k : {"frames", "rss_mb", "rss_growth_ratio", "events_written", "events_lost", "frames_dropped"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["frames"], 25);
  EXPECT_EQ(j["rss_mb"].size(), 3u);  // after 10, 20 and at the end (25)
  EXPECT_EQ(j["events_lost"], 0);
}

}  // namespace
}  // namespace handsight
