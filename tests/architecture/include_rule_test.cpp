// The include-layer rule of docs/architecture.md holds on the whole tree, and the checker
// finds planted violations in a small tree of its own.
#include <unistd.h>

#include <gtest/gtest.h>

#include "../support/source_dir.hpp"
#include "include_rule.hpp"

namespace fs = std::filesystem;
using include_rule::check_tree;
using include_rule::parse_layers;
using include_rule::read_text;
using Lines = std::vector<std::string>;

namespace {

std::string joined(const Lines& lines) {
  std::string s;
  for (const auto& l : lines) s += "  " + l + "\n";
  return s;
}

/// A scratch source tree, removed at the end of the test.
class Tree {
 public:
  Tree() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    root_ = fs::temp_directory_path() / ("handsight_include_rule_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  ~Tree() { fs::remove_all(root_); }
  void write(const std::string& relative, const std::string& text) const {
    fs::create_directories((root_ / relative).parent_path());
    std::ofstream(root_ / relative, std::ios::binary) << text;
  }
  const fs::path& root() const { return root_; }

 private:
  fs::path root_;
};

const char* kSmallLayers =
    "# Layers\n"
    "\n"
    "```layers\n"
    "core:\n"
    "sim: core   # the simulator is a source\n"
    "apps: core\n"
    "cli: *\n"
    "```\n";

/// A tree that follows kSmallLayers: each module includes itself and what it may.
void write_clean_tree(const Tree& t) {
  t.write("docs/architecture.md", kSmallLayers);
  t.write("include/handsight/core/frame.hpp", "#pragma once\n#include <vector>\n");
  t.write("include/handsight/sim/hand.hpp", "#pragma once\n#include \"handsight/core/frame.hpp\"\n");
  t.write("include/handsight/apps/glove.hpp", "#pragma once\n#include <handsight/core/frame.hpp>\n");
  t.write("src/core/x.cpp", "#include \"handsight/core/frame.hpp\"\n\n#include <opencv2/core.hpp>\n");
  t.write("src/sim/util.hpp", "#pragma once\n#include \"handsight/core/frame.hpp\"\n");
  t.write("src/sim/scene.cpp", "#include \"util.hpp\"\n#include \"handsight/sim/hand.hpp\"\n");
  t.write("src/apps/y.cpp",
          "// the glove app\n#include \"handsight/apps/glove.hpp\"\n#include \"handsight/core/frame.hpp\"\n");
  t.write("src/cli/main.cpp",
          "#include \"handsight/apps/glove.hpp\"\n#include \"handsight/sim/hand.hpp\"\n#include \"../sim/util.hpp\"\n");
}

Lines check(const Tree& t) { return check_tree(t.root(), parse_layers(read_text(t.root() / "docs/architecture.md"))); }

}  // namespace

// The real tree against the real rule. This fails, listing each breach, while any module
// includes what docs/architecture.md does not allow it: fix the include (or, when the
// architecture itself changes, the layers block), never this test.
TEST(IncludeRule, TreeFollowsDocsArchitecture) {
  const fs::path root = handsight_test_source_dir();
  const auto layers = parse_layers(read_text(root / "docs/architecture.md"));
  const Lines violations = check_tree(root, layers);
  EXPECT_TRUE(violations.empty()) << violations.size() << " include(s) break the rule of docs/architecture.md:\n"
                                  << joined(violations);
}

TEST(IncludeRule, DocsListEveryModuleWithItsRule) {
  const auto layers = parse_layers(read_text(fs::path(handsight_test_source_dir()) / "docs/architecture.md"));
  for (const char* m : {"core", "geometry", "segment", "track", "ik", "recognise", "output", "blobs", "sim", "io",
                        "apps", "eval", "cli", "studio", "reference", "bench", "tests"})
    EXPECT_TRUE(layers.count(m)) << m;
  EXPECT_TRUE(layers.at("core").empty());
  EXPECT_EQ(layers.at("sim"), (std::set<std::string>{"core", "geometry"}));
  EXPECT_FALSE(layers.at("apps").count("sim"));
  EXPECT_TRUE(layers.at("cli").count("*"));
}

TEST(IncludeRule, CleanTreeReportsNothing) {
  Tree t;
  write_clean_tree(t);
  EXPECT_EQ(check(t), Lines{});
}

TEST(IncludeRule, ReportsPlantedViolations) {
  Tree t;
  write_clean_tree(t);
  t.write("src/core/x.cpp", "#include \"handsight/core/frame.hpp\"\n#include \"handsight/apps/glove.hpp\"\n");
  t.write("src/apps/y.cpp",
          "#include \"handsight/apps/glove.hpp\"\n\n#include \"handsight/core/frame.hpp\"\n"
          "#include \"handsight/sim/hand.hpp\"\n");
  EXPECT_EQ(check(t),
            (Lines{
                "src/apps/y.cpp:4: module apps may not include module sim (#include \"handsight/sim/hand.hpp\")",
                "src/core/x.cpp:2: module core may not include module apps (#include \"handsight/apps/glove.hpp\")",
            }));
}

TEST(IncludeRule, FollowsRelativeIncludesAndAngleBrackets) {
  Tree t;
  write_clean_tree(t);
  t.write("src/apps/z.cpp",
          "  #  include \"../sim/util.hpp\"\n#include <handsight/sim/hand.hpp>\n#include \"nowhere.hpp\"\n");
  t.write("include/handsight/core/bad.hpp", "#pragma once\n#include \"../sim/hand.hpp\"\n");
  EXPECT_EQ(check(t),
            (Lines{
                "include/handsight/core/bad.hpp:2: module core may not include module sim (#include "
                "\"../sim/hand.hpp\")",
                "src/apps/z.cpp:1: module apps may not include module sim (#include \"../sim/util.hpp\")",
                "src/apps/z.cpp:2: module apps may not include module sim (#include <handsight/sim/hand.hpp>)",
            }));
}

TEST(IncludeRule, ModuleMissingFromTheRuleIsReported) {
  Tree t;
  write_clean_tree(t);
  t.write("src/track/kalman.cpp", "#include \"handsight/core/frame.hpp\"\n");
  EXPECT_EQ(check(t), Lines{"src/track: module track is not in the layers block of docs/architecture.md"});
}

TEST(IncludeRule, MalformedLayersBlockIsAnError) {
  EXPECT_THROW(parse_layers("# no block here\n"), std::runtime_error);
  EXPECT_THROW(parse_layers("```layers\ncore:\n"), std::runtime_error);                       // not closed
  EXPECT_THROW(parse_layers("```layers\ncore\n```\n"), std::runtime_error);                   // no ':'
  EXPECT_THROW(parse_layers("```layers\ncore:\napps: core sim\n```\n"), std::runtime_error);  // sim not listed
  EXPECT_THROW(parse_layers("```layers\ncore:\ncore:\n```\n"), std::runtime_error);           // twice
  const auto layers = parse_layers("text\n```layers\ncore:\n  apps: core  # comment\n```\n```layers\nx:\n```\n");
  EXPECT_EQ(layers.size(), 2u);
  EXPECT_EQ(layers.at("apps"), std::set<std::string>{"core"});
}
