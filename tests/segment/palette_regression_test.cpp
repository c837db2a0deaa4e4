// Inputs the palette fuzz target (fuzz/palette.cpp) found; kept in fuzz/corpus/palette/. Each
// must be an InputError naming the file, never an escaped std:: exception.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "handsight/core/error.hpp"
#include "handsight/segment/palette.hpp"
#include "source_dir.hpp"

namespace handsight {
namespace {

TEST(PaletteRegression, ABadLengthInsideTheYamlIsAnInputError) {
  // crash-b9dac2eb: OpenCV's FileStorage threw std::length_error (basic_string::_M_create) out
  // of Palette::load, which caught cv::Exception only.
  const std::string path =
      (std::filesystem::path(handsight_test_source_dir()) / "fuzz/corpus/palette/regression-b9dac2eb.yaml").string();
  try {
    Palette::load(path);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace handsight
