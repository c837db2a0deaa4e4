// The Settings page's commands against what the pipeline then does: camera controls change the
// frames the studio captures exactly as the same source rendered alone with that control; live
// options are taken without a restart (the frame count goes on) and other options restart the
// app (the source starts again); both are said in the reply; saved YAML carries the camera map
// and a runner made from it opens the source with it; bad input gets error replies.
#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "handsight/apps/registry.hpp"
#include "handsight/apps/runner.hpp"
#include "handsight/core/error.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/studio/studio.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace handsight;
using namespace handsight::studio;
using nlohmann::json;

namespace {
const std::string kPattern = "sim:testpattern?frames=-1&width=160&height=120";

std::unique_ptr<Studio> start_studio(const std::string& name, const std::string& app, const std::string& source) {
  const fs::path root = handsight::testing::temp_dir(name);
  fs::remove_all(root);
  fs::create_directories(root / "web");
  std::ofstream(root / "web" / "index.html") << "<html><body>studio</body></html>";
  StudioOptions o;
  o.server.port = 0;
  o.server.web_root = root / "web";
  o.run.app = app;
  o.run.source = source;
  o.out_dir = root / "out";
  return std::make_unique<Studio>(std::move(o));
}

json run(Studio& s, const json& cmd) { return s.execute(cmd.dump()); }

/// A capture of the studio's newest frame: its index, the source's picture and what was shown.
struct Capture {
  int64_t index = -1;
  cv::Mat raw, shown;
};
Capture capture(Studio& s) {
  for (;;) {  // until the pipeline has published a frame
    const json r = run(s, {{"cmd", "capture"}});
    if (r["ok"].get<bool>()) {
      Capture c;
      const std::string path = r["frame"].get<std::string>();
      std::smatch m;
      const std::regex re("-(\\d+)\\.png$");
      EXPECT_TRUE(std::regex_search(path, m, re)) << path;
      c.index = std::stoll(m[1]);
      c.raw = cv::imread(path, cv::IMREAD_COLOR);
      c.shown = cv::imread(r["shown"].get<std::string>(), cv::IMREAD_COLOR);
      return c;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// Frame `index` of `spec` rendered by a source of its own with `exposure` set.
cv::Mat rendered(const std::string& spec, int64_t index, double exposure) {
  auto src = open_source(spec);
  src->set_control("exposure", exposure);
  Frame f;
  for (int64_t i = 0; i <= index; ++i) EXPECT_TRUE(src->read(f));
  return f.color;
}
bool same(const cv::Mat& a, const cv::Mat& b) { return a.size() == b.size() && cv::norm(a, b, cv::NORM_INF) == 0; }

json find_control(const json& list, const std::string& name) {
  for (const auto& c : list)
    if (c["name"] == name) return c;
  return nullptr;
}
json find_option(const json& rows, const std::string& key) {
  for (const auto& r : rows)
    if (r["key"] == key) return r;
  return nullptr;
}

/// Captures until `pred` holds (each capture is also checked by `each`); gives up after many.
template <class Pred>
Capture capture_until(Studio& s, Pred pred) {
  for (int i = 0; i < 1500; ++i) {
    Capture c = capture(s);
    if (pred(c)) return c;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ADD_FAILURE() << "the condition never held";
  return capture(s);
}
}  // namespace

TEST(StudioCameraControls, ListsTheSimulatorsControlsAndExposureChangesTheFrames) {
  auto studio = start_studio("studio_camera", "view", kPattern);
  const json list = run(*studio, {{"cmd", "camera_controls"}});
  ASSERT_TRUE(list["ok"].get<bool>()) << list.dump();
  const json e = find_control(list["controls"], "exposure");
  ASSERT_TRUE(e.is_object()) << list.dump();
  EXPECT_EQ(e["kind"], "range");
  EXPECT_EQ(e["value"].get<double>(), 0.0);
  EXPECT_EQ(e["unit"], "EV");
  ASSERT_TRUE(find_control(list["controls"], "gain").is_object());
  ASSERT_TRUE(find_control(list["controls"], "white_balance").is_object());

  // Before: every captured frame is the source's own rendering at that index.
  const Capture before = capture(*studio);
  EXPECT_TRUE(same(before.raw, rendered(kPattern, before.index, 0))) << "frame " << before.index;

  const json set = run(*studio, {{"cmd", "set_camera_control"}, {"name", "exposure"}, {"value", 1.0}});
  ASSERT_TRUE(set["ok"].get<bool>()) << set.dump();
  EXPECT_EQ(set["value"].get<double>(), 1.0);
  EXPECT_EQ(find_control(set["controls"], "exposure")["value"].get<double>(), 1.0);
  // Frames already in flight still show the old setting; from some frame on, every frame is
  // the source's rendering at +1 EV (and never the old one again).
  const Capture after = capture_until(*studio, [&](const Capture& c) {
    const bool up = same(c.raw, rendered(kPattern, c.index, 1.0));
    EXPECT_TRUE(up || same(c.raw, rendered(kPattern, c.index, 0))) << "frame " << c.index << " is neither";
    return up;
  });
  EXPECT_GT(cv::mean(after.raw)[1], cv::mean(rendered(kPattern, after.index, 0))[1] + 10);
  const Capture later = capture_until(*studio, [&](const Capture& c) { return c.index > after.index; });
  EXPECT_TRUE(same(later.raw, rendered(kPattern, later.index, 1.0))) << "frame " << later.index;

  // A restart of the app on the same source (switch) keeps the setting.
  ASSERT_TRUE(run(*studio, {{"cmd", "switch"}, {"app", "view"}, {"source", kPattern}})["ok"].get<bool>());
  const json again = run(*studio, {{"cmd", "camera_controls"}});
  EXPECT_EQ(find_control(again["controls"], "exposure")["value"].get<double>(), 1.0) << again.dump();
  EXPECT_EQ(again["set"]["exposure"].get<double>(), 1.0);
  studio->stop();
}

TEST(StudioCameraControls, BadInputGetsErrorRepliesAndChangesNothing) {
  auto studio = start_studio("studio_camera_bad", "view", kPattern);
  auto error_of = [&](const json& cmd) {
    const json r = run(*studio, cmd);
    EXPECT_FALSE(r["ok"].get<bool>()) << r.dump();
    return r.value("error", std::string());
  };
  EXPECT_NE(error_of({{"cmd", "set_camera_control"}, {"name", "shutter"}, {"value", 1}}).find("no camera control 'shutter'"),
            std::string::npos);
  EXPECT_NE(error_of({{"cmd", "set_camera_control"}, {"name", "exposure"}, {"value", 9}}).find("exposure must be in [-3, 3]"),
            std::string::npos);
  EXPECT_NE(error_of({{"cmd", "set_camera_control"}, {"name", "exposure"}, {"value", "bright"}}).find("a number"),
            std::string::npos);
  EXPECT_NE(error_of({{"cmd", "set_camera_control"}, {"name", "exposure"}}).find("value"), std::string::npos);
  EXPECT_NE(error_of({{"cmd", "set_camera_control"}, {"value", 1}}).find("name"), std::string::npos);
  EXPECT_NE(error_of({{"cmd", "set_camera_control"}, {"name", 5}, {"value", 1}}).find("must be a string"),
            std::string::npos);
  // Malformed JSON and numbers JSON cannot hold.
  EXPECT_FALSE(studio->execute(R"({"cmd":"set_camera_control","name":"exposure","value":NaN})")["ok"].get<bool>());
  EXPECT_FALSE(studio->execute(R"({"cmd":"set_camera_control","name":"exposure","value":1e999})")["ok"].get<bool>());
  EXPECT_FALSE(studio->execute(R"({"cmd":"set_camera_control","name":)")["ok"].get<bool>());
  const json list = run(*studio, {{"cmd", "camera_controls"}});
  EXPECT_EQ(find_control(list["controls"], "exposure")["value"].get<double>(), 0.0) << "a refused value was kept";
  EXPECT_TRUE(list["set"].empty());
  EXPECT_TRUE(run(*studio, {{"cmd", "hello"}})["ok"].get<bool>());
  studio->stop();
}

TEST(StudioCameraControls, SavedSettingsCarryTheCameraAndARunnerOpensTheSourceWithThem) {
  auto studio = start_studio("studio_camera_save", "view", kPattern);
  ASSERT_TRUE(run(*studio, {{"cmd", "set_camera_control"}, {"name", "exposure"}, {"value", 1.5}})["ok"].get<bool>());
  ASSERT_TRUE(run(*studio, {{"cmd", "set_camera_control"}, {"name", "white_balance"}, {"value", 5000}})["ok"].get<bool>());
  const json saved = run(*studio, {{"cmd", "save_settings"}, {"name", "cam"}});
  ASSERT_TRUE(saved["ok"].get<bool>()) << saved.dump();
  studio->stop();
  const std::string path = saved["path"].get<std::string>();
  std::stringstream text;
  text << std::ifstream(path).rdbuf();
  EXPECT_NE(text.str().find("camera:"), std::string::npos) << text.str();
  // `handsight run view --config FILE` opens the source with those controls.
  const AppSpec* view = find_app("view");
  ASSERT_NE(view, nullptr);
  AppRunner runner(*view, RunSetup{kPattern, Config::load(path), ""});
  const auto controls = runner.source().controls();
  int checked = 0;
  for (const auto& c : controls) {
    if (c.name == "exposure") {
      EXPECT_EQ(c.value, 1.5);
      ++checked;
    }
    if (c.name == "white_balance") {
      EXPECT_EQ(c.value, 5000);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 2);
  // A bad camera map is refused naming the file and the control.
  const fs::path bad = fs::path(path).parent_path() / "bad.yaml";
  std::ofstream(bad) << "%YAML:1.0\n---\ncamera:\n   exposure: 12\n";
  try {
    AppRunner r(*view, RunSetup{kPattern, Config::load(bad.string()), ""});
    FAIL() << "exposure 12 was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("exposure must be in"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

TEST(StudioOptions, LiveOptionsApplyWithoutARestartAndOthersRestartTheApp) {
  auto studio = start_studio("studio_live", "glove", "sim:glove?frames=-1&width=320&height=240");
  const json options = run(*studio, {{"cmd", "options"}});
  EXPECT_TRUE(find_option(options["options"], "annotate")["live"].get<bool>());
  EXPECT_TRUE(find_option(options["options"], "min_colors")["live"].get<bool>());
  EXPECT_FALSE(find_option(options["options"], "background_frames")["live"].get<bool>());
  // The glove draws its annotation over every frame: what is shown differs from the source's.
  const Capture annotated = capture_until(*studio, [](const Capture& c) { return c.index >= 60; });
  EXPECT_FALSE(same(annotated.shown, annotated.raw));

  const json live = run(*studio, {{"cmd", "set"}, {"values", {{"annotate", false}}}});
  ASSERT_TRUE(live["ok"].get<bool>()) << live.dump();
  EXPECT_EQ(live["applied"], "live");
  EXPECT_EQ(find_option(live["options"], "annotate")["current"], "false");
  // Taken by the running app: the frames go on from where they were (a restart would start the
  // source again at frame 0), now unannotated.
  capture_until(*studio, [&](const Capture& c) {
    EXPECT_GE(c.index, annotated.index) << "the source started again: the app was restarted";
    return same(c.shown, c.raw);
  });

  // A bad value for a live key: refused with the table's range, nothing changes.
  const json bad = run(*studio, {{"cmd", "set"}, {"values", {{"min_colors", 1}}}});
  EXPECT_FALSE(bad["ok"].get<bool>());
  EXPECT_NE(bad.value("error", "").find("min_colors must be in [2, "), std::string::npos) << bad.dump();
  EXPECT_FALSE(find_option(run(*studio, {{"cmd", "options"}})["options"], "min_colors")["changed"].get<bool>());

  // A key the app reads only when made: the app restarts, so the source starts from frame 0.
  const Capture late = capture(*studio);
  const json restarted = run(*studio, {{"cmd", "set"}, {"values", {{"background_frames", 0}}}});
  ASSERT_TRUE(restarted["ok"].get<bool>()) << restarted.dump();
  EXPECT_EQ(restarted["applied"], "restarted");
  const Capture fresh = capture_until(*studio, [&](const Capture& c) { return c.index < late.index; });
  // The live change made before is part of the new app's options.
  EXPECT_EQ(find_option(restarted["options"], "annotate")["current"], "false");
  EXPECT_TRUE(same(fresh.shown, fresh.raw));
  // Live and restart keys together: a restart with both.
  const json both = run(*studio, {{"cmd", "set"}, {"values", {{"annotate", true}, {"background_frames", 5}}}});
  ASSERT_TRUE(both["ok"].get<bool>()) << both.dump();
  EXPECT_EQ(both["applied"], "restarted");
  EXPECT_EQ(find_option(both["options"], "annotate")["current"], "true");
  studio->stop();
}
