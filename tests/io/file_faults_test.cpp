// Files with faults (issue 17): a truncated video, corrupt images, a depth folder with a
// missing and a corrupt frame — skipped or ended with a warning, never the run's end.
#include <gtest/gtest.h>

#include "fault_run.hpp"
#include "handsight/core/error.hpp"
#include <filesystem>

#include "handsight/io/sources.hpp"
#include "temp_dir.hpp"
#include "test_files.hpp"

using namespace handsight;
using namespace handsight::testing;
namespace fs = std::filesystem;

TEST(FileFaults, ATruncatedVideoKeepsItsFramesAndEndsWithAWarning) {
  const auto d = temp_dir("faults_video");
  const fs::path p = d / "cut.avi";
  {
    cv::VideoWriter w(p.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25, {64, 48});
    ASSERT_TRUE(w.isOpened());
    for (int i = 0; i < 40; ++i) w.write(pattern(i));
  }
  fs::resize_file(p, fs::file_size(p) * 8 / 10);  // the last fifth gone, index and all
  auto src = open_source("video:" + p.string());
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  ASSERT_EQ(r.count("video_truncated"), 1);
  const auto w = r.warnings("video_truncated");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].data.at("message").get<std::string>().find("cut.avi"), std::string::npos);
  EXPECT_NE(w[0].data.at("message").get<std::string>().find("of 40"), std::string::npos) << w[0].data.at("message");
  // The frames before the cut, all of them, in order and intact.
  const int64_t kept = w[0].data.at("source_frame").get<int64_t>();
  EXPECT_GT(kept, 5);
  EXPECT_LT(kept, 40);
  EXPECT_EQ(r.stats.frames_processed, kept);
  ASSERT_EQ(static_cast<int64_t>(app.seen.size()), kept);
  for (int64_t i = 0; i < kept; ++i) EXPECT_EQ(app.seen[i].index, i);
  fs::remove_all(d);
}

TEST(FileFaults, AWholeVideoHasNoTruncationWarning) {
  const auto d = temp_dir("faults_video_whole");
  const auto p = write_video(d, 30);
  auto src = open_source("video:" + p.string());
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_EQ(r.stats.frames_processed, 30);
  EXPECT_EQ(r.stats.source_warnings, 0);
  fs::remove_all(d);
}

TEST(FileFaults, ACorruptImageIsSkippedWithAWarning) {
  const auto d = temp_dir("faults_images");
  write_images(d, 6);
  write_garbage(d / "img_003.png");
  auto src = open_source("images:" + d.string());
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  ASSERT_EQ(app.seen.size(), 5u);
  EXPECT_EQ(app.seen[3].index, 4);  // the gap shows in the numbering and the time
  EXPECT_DOUBLE_EQ(app.seen[3].t, 4 / 30.0);
  ASSERT_EQ(r.count("image_corrupt"), 1);
  EXPECT_NE(r.warnings("image_corrupt")[0].data.at("message").get<std::string>().find("img_003.png"),
            std::string::npos);
  fs::remove_all(d);
}

namespace {
/// `n` depth maps frame_NNN_depth.png whose every pixel is 800 + N.
void write_depth(const fs::path& d, int n) {
  for (int i = 0; i < n; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%03d_depth.png", i);
    cv::imwrite((d / name).string(), cv::Mat(24, 32, CV_16UC1, cv::Scalar(800 + i)));
  }
}
}  // namespace

TEST(FileFaults, ADepthFolderWithAMissingAndACorruptFrameSkipsBoth) {
  const auto d = temp_dir("faults_depth");
  write_depth(d, 10);
  fs::remove(d / "frame_004_depth.png");
  write_garbage(d / "frame_007_depth.png");
  auto src = open_source("depth:" + d.string());
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_TRUE(r.stats.error.empty()) << r.stats.error;
  // Nothing lost but the two, nothing mislabelled: each frame's index is its file's number.
  const std::vector<int64_t> want = {0, 1, 2, 3, 5, 6, 8, 9};
  ASSERT_EQ(app.seen.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(app.seen[i].index, want[i]);
    EXPECT_EQ(app.seen[i].depth, 800 + want[i]);
    EXPECT_DOUBLE_EQ(app.seen[i].t, want[i] / 30.0);
  }
  EXPECT_EQ(r.count("depth_frame_missing"), 1);
  EXPECT_EQ(r.count("depth_frame_corrupt"), 1);
  const auto missing = r.warnings("depth_frame_missing");
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0].data.at("source_frame"), 4);
  EXPECT_NE(missing[0].data.at("message").get<std::string>().find("numbers 4 to 4"), std::string::npos);
  const auto corrupt = r.warnings("depth_frame_corrupt");
  ASSERT_EQ(corrupt.size(), 1u);
  EXPECT_NE(corrupt[0].data.at("message").get<std::string>().find("frame_007_depth.png"), std::string::npos);
  EXPECT_EQ(corrupt[0].data.at("source_frame"), 7);
  fs::remove_all(d);
}

TEST(FileFaults, ADepthFolderWhoseFirstFrameIsCorruptIsStillAnError) {
  const auto d = temp_dir("faults_depth_first");
  write_depth(d, 3);
  write_garbage(d / "frame_000_depth.png");
  auto src = open_source("depth:" + d.string());
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_NE(r.stats.error.find("frame_000_depth.png"), std::string::npos) << r.stats.error;
  EXPECT_TRUE(app.seen.empty());
  fs::remove_all(d);
}

TEST(FileFaults, DepthNamesThatAreTimestampsAreNotGaps) {
  const auto d = temp_dir("faults_depth_ms");
  for (int i = 0; i < 5; ++i)  // names in ms, 33 apart: no frame is missing
    cv::imwrite((d / ("depth_" + std::to_string(100000 + 33 * i) + ".png")).string(),
                cv::Mat(4, 4, CV_16UC1, cv::Scalar(900)));
  auto src = open_source("depth:" + d.string());
  RecordingApp app;
  const auto r = run(*src, app);
  EXPECT_EQ(app.seen.size(), 5u);
  EXPECT_EQ(r.stats.source_warnings, 0);
  fs::remove_all(d);
}

