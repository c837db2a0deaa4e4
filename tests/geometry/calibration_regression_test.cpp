// Inputs the calibration fuzz target (fuzz/calibration.cpp) found; kept in
// fuzz/corpus/calibration/. Each must be an InputError naming the file, never a cv::Exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/geometry/calibration.hpp"
#include "handsight/geometry/screen_calibration.hpp"
#include "expect_input_error.hpp"
#include "source_dir.hpp"

namespace handsight::geometry {
namespace {

TEST(CalibrationRegression, ADistortionMatrixWithABadTypeIsAnInputError) {
  // crash-17e825c1: D2 with "dt: D" made FileNode >> Mat throw cv::Exception (symbolToType) out
  // of StereoRig::read.
  const std::string path = handsight_test_source_path("fuzz/corpus/calibration/regression-17e825c1.yaml");
  expect_input_error([&] { read_stereo_calibration(path); }, {path, "D2"});
}


TEST(CalibrationRegression, ADocumentThatIsNotAMapIsAnInputError) {
  // crash-84f1b8f7: a top-level sequence made fs["camera_matrix"] assert (cv::Exception) out of
  // read_camera_calibration.
  const std::string path = handsight_test_source_path("fuzz/corpus/calibration/regression-84f1b8f7.yaml");
  EXPECT_THROW(read_camera_calibration(path), InputError);
  EXPECT_THROW(read_stereo_calibration(path), InputError);
}


TEST(CalibrationRegression, AMatrixWithNonIntegerColsIsRefusedBeforeOpenCVAllocatesIt) {
  // timeout-5114095b: "cols: <" in a screen calibration's matrix made cv::read allocate and fill
  // more than 2 GB (10 s+ under the fuzzer); matrices are now checked against their expected
  // size first.
  const std::string path = handsight_test_source_path("fuzz/corpus/screen_files/regression-5114095b.yml");
  // The fuzzer's file is not well-formed YAML, so the FileStorage guard now refuses it first.
  EXPECT_THROW(ScreenCalibration::load(path), InputError);
  // The same matrix in a well-formed document reaches the matrix check itself.
  std::string text = handsight::read_file(handsight_test_source_path("fuzz/corpus/screen_files/screen.yml"));
  const size_t cols = text.find("cols:", text.find("plane:"));  // the matrix the fuzzer broke
  ASSERT_NE(cols, std::string::npos);
  text.replace(cols, text.find('\n', cols) - cols, "cols: <");  // the fuzzer's matrix, in an otherwise valid file
  expect_input_error([&] { ScreenCalibration::from_yaml(text, "screen"); }, {"must be integers"});
}


TEST(CalibrationRegression, AnImageSizeThatIsNotTwoSmallIntegersIsRefusedBeforeRectifying) {
  // crash-326ca55d: "image_width:k640" read as a size of 10^12 pixels, and the rectification
  // asked for 4 TB (under the fuzzer's allocator: std::terminate).
  const std::string path = handsight_test_source_path("fuzz/corpus/calibration/regression-326ca55d.yaml");
  expect_input_error([&] { read_stereo_calibration(path); }, {path, "image_width"});
  // The same rig with a size too large, and with a sensible one (the oracle: it loads).
  std::string text = read_file(path);
  const auto at = text.find("image_width:k640");
  ASSERT_NE(at, std::string::npos);
  for (const auto& [size, ok] : {std::pair{"image_width: 640", true}, std::pair{"image_width: 99999", false}}) {
    std::string t = text;
    t.replace(at, std::string("image_width:k640").size(), size);
    const std::string p = (std::filesystem::temp_directory_path() / "handsight-cal-326ca55d.yaml").string();
    write_file_atomic(p, t);
    if (ok) {
      EXPECT_EQ(read_stereo_calibration(p).rig.left.size, cv::Size(640, 480)) << size;
    } else {
      EXPECT_THROW(read_stereo_calibration(p), InputError) << size;
    }
    std::filesystem::remove(p);
  }
}

}  // namespace
}  // namespace handsight::geometry
