#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "handsight/core/config.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/stats.hpp"
#include "expect_input_error.hpp"

using namespace handsight;
namespace fs = std::filesystem;

namespace {
fs::path write_tmp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p;
}
}  // namespace

TEST(Config, ReadsTypedValuesAndOverridesWin) {
  const auto p = write_tmp("hs_cfg_ok.yaml", "%YAML:1.0\n---\nmin_area: 50\nratio: 0.5\nname: fist\nflag: 1\n");
  Config c = Config::load(p.string());
  EXPECT_EQ(c.get("min_area", 0), 50);
  EXPECT_DOUBLE_EQ(c.get("ratio", 0.0), 0.5);
  EXPECT_EQ(c.get("name", "x"), "fist");
  EXPECT_TRUE(c.get("flag", false));
  EXPECT_EQ(c.get("missing", 7), 7);
  c.set_override("min_area=80");
  EXPECT_EQ(c.get("min_area", 0), 80);
}

TEST(Config, ErrorsNameTheFileAndTheKey) {
  EXPECT_THROW(Config::load("/nonexistent/handsight.yaml"), InputError);
  const auto bad = write_tmp("hs_cfg_bad.yaml", "%YAML:1.0\n---\nkey: [1, 2\n  : : :\n");
  expect_input_error([&] { Config::load(bad.string()); }, {"hs_cfg_bad.yaml"}, "malformed YAML");
  const auto p = write_tmp("hs_cfg_types.yaml", "%YAML:1.0\n---\nmin_area: fifty\n");
  Config c = Config::load(p.string());
  expect_input_error([&] { (void)c.get("min_area", 0); }, {"min_area"});
  Config o;
  EXPECT_THROW(o.set_override("novalue"), InputError);
  o.set_override("n=abc");
  EXPECT_THROW(o.get("n", 1), InputError);
}

TEST(Fs, AtomicWriteLeavesNoTemporaryAndReplacesWhole) {
  const fs::path dir = fs::temp_directory_path() / "hs_fs_test";
  fs::remove_all(dir);
  write_file_atomic(dir / "a.txt", "first");
  write_file_atomic(dir / "a.txt", "second");
  EXPECT_EQ(read_file(dir / "a.txt"), "second");
  size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir)) (void)e, ++n;
  EXPECT_EQ(n, 1u);
  EXPECT_THROW(read_file(dir / "missing.txt"), InputError);
  fs::remove_all(dir);
}

TEST(Stats, QuantilesMatchTheDefinition) {
  EXPECT_DOUBLE_EQ(median({3, 1, 2}), 2);
  EXPECT_DOUBLE_EQ(median({4, 1, 2, 3}), 2.5);
  EXPECT_DOUBLE_EQ(quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9.1);
  EXPECT_DOUBLE_EQ(quantile({}, 0.5), 0);
  EXPECT_NEAR(stddev({2, 4, 4, 4, 5, 5, 7, 9}), 2.138, 1e-3);
}

TEST(Config, JsonConfigsLoadAndMalformedJsonIsNamed) {
  const auto ok = write_tmp("hs_cfg_ok.json", "{\"min_area\": 60, \"name\": \"ok\"}");
  Config c = Config::load(ok.string());
  EXPECT_EQ(c.get("min_area", 0), 60);
  EXPECT_EQ(c.get("name", ""), "ok");
  const auto bad = write_tmp("hs_cfg_bad.json", "{\"min_area\": 60, \"name\": ");
  expect_input_error([&] { Config::load(bad.string()); }, {"hs_cfg_bad.json"}, "malformed JSON");
}
