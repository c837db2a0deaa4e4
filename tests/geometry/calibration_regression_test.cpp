// Inputs the calibration fuzz target (fuzz/calibration.cpp) found; kept in
// fuzz/corpus/calibration/. Each must be an InputError naming the file, never a cv::Exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/geometry/calibration.hpp"
#include "handsight/geometry/screen_calibration.hpp"
#include "source_dir.hpp"

namespace handsight::geometry {
namespace {

TEST(CalibrationRegression, ADistortionMatrixWithABadTypeIsAnInputError) {
  // crash-17e825c1: D2 with "dt: D" made FileNode >> Mat throw cv::Exception (symbolToType) out
  // of StereoRig::read.
  const std::string path =
      (std::filesystem::path(handsight_test_source_dir()) / "fuzz/corpus/calibration/regression-17e825c1.yaml").string();
  try {
    read_stereo_calibration(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("D2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace handsight::geometry

namespace handsight::geometry {
namespace {

TEST(CalibrationRegression, ADocumentThatIsNotAMapIsAnInputError) {
  // crash-84f1b8f7: a top-level sequence made fs["camera_matrix"] assert (cv::Exception) out of
  // read_camera_calibration.
  const std::string path =
      (std::filesystem::path(handsight_test_source_dir()) / "fuzz/corpus/calibration/regression-84f1b8f7.yaml").string();
  EXPECT_THROW(read_camera_calibration(path), InputError);
  EXPECT_THROW(read_stereo_calibration(path), InputError);
}

}  // namespace
}  // namespace handsight::geometry

namespace handsight::geometry {
namespace {

TEST(CalibrationRegression, AMatrixWithNonIntegerColsIsRefusedBeforeOpenCVAllocatesIt) {
  // timeout-5114095b: "cols: <" in a screen calibration's matrix made cv::read allocate and fill
  // more than 2 GB (10 s+ under the fuzzer); matrices are now checked against their expected
  // size first.
  const std::string path = (std::filesystem::path(handsight_test_source_dir()) /
                            "fuzz/corpus/screen_files/regression-5114095b.yml")
                               .string();
  // The fuzzer's file is not well-formed YAML, so the FileStorage guard now refuses it first.
  EXPECT_THROW(ScreenCalibration::load(path), InputError);
  // The same matrix in a well-formed document reaches the matrix check itself.
  std::string text = handsight::read_file(std::filesystem::path(handsight_test_source_dir()) /
                                          "fuzz/corpus/screen_files/screen.yml");
  const size_t cols = text.find("cols:", text.find("plane:"));  // the matrix the fuzzer broke
  ASSERT_NE(cols, std::string::npos);
  text.replace(cols, text.find('\n', cols) - cols, "cols: <");  // the fuzzer's matrix, in an otherwise valid file
  try {
    ScreenCalibration::from_yaml(text, "screen");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("must be integers"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace handsight::geometry
