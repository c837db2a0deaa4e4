// The control channel: routing by command key, one reply per line, errors for bad lines.
#include <gtest/gtest.h>

#include <thread>

#include "handsight/core/control.hpp"
#include "handsight/core/error.hpp"

namespace handsight {
namespace {

TEST(ControlChannel, RoutesACommandToTheHandlerOfItsKey) {
  ControlChannel ch;
  ch.add_handler("haptic", [](const nlohmann::json& c, const std::string&) {
    return nlohmann::json{{"ack", "haptic"}, {"effect", c["haptic"]}};
  });
  ch.add_handler("click", [](const nlohmann::json&, const std::string&) { return nlohmann::json{{"ack", "click"}}; });
  EXPECT_EQ(nlohmann::json::parse(ch.handle(R"({"haptic":"pulse","duration":0.1})"))["effect"], "pulse");
  EXPECT_EQ(nlohmann::json::parse(ch.handle(R"({"click":1})"))["ack"], "click");
  EXPECT_EQ(ch.commands(), (std::vector<std::string>{"click", "haptic"}));
}

TEST(ControlChannel, BadLinesGetAnErrorReplyAndNeverThrow) {
  ControlChannel ch;
  ch.add_handler("boom", [](const nlohmann::json&, const std::string&) -> nlohmann::json { throw InputError("no"); });
  for (const char* line : {"", "not json", "[1,2]", "42", R"({"unknown":1})", R"({"boom":1})", "{\"x\":\xff}"}) {
    std::string reply;
    ASSERT_NO_THROW(reply = ch.handle(line)) << line;
    const auto j = nlohmann::json::parse(reply);
    EXPECT_EQ(j["ok"], false) << line;
    EXPECT_FALSE(j["error"].get<std::string>().empty()) << line;
  }
  EXPECT_EQ(nlohmann::json::parse(ch.handle(R"({"boom":1})"))["ack"], "boom");
}

TEST(ControlChannel, IsSafeToCallFromManyThreads) {
  ControlChannel ch;
  int calls = 0;  // guarded by the channel: handlers are serialised
  ch.add_handler("n", [&](const nlohmann::json&, const std::string&) { return nlohmann::json{{"n", ++calls}}; });
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 250; ++i) ch.handle(R"({"n":0})");
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(calls, 1000);
}

}  // namespace
}  // namespace handsight
