#include <gtest/gtest.h>

#include "handsight/core/error.hpp"
#include "handsight/core/source.hpp"
#include "handsight/io/camera.hpp"
#include "handsight/io/file_sources.hpp"
#include "handsight/io/sources.hpp"
#include "test_files.hpp"

using namespace handsight;
using namespace handsight::testing;

TEST(SourceSpec, ParsesSchemeArgAndOptions) {
  auto s = SourceSpec::parse("camera:0?width=1280&height=720");
  EXPECT_EQ(s.scheme, "camera");
  EXPECT_EQ(s.arg, "0");
  EXPECT_EQ(s.option("width", ""), "1280");
  EXPECT_DOUBLE_EQ(s.option_number("height", 0), 720);
  auto st = SourceSpec::parse("stereo:images:/a?fps=5,images:/b");
  EXPECT_EQ(st.arg, "images:/a?fps=5,images:/b");  // a pair's parts keep their own options
  EXPECT_THROW(SourceSpec::parse(""), InputError);
  EXPECT_THROW(SourceSpec::parse("nocolon"), InputError);
  EXPECT_THROW(SourceSpec::parse("sim:x?novalue"), InputError);
  EXPECT_THROW(SourceSpec::parse("sim:x?fps=fast").option_number("fps", 1), InputError);
}

TEST(Sources, ImagesAreReadInSortedOrderWithTimestamps) {
  const auto d = fresh_dir("images");
  write_images(d, 5);
  write_garbage(d / "notes.txt");  // not an image extension: ignored
  auto src = open_source("images:" + d.string() + "?fps=10");
  EXPECT_EQ(src->info().frame_count, 5);
  Frame f;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(src->read(f));
    EXPECT_EQ(f.index, i);
    EXPECT_DOUBLE_EQ(f.timestamp, i / 10.0);
    EXPECT_EQ(f.kind, FrameKind::Color);
    EXPECT_EQ(cv::norm(f.color, pattern(i), cv::NORM_INF), 0.0);  // PNG is lossless
  }
  EXPECT_FALSE(src->read(f));
}

TEST(Sources, VideoFramesDecodeInOrder) {
  const auto d = fresh_dir("video");
  const auto p = write_video(d, 12);
  auto src = open_source("video:" + p.string());
  Frame f;
  int n = 0;
  while (src->read(f)) {
    EXPECT_EQ(f.index, n);
    EXPECT_EQ(f.color.size(), cv::Size(64, 48));
    EXPECT_LT(cv::norm(cv::mean(f.color) - cv::mean(pattern(n))), 6.0);  // MJPG is lossy
    ++n;
  }
  EXPECT_EQ(n, 12);
}

TEST(Sources, StereoPairsTwoSourcesFrameByFrame) {
  const auto l = fresh_dir("stereo_l"), r = fresh_dir("stereo_r");
  write_images(l, 3);
  write_images(r, 4);  // one extra on the right: the pair ends with the shorter side
  auto src = open_source("stereo:images:" + l.string() + ",images:" + r.string());
  Frame f;
  int n = 0;
  while (src->read(f)) {
    EXPECT_EQ(f.kind, FrameKind::Stereo);
    EXPECT_FALSE(f.right.empty());
    EXPECT_EQ(cv::norm(f.right, pattern(n), cv::NORM_INF), 0.0);
    ++n;
  }
  EXPECT_EQ(n, 3);
}

TEST(Sources, DepthReadsSixteenBitMillimetresAndRegisteredColour) {
  const auto d = fresh_dir("depth");
  for (int i = 0; i < 3; ++i) {
    cv::Mat depth(48, 64, CV_16UC1, cv::Scalar(800 + i));
    depth.at<uint16_t>(5, 7) = 0;  // a hole
    char n[64];
    std::snprintf(n, sizeof n, "frame_%03d_depth.png", i);
    cv::imwrite((d / n).string(), depth);
    std::snprintf(n, sizeof n, "frame_%03d_color.png", i);
    cv::imwrite((d / n).string(), pattern(i));
  }
  auto src = open_source("depth:" + d.string());
  Frame f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(src->read(f));
    EXPECT_EQ(f.kind, FrameKind::Depth);
    ASSERT_EQ(f.depth.type(), CV_16UC1);
    EXPECT_EQ(f.depth.at<uint16_t>(0, 0), 800 + i);
    EXPECT_EQ(f.depth.at<uint16_t>(5, 7), 0);
    ASSERT_FALSE(f.color.empty());
    EXPECT_EQ(cv::norm(f.color, pattern(i), cv::NORM_INF), 0.0);
  }
  EXPECT_FALSE(src->read(f));
}

TEST(Sources, SimIsDeterministic) {
  auto a = open_source("sim:testpattern?frames=5&seed=3");
  auto b = open_source("sim:testpattern?frames=5&seed=3");
  Frame fa, fb;
  int n = 0;
  while (a->read(fa)) {
    ASSERT_TRUE(b->read(fb));
    EXPECT_EQ(cv::norm(fa.color, fb.color, cv::NORM_INF), 0.0);
    EXPECT_EQ(fa.truth, fb.truth);
    ++n;
  }
  EXPECT_EQ(n, 5);
}

// ---- bad input: one clear error naming the thing, never a crash ----

namespace {
template <class E>
std::string error_of(const std::string& spec) {
  try {
    auto s = open_source(spec);
    Frame f;
    while (s->read(f)) {
    }
  } catch (const E& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(SourceErrors, UnknownSchemeListsTheKnownOnes) {
  const auto msg = error_of<InputError>("webcam:0");
  EXPECT_NE(msg.find("unknown scheme 'webcam'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("camera"), std::string::npos);
}

TEST(SourceErrors, MissingFilesAndFoldersAreNamed) {
  EXPECT_NE(error_of<InputError>("video:/no/such/clip.avi").find("/no/such/clip.avi"), std::string::npos);
  EXPECT_NE(error_of<InputError>("images:/no/such/dir").find("does not exist"), std::string::npos);
  EXPECT_NE(error_of<InputError>("depth:/no/such/dir").find("/no/such/dir"), std::string::npos);
  const auto empty = fresh_dir("empty");
  EXPECT_NE(error_of<SourceError>("images:" + empty.string()).find("no image files"), std::string::npos);
}

TEST(SourceErrors, CorruptImagesAndVideosAreNamed) {
  const auto d = fresh_dir("corrupt");
  write_images(d, 2);
  write_garbage(d / "img_000.png");  // a corrupt first image (a later one is skipped: faults_test)
  const auto msg = error_of<SourceError>("images:" + d.string());
  EXPECT_NE(msg.find("img_000.png"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cannot be decoded"), std::string::npos);
  write_garbage(d / "bad.avi");
  EXPECT_NE(error_of<SourceError>("video:" + (d / "bad.avi").string()).find("bad.avi"), std::string::npos);
}

TEST(SourceErrors, DepthMustBeSixteenBit) {
  const auto d = fresh_dir("depth8");
  cv::imwrite((d / "a_depth.png").string(), cv::Mat(8, 8, CV_8UC1, cv::Scalar(3)));
  EXPECT_NE(error_of<SourceError>("depth:" + d.string()).find("16-bit"), std::string::npos);
}

TEST(SourceErrors, StereoNeedsTwoSourcesOfOneSize) {
  EXPECT_NE(error_of<InputError>("stereo:images:/a").find("LEFT,RIGHT"), std::string::npos);
  const auto l = fresh_dir("st_l"), r = fresh_dir("st_r");
  write_images(l, 1);
  cv::imwrite((r / "x.png").string(), cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(1)));
  EXPECT_NE(error_of<SourceError>("stereo:images:" + l.string() + ",images:" + r.string()).find("differ in size"),
            std::string::npos);
}

TEST(SourceErrors, ACameraThatIsNotThereSaysSo) {
  // No machine here has /dev/video42.
  const auto msg = error_of<SourceError>("camera:42");
  EXPECT_NE(msg.find("camera 42"), std::string::npos) << msg;
  EXPECT_NE(error_of<InputError>("camera:front").find("device number"), std::string::npos);
}

TEST(SourceErrors, SimRejectsBadOptions) {
  EXPECT_NE(error_of<InputError>("sim:nosuchscene").find("unknown scene"), std::string::npos);
  EXPECT_FALSE(error_of<InputError>("sim:testpattern?width=-5").empty());
  EXPECT_FALSE(error_of<InputError>("sim:testpattern?frames=0").empty());
}

TEST(CameraSettings, RoundTripThroughYamlAndRejectMalformed) {
  const auto d = fresh_dir("camset");
  CameraSettings s;
  s.width = 1280;
  s.height = 720;
  s.exposure = 150;
  s.white_balance = 5000;
  s.flip_horizontal = true;
  s.save((d / "cam.yaml").string());
  const auto back = CameraSettings::load((d / "cam.yaml").string());
  EXPECT_EQ(back.width, 1280);
  EXPECT_EQ(back.height, 720);
  EXPECT_DOUBLE_EQ(back.exposure, 150);
  EXPECT_DOUBLE_EQ(back.white_balance, 5000);
  EXPECT_FALSE(back.auto_white_balance);  // off by default, as the seeds need
  EXPECT_TRUE(back.flip_horizontal);
  std::ofstream(d / "bad.yaml") << "%YAML:1.0\n---\nwidth: wide\n";
  EXPECT_THROW(CameraSettings::load((d / "bad.yaml").string()), InputError);
  std::ofstream(d / "worse.yaml") << "{{{{ not yaml";
  EXPECT_THROW(CameraSettings::load((d / "worse.yaml").string()), InputError);
}

TEST(KinectSource, NoDeviceOrABadNumberIsAClearErrorNeverACrash) {
  // This machine has no Kinect: with libfreenect built in, opening it says so in words (a
  // SourceError naming the device); without it, the scheme says how to get it (InputError).
  bool listed = false;
  for (const auto& s : source_schemes()) listed = listed || s.scheme == "kinect";
  EXPECT_TRUE(listed);
  try {
    open_source("kinect:0");
    ADD_FAILURE() << "a Kinect opened on a machine without one";
  } catch (const SourceError& e) {
    EXPECT_TRUE(kinect_support_built());
    EXPECT_NE(std::string(e.what()).find("kinect:0"), std::string::npos) << e.what();
  } catch (const InputError& e) {
    EXPECT_FALSE(kinect_support_built());
    EXPECT_NE(std::string(e.what()).find("libfreenect-dev"), std::string::npos) << e.what();
  }
  if (kinect_support_built()) {
    EXPECT_THROW(open_source("kinect:abc"), InputError);
    EXPECT_THROW(open_source("kinect:-1"), InputError);
  }
}
