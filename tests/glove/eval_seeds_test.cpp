// `handsight eval glove --seeds`: many stream seeds in one run, each scored as its own
// single-stream eval would score it, pooled by the frames each one scored.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "handsight/core/error.hpp"
#include "handsight/eval/entries.hpp"

using namespace handsight;

namespace {

const RunEntry& glove_eval() {
  for (const auto& e : eval_entries())
    if (e.name == "glove") return e;
  throw std::runtime_error("no eval glove entry");
}

RunOptions short_run() {
  RunOptions o;
  o.frames = 60;
  o.progress = false;
  return o;
}

}  // namespace

TEST(EvalSeeds, ParsesRangesAndListsInTheOrderGivenEachSeedOnce) {
  EXPECT_EQ(parse_seed_list("1-4"), (std::vector<uint64_t>{1, 2, 3, 4}));
  EXPECT_EQ(parse_seed_list("2,4,9"), (std::vector<uint64_t>{2, 4, 9}));
  EXPECT_EQ(parse_seed_list("9,1-3,2"), (std::vector<uint64_t>{9, 1, 2, 3}));
  EXPECT_EQ(parse_seed_list("7-7"), (std::vector<uint64_t>{7}));
  EXPECT_EQ(parse_seed_list("0"), (std::vector<uint64_t>{0}));
}

TEST(EvalSeeds, RefusesBadRangesNamingThePart) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"", "empty"},         {"3-1", "backwards"}, {"a", "'a'"},          {"1,,2", "empty item"},
      {"-3", "'-3'"},        {"1-", "'1-'"},       {"1-2-3", "'1-2-3'"}, {"1-20000", "more than"},
      {"1,x-4", "'x-4'"},    {"2.5", "'2.5'"},
  };
  for (const auto& [text, want] : bad) {
    try {
      parse_seed_list(text);
      ADD_FAILURE() << "'" << text << "' was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << text << ": " << e.what();
    }
  }
}

TEST(EvalSeeds, EachSeedScoresAsItsOwnStreamAndThePoolWeighsByFrames) {
  // The oracle: the single-stream eval of each seed. Two jobs at once give the same figures.
  const RunEntry& eval = glove_eval();
  RunOptions many = short_run();
  many.seeds = "3,1";
  many.jobs = 2;
  const auto pooled = eval.run(many);
  ASSERT_EQ(pooled["per_seed"].size(), 2u);
  double correct = 0, scored = 0, lowest = 1;
  for (size_t i = 0; i < 2; ++i) {
    const auto& got = pooled["per_seed"][i];
    RunOptions one = short_run();
    one.seed = i == 0 ? 3 : 1;
    EXPECT_EQ(got["seed"].get<uint64_t>(), one.seed);
    const auto alone = eval.run(one);
    EXPECT_DOUBLE_EQ(got["top1_accuracy"].get<double>(), alone["top1_accuracy"].get<double>()) << one.seed;
    EXPECT_DOUBLE_EQ(got["position_error_px"].get<double>(), alone["position_error_px"].get<double>());
    EXPECT_DOUBLE_EQ(got["rotation_accuracy"].get<double>(), alone["rotation_accuracy"].get<double>());
    const double n = alone["frames_scored"].get<double>();
    correct += alone["top1_accuracy"].get<double>() * n;
    scored += n;
    lowest = std::min(lowest, alone["top1_accuracy"].get<double>());
  }
  EXPECT_NEAR(pooled["top1_pooled"].get<double>(), correct / scored, 1e-12);
  EXPECT_DOUBLE_EQ(pooled["top1_min"].get<double>(), lowest);
  EXPECT_NEAR(pooled["top1_mean"].get<double>(),
              (pooled["per_seed"][0]["top1_accuracy"].get<double>() + pooled["per_seed"][1]["top1_accuracy"].get<double>()) / 2,
              1e-12);
  EXPECT_TRUE(pooled.contains("position_error_px_median"));
  EXPECT_TRUE(pooled.contains("rotation_accuracy_mean"));
}

TEST(EvalSeeds, RefusesASourceWithItsOwnSeedOrNotTheGloveScene) {
  const RunEntry& eval = glove_eval();
  RunOptions o = short_run();
  o.seeds = "1,2";
  o.source = "sim:glove?seed=4";
  EXPECT_THROW(eval.run(o), InputError);
  o.source = "sim:desk";
  EXPECT_THROW(eval.run(o), InputError);
}

TEST(EvalSeeds, TheCliRefusesABadRangeWithAClearMessage) {
  const std::string cmd = std::string(HANDSIGHT_CLI) + " eval glove -q --seeds 5-2 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = ::pclose(p);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("runs backwards"), std::string::npos) << out;
  EXPECT_EQ(out.find("terminate"), std::string::npos) << out;
}
