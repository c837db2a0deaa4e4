// `handsight run ... --tuio / --mouse` as a user runs it: the sinks are opened, named on stderr,
// and behave on an app that emits no touches (view); bad strings are one clear error, exit 1.
#include <gtest/gtest.h>

#include "run_cli.hpp"
#include "tuio_receiver.hpp"

using namespace handsight::testing;

TEST(OutputCli, TuioOnAnAppWithoutTouchesSendsEmptyFramesAndExitsZero) {
  TuioReceiver rx;
  ASSERT_TRUE(rx.ok());
  const auto r = run_cli("run view --source 'sim:testpattern?frames=3' --tuio " + rx.host_port() + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("handsight: tuio -> udp://" + rx.host_port()), std::string::npos) << r.out;
  // Nothing is ever alive: one empty bundle (alive + fseq), then quiet frames are skipped.
  const auto b = rx.next();
  ASSERT_TRUE(b) << "no TUIO bundle arrived";
  EXPECT_TRUE(b->is_bundle);
  EXPECT_TRUE(b->alive.empty());
  EXPECT_EQ(b->fseq, 1);
  EXPECT_FALSE(rx.next(50));
}

TEST(OutputCli, TuioWithoutAValueGoesToTheDefaultPort) {
  const auto r = run_cli("run view --source 'sim:testpattern?frames=1' --tuio -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("handsight: tuio -> udp://127.0.0.1:3333"), std::string::npos) << r.out;
}

TEST(OutputCli, BadTuioAndMouseStringsAreOneClearError) {
  auto r = run_cli("run view --source 'sim:testpattern?frames=1' --tuio nohost: -q");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("tuio 'nohost:'"), std::string::npos) << r.out;
  r = run_cli("run view --source 'sim:testpattern?frames=1' --tuio 127.0.0.1:99999 -q");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("'127.0.0.1:99999'"), std::string::npos) << r.out;
  r = run_cli("run view --source 'sim:testpattern?frames=1' --mouse wayland -q");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("mouse 'wayland': unknown pointer backend"), std::string::npos) << r.out;
  r = run_cli("run view --source 'sim:testpattern?frames=1' --mouse x11::987 -q");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("cannot open display ':987'"), std::string::npos) << r.out;
}
