// The audio-device haptic player: the SampleQueue against hand-computed sequences (and a
// producer/consumer run whose output must be the input in order), and DevicePlayer through
// PortAudio on a software ALSA device this test defines (a `file` PCM over ALSA's `null` PCM,
// so it needs no sound card): the callback must consume every queued sample, and the samples
// that reached the device (captured in the file) must be exactly synthesize()'s. On a machine
// without any output device, "device" must say so clearly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include "handsight/core/error.hpp"
#include "handsight/output/haptics.hpp"
#include "run_cli.hpp"

namespace fs = std::filesystem;
using namespace handsight;
using namespace handsight::haptics;
using handsight::testing::CliResult;
using handsight::testing::run_cli;

namespace {

std::vector<float> pull_n(SampleQueue& q, size_t n, size_t* got = nullptr) {
  std::vector<float> out(n, -99.0f);
  const size_t k = q.pull(out.data(), n);
  if (got) *got = k;
  return out;
}

std::string error_of(const std::string& spec) {
  try {
    open_haptic_player(spec);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

}  // namespace

TEST(SampleQueue, PlaysInOrderWrapsAroundAndFillsSilence) {
  SampleQueue q(5);
  EXPECT_EQ(q.capacity(), 5u);
  EXPECT_TRUE(q.idle());
  const float a[] = {1, 2, 3};
  SampleQueue::PushResult r = q.push(a, 3);
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.woke_idle);  // the first push wakes the stopped consumer
  EXPECT_FALSE(q.idle());
  size_t got = 0;
  EXPECT_EQ(pull_n(q, 2, &got), (std::vector<float>{1, 2}));
  EXPECT_EQ(got, 2u);
  EXPECT_FALSE(q.idle());
  const float b[] = {4, 5, 6};
  r = q.push(b, 3);  // 1 + 3 = 4 <= 5; the ring's tail wraps to index 0
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.woke_idle);
  EXPECT_EQ(q.size(), 4u);
  EXPECT_EQ(pull_n(q, 3, &got), (std::vector<float>{3, 4, 5}));  // the read wraps too
  const float c[] = {7, 8};
  EXPECT_TRUE(q.push(c, 2).accepted);
  EXPECT_EQ(pull_n(q, 4, &got), (std::vector<float>{6, 7, 8, 0}));  // ran dry: silence
  EXPECT_EQ(got, 3u);
  EXPECT_TRUE(q.idle());
  EXPECT_EQ(q.pulled(), 8u);
  const float d[] = {9};
  r = q.push(d, 1);
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.woke_idle);  // the consumer stopped after running dry; this push restarts it
  EXPECT_EQ(pull_n(q, 1, &got), (std::vector<float>{9}));
  EXPECT_FALSE(q.idle());  // exactly enough: not dry yet
  EXPECT_EQ(pull_n(q, 3, &got), (std::vector<float>{0, 0, 0}));
  EXPECT_EQ(got, 0u);
  EXPECT_TRUE(q.idle());
}

TEST(SampleQueue, RejectsWhatDoesNotFitWhole) {
  SampleQueue q(4);
  const float a[] = {1, 2, 3, 4, 5};
  EXPECT_FALSE(q.push(a, 5).accepted);  // larger than the ring
  EXPECT_EQ(q.size(), 0u);
  EXPECT_TRUE(q.push(a, 3).accepted);
  const SampleQueue::PushResult r = q.push(a, 2);  // 3 + 2 > 4: nothing of it is queued
  EXPECT_FALSE(r.accepted);
  EXPECT_FALSE(r.woke_idle);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_TRUE(q.push(a + 4, 1).accepted);
  EXPECT_EQ(pull_n(q, 4), (std::vector<float>{1, 2, 3, 5}));
  // An empty push queues nothing and does not wake a stopped consumer.
  SampleQueue e(3);
  const SampleQueue::PushResult z = e.push(a, 0);
  EXPECT_TRUE(z.accepted);
  EXPECT_FALSE(z.woke_idle);
  EXPECT_TRUE(e.idle());
  // A zero-capacity queue accepts nothing and pulls silence.
  SampleQueue none(0);
  EXPECT_FALSE(none.push(a, 1).accepted);
  EXPECT_EQ(pull_n(none, 2), (std::vector<float>{0, 0}));
  // reset() drops everything and the pulled count.
  q.reset(2);
  EXPECT_EQ(q.size(), 0u);
  EXPECT_EQ(q.capacity(), 2u);
  EXPECT_EQ(q.pulled(), 0u);
  EXPECT_TRUE(q.idle());
}

TEST(SampleQueue, ConcurrentProducerAndConsumerKeepEverySampleInOrder) {
  // Producer pushes 1..N in chunks of 37 (retrying when full); consumer pulls blocks of 29.
  // Silence (0) may appear wherever the consumer outran the producer; the non-zero samples must
  // be exactly 1..N in order.
  constexpr int N = 200000;
  SampleQueue q(1000);
  std::thread producer([&] {
    std::vector<float> chunk;
    for (int next = 1; next <= N;) {
      chunk.clear();
      for (int i = 0; i < 37 && next + i <= N; ++i) chunk.push_back(float(next + i));
      if (q.push(chunk.data(), chunk.size()).accepted)
        next += int(chunk.size());
      else
        std::this_thread::yield();
    }
  });
  std::vector<float> heard;
  heard.reserve(N);
  float block[29];
  while (heard.size() < size_t(N)) {
    q.pull(block, 29);
    for (float x : block)
      if (x != 0) heard.push_back(x);
  }
  producer.join();
  ASSERT_EQ(heard.size(), size_t(N));
  for (int i = 0; i < N; ++i) ASSERT_EQ(heard[size_t(i)], float(i + 1)) << "at " << i;
  EXPECT_EQ(q.pulled(), uint64_t(N));
  EXPECT_EQ(q.size(), 0u);
}

namespace {

// A software output device for the duration of one test: an ALSA `file` PCM over the `null`
// PCM, named handsight_test_out, capturing what PortAudio plays into a raw file. ALSA reads
// ALSA_CONFIG_PATH (here: the system's alsa.conf plus this file) when PortAudio initialises.
class SoftwareDevice : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists("/usr/share/alsa/alsa.conf")) GTEST_SKIP() << "no /usr/share/alsa/alsa.conf (ALSA's data files)";
    dir_ = fs::temp_directory_path() / ("handsight_audio_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    capture_ = dir_ / "capture.raw";
    const fs::path conf = dir_ / "asound.conf";
    std::ofstream(conf) << "pcm.handsight_test_out {\n  type file\n  slave.pcm \"null\"\n  file \"" << capture_.string()
                        << "\"\n  format \"raw\"\n}\n";
    if (const char* old = std::getenv("ALSA_CONFIG_PATH")) saved_ = old;
    had_saved_ = std::getenv("ALSA_CONFIG_PATH") != nullptr;
    ::setenv("ALSA_CONFIG_PATH", ("/usr/share/alsa/alsa.conf:" + conf.string()).c_str(), 1);
  }
  void TearDown() override {
    if (had_saved_)
      ::setenv("ALSA_CONFIG_PATH", saved_.c_str(), 1);
    else
      ::unsetenv("ALSA_CONFIG_PATH");
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  std::vector<float> captured() const {
    std::ifstream in(capture_, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<float> out(bytes.size() / sizeof(float));
    std::memcpy(out.data(), bytes.data(), out.size() * sizeof(float));
    return out;
  }

  // Waits (polling, at most 10 s) until the callback has taken every queued sample.
  static bool drained(const DevicePlayer& p) {
    for (int i = 0; i < 1000 && p.queued_samples() > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return p.queued_samples() == 0;
  }

  fs::path dir_, capture_;
  std::string saved_;
  bool had_saved_ = false;
};

// Index of the first non-zero sample at or after `from` (size() when none).
size_t first_nonzero(const std::vector<float>& s, size_t from) {
  while (from < s.size() && s[from] == 0) ++from;
  return from;
}

}  // namespace

TEST_F(SoftwareDevice, IsListedAndChosenByName) {
  const std::vector<AudioOutputDevice> devices = list_output_devices();
  bool listed = false;
  for (const auto& d : devices)
    listed = listed || (d.name == "handsight_test_out" && d.host_api == "ALSA" && d.max_output_channels >= 1);
  EXPECT_TRUE(listed);
  EXPECT_TRUE(audio_device_available());
  auto player = open_haptic_player("device:handsight_test");  // a part of the name is enough
  EXPECT_EQ(player->describe(), "device:handsight_test_out (ALSA)");
  const std::string missing = error_of("device:NOSUCH");
  EXPECT_NE(missing.find("NOSUCH"), std::string::npos) << missing;
  EXPECT_NE(missing.find("handsight_test_out"), std::string::npos) << missing;  // lists what exists
  EXPECT_NE(error_of("device:").find("name a device"), std::string::npos);
}

TEST_F(SoftwareDevice, PlaysEveryQueuedSampleExactlyAsSynthesised) {
  Effect beat = default_effect(EffectKind::Heartbeat);
  beat.duration = 0.5;
  beat.sample_rate = 8000;
  Effect hit = default_effect(EffectKind::Impact);
  hit.sample_rate = 8000;
  const std::vector<float> beat_samples = synthesize(beat), hit_samples = synthesize(hit);
  {
    DevicePlayer player("handsight_test_out");
    player.play(beat);
    player.play(hit);  // returns at once: queued behind the heartbeat (or restarts the stream)
    ASSERT_TRUE(drained(player)) << player.queued_samples() << " samples still queued after 10 s";
    EXPECT_EQ(player.stream_sample_rate(), 8000);
    EXPECT_EQ(player.stream_channels(), 1);
    EXPECT_EQ(player.played_samples(), uint64_t(beat_samples.size() + hit_samples.size()));
    Effect too_loud = default_effect(EffectKind::Sine);
    too_loud.amplitude = 2;
    EXPECT_THROW(player.play(too_loud), InputError);
  }  // closing the stream closes the capture file
  const std::vector<float> out = captured();
  // The capture: silence, the heartbeat, (silence if the stream restarted in between), the
  // impact, silence. Each effect is located by its first non-zero sample.
  auto expect_at = [&](const std::vector<float>& effect, size_t from, const char* what) -> size_t {
    const size_t lead = first_nonzero(effect, 0);
    const size_t at = first_nonzero(out, from);
    EXPECT_GE(at, lead) << what;
    if (at < lead || at - lead + effect.size() > out.size()) {
      ADD_FAILURE() << what << " not found in the " << out.size() << " captured samples";
      return out.size();
    }
    const size_t start = at - lead;
    size_t mismatches = 0;
    for (size_t i = 0; i < effect.size(); ++i) mismatches += out[start + i] != effect[i];
    EXPECT_EQ(mismatches, 0u) << what << " starting at captured sample " << start;
    return start + effect.size();
  };
  const size_t after_beat = expect_at(beat_samples, 0, "heartbeat");
  const size_t after_hit = expect_at(hit_samples, after_beat, "impact");
  EXPECT_EQ(first_nonzero(out, after_hit), out.size()) << "non-zero samples after the impact";
}

TEST_F(SoftwareDevice, ReopensTheStreamForAnotherSampleRate) {
  DevicePlayer player("handsight_test_out");
  Effect a = default_effect(EffectKind::Ramp);
  a.duration = 0.25;
  a.sample_rate = 8000;
  player.play(a);
  ASSERT_TRUE(drained(player));
  EXPECT_EQ(player.stream_sample_rate(), 8000);
  Effect b = a;
  b.sample_rate = 16000;  // nothing queued: the stream reopens at 16 kHz
  player.play(b);
  ASSERT_TRUE(drained(player));
  EXPECT_EQ(player.stream_sample_rate(), 16000);
  EXPECT_EQ(player.played_samples(), uint64_t(b.sample_count()));  // counted since the reopen
  // The same effect again plays again (the stream stopped when the queue ran dry).
  player.play(b);
  ASSERT_TRUE(drained(player));
  EXPECT_EQ(player.played_samples(), uint64_t(2 * b.sample_count()));
}

TEST_F(SoftwareDevice, CliListsDevicesAndPlaysAnEffectOnOne) {
  // The child inherits ALSA_CONFIG_PATH, so it sees the same software device.
  const CliResult list = run_cli("haptics devices");
  EXPECT_EQ(list.code, 0) << list.out;
  EXPECT_NE(list.out.find("handsight_test_out"), std::string::npos) << list.out;
  const CliResult play =
      run_cli("haptics play ramp --duration 0.2 --sample-rate 8000 --device device:handsight_test_out");
  EXPECT_EQ(play.code, 0) << play.out;
  EXPECT_NE(play.out.find("playing on device:handsight_test_out (ALSA)"), std::string::npos) << play.out;
  const std::vector<float> expected =
      synthesize(parse_haptic_command(R"({"haptic":"ramp","duration":0.2,"sample_rate":8000})"));
  const std::vector<float> out = captured();
  const size_t lead = first_nonzero(expected, 0), at = first_nonzero(out, 0);
  ASSERT_GE(at, lead);
  ASSERT_LE(at - lead + expected.size(), out.size()) << "the capture holds " << out.size() << " samples";
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), out.begin() + long(at - lead)));
  const CliResult bad = run_cli("haptics play ramp --device speaker");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.out.find("expected device or device:NAME"), std::string::npos) << bad.out;
  const CliResult neither = run_cli("haptics play ramp");
  EXPECT_NE(neither.code, 0);
  EXPECT_NE(neither.out.find("--out FILE.wav and/or --device"), std::string::npos) << neither.out;
}

TEST(DevicePlayerWithoutDevice, SaysNoOutputDeviceWasFound) {
  const std::vector<AudioOutputDevice> devices = list_output_devices();
  if (!devices.empty()) GTEST_SKIP() << "this machine has an audio output device ('" << devices.front().name << "')";
  EXPECT_FALSE(audio_device_available());
  const std::string none = error_of("device");
  EXPECT_NE(none.find("no audio output device"), std::string::npos) << none;
  EXPECT_NE(none.find("wav:DIR"), std::string::npos) << none;  // says what to use instead
  const std::string named = error_of("device:NOSUCH");
  EXPECT_NE(named.find("NOSUCH"), std::string::npos) << named;
  EXPECT_NE(named.find("no audio output device"), std::string::npos) << named;
}
