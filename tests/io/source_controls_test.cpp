// Source controls outside the simulator: check_control's rules, sources without controls
// refusing every name, and a camera that is not there failing clearly before any control.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "handsight/core/error.hpp"
#include "handsight/core/source.hpp"
#include "handsight/io/sources.hpp"
#include "test_files.hpp"

using namespace handsight;
using namespace handsight::testing;

namespace {
std::string error_text(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
const std::vector<SourceControl> kList = {
    {"gain", "Gain", SourceControl::Kind::Range, 0, 100, 1, 10, 10, ""},
    {"auto_exposure", "Auto exposure", SourceControl::Kind::Toggle, 0, 1, 1, 1, 1, ""},
    {"white_balance", "White balance", SourceControl::Kind::Range, 2800, 6500, 100, 4600, 4600, "K"},
};
}  // namespace

TEST(CheckControl, TakesValuesInRangeAndNamesEveryRefusal) {
  EXPECT_EQ(check_control(kList, "gain", 0, "cam").name, "gain");
  EXPECT_EQ(check_control(kList, "gain", 100, "cam").name, "gain");
  EXPECT_EQ(check_control(kList, "auto_exposure", 0, "cam").kind, SourceControl::Kind::Toggle);
  const std::string unknown = error_text([] { check_control(kList, "iso", 1, "cam"); });
  EXPECT_NE(unknown.find("cam: no camera control 'iso' (controls: gain, auto_exposure, white_balance)"),
            std::string::npos)
      << unknown;
  EXPECT_NE(error_text([] { check_control(kList, "gain", 101, "cam"); }).find("gain must be in [0, 100], got 101"),
            std::string::npos);
  EXPECT_NE(error_text([] { check_control(kList, "white_balance", 2000, "cam"); }).find("[2800, 6500] K"),
            std::string::npos);
  EXPECT_NE(error_text([] { check_control(kList, "gain", std::nan(""), "cam"); }).find("finite"), std::string::npos);
  EXPECT_NE(error_text([] { check_control(kList, "auto_exposure", 0.5, "cam"); }).find("on (1) or off (0)"),
            std::string::npos);
}

TEST(SourceControls, AFileSourceHasNoneAndRefusesEveryName) {
  const auto dir = fresh_dir("controls_images");
  write_images(dir, 2);
  auto src = open_source("images:" + dir.string());
  EXPECT_TRUE(src->controls().empty());
  const std::string e = error_text([&] { src->set_control("exposure", 1); });
  EXPECT_NE(e.find("no camera control 'exposure' (this source has none)"), std::string::npos) << e;
}

TEST(SourceControls, AMissingCameraFailsAtOpenNamingTheDevice) {
  // The machine has no camera: the camera path (and a stereo pair of cameras) fails before any
  // control is asked for, saying which device is missing.
  try {
    open_source("camera:57");
    FAIL() << "camera:57 opened";
  } catch (const SourceError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/video57 does not exist"), std::string::npos) << e.what();
  }
  try {
    open_source("stereo:camera:58,camera:59");
    FAIL() << "a stereo pair of missing cameras opened";
  } catch (const SourceError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/video58"), std::string::npos) << e.what();
  }
}
