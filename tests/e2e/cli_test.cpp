// The handsight program as a user runs it: exit codes, messages, files left behind.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace fs = std::filesystem;

namespace {
struct Result {
  int code;
  std::string out;  // stdout + stderr
};

Result run(const std::string& args) {
  const std::string cmd = std::string(HANDSIGHT_CLI) + " " + args + " 2>&1";
  Result r{-1, ""};
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("handsight_e2e_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

size_t files_in(const fs::path& d) {
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(d)) n += e.is_regular_file();
  return n;
}
}  // namespace

TEST(Cli, HelpExplainsEveryCommand) {
  const auto r = run("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"run", "sim", "eval", "bench", "calibrate", "studio", "demo"})
    EXPECT_NE(r.out.find(c), std::string::npos) << c;
  EXPECT_EQ(run("run --help").code, 0);
}

TEST(Cli, ViewReportsEveryFrame) {
  const auto d = fresh("view");
  const auto r = run("run view --source 'sim:testpattern?frames=7' --events file:" + (d / "ev.jsonl").string() +
                     " --video " + (d / "v.avi").string() + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(d / "ev.jsonl");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) n += line.find("\"type\":\"frame\"") != std::string::npos;
  EXPECT_EQ(n, 7);
  EXPECT_TRUE(fs::exists(d / "v.avi"));
  EXPECT_NE(r.out.find("7 frames processed"), std::string::npos) << r.out;
}

TEST(Cli, UnknownAppOrSourceIsOneClearErrorAndNonZeroExit) {
  auto r = run("run nosuchapp --source sim:testpattern");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("unknown app 'nosuchapp'"), std::string::npos) << r.out;
  r = run("run view --source webcam:0");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("unknown scheme 'webcam'"), std::string::npos) << r.out;
  r = run("run view --source camera:42");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("camera 42"), std::string::npos) << r.out;
}

TEST(Cli, CorruptInputMidRunLeavesNoCompleteLookingOutput) {
  // A stereo pair whose right view changes size at its fourth image cannot go on: the run
  // fails mid-way and leaves nothing that looks complete.
  const auto d = fresh("corrupt");
  const auto left = d / "l", right = d / "r";
  fs::create_directories(left);
  fs::create_directories(right);
  for (int i = 0; i < 5; ++i) {
    char n[32];
    std::snprintf(n, sizeof n, "f%02d.jpg", i);
    fs::copy_file("/usr/share/doc/opencv-doc/examples/data/left01.jpg", left / n);
    fs::copy_file(i == 3 ? "/usr/share/doc/opencv-doc/examples/data/LinuxLogo.jpg"
                         : "/usr/share/doc/opencv-doc/examples/data/left01.jpg",
                  right / n);
  }
  const auto out = d / "out";
  const auto r = run("run view --source stereo:images:" + left.string() + ",images:" + right.string() +
                     " --events file:" + (out / "ev.jsonl").string() + " --video " + (out / "v.avi").string() + " -q");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("differ in size"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "ev.jsonl"));
  EXPECT_FALSE(fs::exists(out / "v.avi"));
  EXPECT_EQ(fs::exists(out) ? files_in(out) : 0u, 0u);
}

TEST(Cli, ACorruptImageMidRunIsSkippedWarnedAndCounted) {
  // Issue 17: a corrupt fourth image is a warning, not the end of the run.
  const auto d = fresh("corrupt_skip");
  const auto imgs = d / "imgs";
  fs::create_directories(imgs);
  for (int i = 0; i < 5; ++i) {
    char n[32];
    std::snprintf(n, sizeof n, "f%02d.png", i);
    std::system(("cp /usr/share/doc/opencv-doc/examples/data/left01.jpg " + (imgs / n).string() + ".jpg").c_str());
  }
  std::ofstream(imgs / "f03.png.jpg") << "garbage";
  const auto out = d / "out";
  const auto r = run("run view --source images:" + imgs.string() + " --events file:" + (out / "ev.jsonl").string() +
                     " --video " + (out / "v.avi").string() + " -q");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("4 frames processed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("source warnings 1 (image_corrupt 1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("f03.png.jpg"), std::string::npos) << r.out;  // the log line names it
  std::ifstream in(out / "ev.jsonl");
  const std::string events((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(events.find("\"label\":\"image_corrupt\""), std::string::npos) << events;
  EXPECT_TRUE(fs::exists(out / "v.avi"));
}

TEST(Cli, MalformedConfigIsNamed) {
  const auto d = fresh("cfg");
  std::ofstream(d / "bad.yaml") << "%YAML:1.0\n---\na: [1, 2\n";
  const auto r = run("run view --config " + (d / "bad.yaml").string() + " --source sim:testpattern");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("bad.yaml"), std::string::npos) << r.out;
  const auto m = run("run view --config /no/such.yaml");
  EXPECT_EQ(m.code, 1);
  EXPECT_NE(m.out.find("/no/such.yaml"), std::string::npos);
}

TEST(Cli, BadFlagsAreRejectedByTheParser) {
  EXPECT_NE(run("run view --frames many").code, 0);
  EXPECT_NE(run("frobnicate").code, 0);
  EXPECT_NE(run("--log shouty run view").code, 0);
}

TEST(Cli, SimWritesAFolderAUserCanLookAt) {
  const auto d = fresh("sim");
  const auto r = run("sim testpattern -n 3 --out " + d.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(d / "frame_000002.png"));
  EXPECT_TRUE(fs::exists(d / "camera.yaml"));
  std::ifstream in(d / "truth.jsonl");
  std::string l;
  int n = 0;
  while (std::getline(in, l)) ++n;
  EXPECT_EQ(n, 3);
  EXPECT_EQ(run("sim nosuchscene --out " + d.string()).code, 1);
}
