// `handsight calibrate camera|stereo` end to end: real opencv-doc pairs, a live sim source,
// and bad inputs that must fail with a clear message (not a crash).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "handsight/core/paths.hpp"

namespace fs = std::filesystem;

namespace {
struct Result {
  int code;
  std::string out;
};
Result run(const std::string& args) {
  const std::string cmd = std::string(HANDSIGHT_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}
fs::path tmp(const std::string& n) {
  fs::path d = fs::temp_directory_path() / ("handsight_geometry_cli_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / n;
}
nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  return nlohmann::json::parse(f);
}
const std::string data = handsight::opencv_sample_data_dir();
}  // namespace

TEST(CalibrateCli, StereoOnOpenCVSamplePairs) {
  if (!fs::exists(data + "/left01.jpg")) GTEST_SKIP();
  const auto json = tmp("stereo.json"), yaml = tmp("stereo.yaml"), ann = tmp("ann");
  const Result r = run("calibrate stereo --left '" + data + "/left??.jpg' --right '" + data + "/right??.jpg' --out " +
                       yaml.string() + " --annotate " + ann.string() + " --json " + json.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("13 of 13 pairs"), std::string::npos) << r.out;
  const auto j = read_json(json);
  EXPECT_LE(j["stereo_rms_px"].get<double>(), 0.45);
  EXPECT_LE(j["epipolar_error_px"].get<double>(), 0.30);
  EXPECT_TRUE(fs::exists(ann / "corners_left01.png"));
  EXPECT_TRUE(fs::exists(ann / "rectified_pair.png"));
  EXPECT_TRUE(fs::exists(yaml));
}

TEST(CalibrateCli, CameraFromLiveSimSource) {
  const auto json = tmp("cam.json"), yaml = tmp("cam.yaml");
  const Result r =
      run("calibrate camera --source 'sim:chessboard?hold=2&frames=160&width=320&height=240' --views 12 --out " +
          yaml.string() + " --json " + json.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = read_json(json);
  EXPECT_EQ(j["views_used"].get<int>(), 12);
  EXPECT_LT(j["rms_px"].get<double>(), 0.2);
  EXPECT_NEAR(j["camera"]["fx"].get<double>(), 277.128, 277.128 * 0.005);
}

TEST(CalibrateCli, BadInputsGiveClearErrors) {
  Result r = run("calibrate stereo --left /nonexistent/l --right /nonexistent/r -o " + tmp("x.yaml").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("/nonexistent/l"), std::string::npos) << r.out;
  if (fs::exists(data + "/left01.jpg")) {
    r = run("calibrate stereo --left '" + data + "/left0*.jpg' --right '" + data + "/right1*.jpg' -q -o " +
            tmp("x.yaml").string());
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.out.find("mismatched left/right counts"), std::string::npos) << r.out;
  }
  const fs::path blank_dir = tmp("blank");
  fs::create_directories(blank_dir);
  for (int i = 0; i < 3; ++i)
    cv::imwrite((blank_dir / ("b" + std::to_string(i) + ".png")).string(),
                cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90)));
  r = run("calibrate camera --images " + blank_dir.string() + " -q -o " + tmp("x.yaml").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("only 0 of 3 views show the whole board"), std::string::npos) << r.out;
  r = run("calibrate camera --images /tmp --board 9by6");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("COLSxROWS"), std::string::npos) << r.out;
}
