// Haptic effects: carrier frequency by FFT (cv::dft), envelope shape at sample points against the
// formulas written out here, duration in samples, WAV round trip through libsndfile, JSON
// commands, the WAV-file player.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/core.hpp>

#include "handsight/core/error.hpp"
#include "handsight/output/haptics.hpp"

namespace fs = std::filesystem;
using namespace handsight;
using namespace handsight::haptics;

namespace {

// Frequency (Hz) of the largest magnitude of the real DFT of x.
double peak_frequency(const std::vector<float>& x, int sample_rate) {
  cv::Mat in(1, int(x.size()), CV_32F, const_cast<float*>(x.data())), spec;
  cv::dft(in, spec, cv::DFT_COMPLEX_OUTPUT);
  int best = 1;
  double best_mag = 0;
  for (int k = 1; k < spec.cols / 2; ++k) {
    const cv::Vec2f c = spec.at<cv::Vec2f>(0, k);
    const double m = std::hypot(c[0], c[1]);
    if (m > best_mag) best_mag = m, best = k;
  }
  return double(best) * sample_rate / double(x.size());
}

// Largest |x| within +-half a carrier period of time t: the envelope there (times amplitude).
double local_peak(const std::vector<float>& x, const Effect& e, double t) {
  const int c = int(std::lround(t * e.sample_rate));
  const int half = int(std::ceil(0.5 * e.sample_rate / e.frequency));
  double m = 0;
  for (int i = std::max(0, c - half); i <= std::min(int(x.size()) - 1, c + half); ++i)
    m = std::max(m, double(std::fabs(x[size_t(i)])));
  return m;
}

Effect make(EffectKind k, double f, double d, int sr = 8000) {
  Effect e = default_effect(k);
  e.frequency = f;
  e.duration = d;
  e.sample_rate = sr;
  return e;
}

}  // namespace

TEST(HapticEffects, CarrierPeakIsAtTheAskedFrequency) {
  for (EffectKind k :
       {EffectKind::Sine, EffectKind::Rumble, EffectKind::Ramp, EffectKind::Impact, EffectKind::Heartbeat}) {
    for (double f : {60.0, 137.0, 250.0}) {
      SCOPED_TRACE(kind_name(k) + " " + std::to_string(f));
      Effect e = make(k, f, 2.0);  // 2 s at 8 kHz: 0.5 Hz bins
      const std::vector<float> x = synthesize(e);
      // The envelope spreads energy around the carrier (pulses: ~1/decay wide) but the peak stays.
      EXPECT_NEAR(peak_frequency(x, e.sample_rate), f,
                  k == EffectKind::Heartbeat || k == EffectKind::Impact ? 2.0 : 0.5);
    }
  }
}

TEST(HapticEffects, DurationInSamples) {
  for (double d : {0.1, 0.25, 1.0, 1.0 / 3}) {
    for (int sr : {8000, 44100, 48000}) {
      Effect e = make(EffectKind::Impact, 100, d, sr);
      EXPECT_EQ(synthesize(e).size(), size_t(std::llround(d * sr)));
    }
  }
}

TEST(HapticEffects, AdsrEnvelopeAtSamplePoints) {
  Effect e = make(EffectKind::Sine, 400, 1.0);
  e.amplitude = 0.9;
  e.envelope = {0.1, 0.2, 0.5, 0.3};  // attack 0.1 s, decay 0.2 s to 0.5, release the last 0.3 s
  const std::vector<float> x = synthesize(e);
  // The ADSR written out: rise to 1 at 0.1, fall to 0.5 at 0.3, hold to 0.7, fall to 0 at 1.0.
  auto expected = [](double t) {
    if (t < 0.1) return t / 0.1;
    if (t < 0.3) return 1.0 - 0.5 * (t - 0.1) / 0.2;
    if (t < 0.7) return 0.5;
    return 0.5 * (1.0 - t) / 0.3;
  };
  for (double t : {0.05, 0.1, 0.2, 0.3, 0.5, 0.69, 0.8, 0.95}) {
    SCOPED_TRACE(t);
    // Within half a carrier period (1.25 ms) the envelope moves by at most 0.0125: tolerance 0.02.
    EXPECT_NEAR(local_peak(x, e, t), 0.9 * expected(t), 0.02);
    EXPECT_NEAR(envelope_at(e, t), expected(t), 1e-9);
  }
  EXPECT_EQ(x.front(), 0.0f);
  EXPECT_LT(std::fabs(x.back()), 0.01);
}

TEST(HapticEffects, ImpactDecaysExponentially) {
  Effect e = make(EffectKind::Impact, 500, 0.5);
  e.amplitude = 1.0;
  e.envelope.attack = 0.002;
  e.envelope.decay = 0.05;
  const std::vector<float> x = synthesize(e);
  for (double t : {0.01, 0.052, 0.1, 0.2}) {
    SCOPED_TRACE(t);
    EXPECT_NEAR(local_peak(x, e, t), std::exp(-(t - 0.002) / 0.05), 0.02 + 0.012 * std::exp(-(t - 0.002) / 0.05));
  }
  // One time constant after the attack the pulse is at 1/e.
  EXPECT_NEAR(envelope_at(e, 0.052), std::exp(-1.0), 1e-9);
}

TEST(HapticEffects, RampAndHeartbeatShapes) {
  Effect r = make(EffectKind::Ramp, 400, 1.0);
  r.amplitude = 1.0;
  r.start_level = 0.2;
  r.end_level = 1.0;
  const std::vector<float> xr = synthesize(r);
  for (double t : {0.1, 0.5, 0.9}) EXPECT_NEAR(local_peak(xr, r, t), 0.2 + 0.8 * t, 0.01);

  Effect h = make(EffectKind::Heartbeat, 200, 2.0);
  h.amplitude = 1.0;
  h.rate_bpm = 60;  // one beat per second: lub at 0 and 1 s, dub (0.6) at 0.3 and 1.3 s
  const std::vector<float> xh = synthesize(h);
  EXPECT_NEAR(local_peak(xh, h, 1.005), 1.0, 0.05);
  EXPECT_NEAR(local_peak(xh, h, 1.305), 0.6, 0.05);
  EXPECT_LT(local_peak(xh, h, 0.7), 0.01);  // quiet between beats
  EXPECT_LT(local_peak(xh, h, 1.7), 0.01);
}

TEST(HapticWav, RoundTripThroughLibsndfile) {
  const fs::path dir = fs::temp_directory_path() / ("handsight_haptics_" + std::to_string(::getpid()));
  Effect e = make(EffectKind::Rumble, 90, 0.5, 22050);
  const std::vector<float> x = synthesize(e);
  const std::string path = (dir / "sub" / "r.wav").string();
  write_wav(path, x, e.sample_rate);
  // Read back with libsndfile directly (independent of read_wav).
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(info.samplerate, 22050);
  EXPECT_EQ(info.channels, 1);
  EXPECT_EQ(info.frames, sf_count_t(x.size()));
  EXPECT_EQ(info.format, SF_FORMAT_WAV | SF_FORMAT_PCM_16);
  std::vector<float> y(x.size());
  EXPECT_EQ(sf_read_float(f, y.data(), sf_count_t(y.size())), sf_count_t(y.size()));
  sf_close(f);
  for (size_t i = 0; i < x.size(); ++i) ASSERT_NEAR(y[i], x[i], 1.0 / 32768 + 1e-6) << i;
  int sr = 0;
  EXPECT_EQ(read_wav(path, &sr).size(), x.size());
  EXPECT_EQ(sr, 22050);
  // No temporary file is left next to it.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir / "sub")) files += entry.is_regular_file();
  EXPECT_EQ(files, 1);
  EXPECT_THROW(read_wav((dir / "missing.wav").string()), InputError);
  std::ofstream(dir / "junk.wav") << "not a wav";
  EXPECT_THROW(read_wav((dir / "junk.wav").string()), InputError);
  fs::remove_all(dir);
}

TEST(HapticCommands, ParsesTheControlChannelJson) {
  const Effect e = parse_haptic_command(R"({"haptic":"heartbeat","frequency":60,"duration":1.0,"amplitude":0.8})");
  EXPECT_EQ(e.kind, EffectKind::Heartbeat);
  EXPECT_EQ(e.frequency, 60);
  EXPECT_EQ(e.duration, 1.0);
  EXPECT_EQ(e.amplitude, 0.8);
  EXPECT_EQ(e.rate_bpm, 60);
  const Effect a = parse_haptic_command(R"({"haptic":"arrow","decay":0.02,"sample_rate":8000})");
  EXPECT_EQ(a.kind, EffectKind::Impact);
  EXPECT_EQ(a.envelope.decay, 0.02);
  EXPECT_EQ(a.sample_rate, 8000);
  // to_json -> effect_from_json is the identity.
  const Effect b = effect_from_json(to_json(a));
  EXPECT_EQ(to_json(b), to_json(a));
  EXPECT_TRUE(is_haptic_command(nlohmann::json::parse(R"({"haptic":"ramp"})")));
  EXPECT_FALSE(is_haptic_command(nlohmann::json::parse(R"({"pose":"fist"})")));
}

TEST(HapticCommands, MalformedCommandsSayWhy) {
  auto reason = [](const std::string& line) {
    try {
      parse_haptic_command(line);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(reason("{haptic: heartbeat").find("not valid JSON"), std::string::npos);
  EXPECT_NE(reason("[1,2]").find("expected a JSON object"), std::string::npos);
  EXPECT_NE(reason(R"({"frequency":60})").find("missing \"haptic\""), std::string::npos);
  EXPECT_NE(reason(R"({"haptic":"boom"})").find("unknown"), std::string::npos);
  EXPECT_NE(reason(R"({"haptic":"sine","freq":60})").find("unknown key \"freq\""), std::string::npos);
  EXPECT_NE(reason(R"({"haptic":"sine","frequency":"high"})").find("must be a number"), std::string::npos);
  EXPECT_NE(reason(R"({"haptic":"sine","frequency":-5})").find("frequency must be in"), std::string::npos);
  EXPECT_NE(reason(R"({"haptic":"sine","amplitude":1.5})").find("amplitude must be in [0, 1]"), std::string::npos);
  EXPECT_NE(reason(R"({"haptic":"sine","duration":0.1,"attack":0.1,"release":0.1})").find("exceed the duration"),
            std::string::npos);
  EXPECT_NE(reason(R"({"haptic":"heartbeat","bpm":1000})").find("bpm must be in"), std::string::npos);
}

TEST(HapticPlayers, WavFilePlayerWritesEachEffectAndALog) {
  const fs::path dir = fs::temp_directory_path() / ("handsight_player_" + std::to_string(::getpid()));
  {
    auto player = open_haptic_player("wav:" + dir.string());
    player->play(parse_haptic_command(R"({"haptic":"heartbeat","duration":0.5,"sample_rate":8000})"));
    player->play(parse_haptic_command(R"({"haptic":"impact","sample_rate":8000})"));
    EXPECT_EQ(player->describe(), "wav:" + dir.string());
  }
  EXPECT_TRUE(fs::exists(dir / "haptic_0000_heartbeat.wav"));
  EXPECT_TRUE(fs::exists(dir / "haptic_0001_impact.wav"));
  int sr = 0;
  EXPECT_EQ(read_wav((dir / "haptic_0000_heartbeat.wav").string(), &sr).size(), 4000u);
  std::ifstream log(dir / "haptics.jsonl");
  std::string l1, l2;
  std::getline(log, l1);
  std::getline(log, l2);
  EXPECT_EQ(nlohmann::json::parse(l1)["effect"]["haptic"], "heartbeat");
  EXPECT_EQ(nlohmann::json::parse(l2)["file"], "haptic_0001_impact.wav");
  fs::remove_all(dir);
  // "device" / "device:NAME" are tested in device_player_test.cpp.
  EXPECT_THROW(open_haptic_player("speaker"), InputError);
  EXPECT_NO_THROW(open_haptic_player("none")->play(default_effect(EffectKind::Ramp)));
}

TEST(HapticCommandRegression, ANumberTooLargeForADoubleIsAnInputErrorNotACrash) {
  // fuzz control-crash-01494a6e: nlohmann::json throws out_of_range (not parse_error) for a
  // number like 67e567; it escaped parse_haptic_command and ended the process.
  for (const char* line : {"67e567", "{\"haptic\": \"sine\", \"frequency\": 1e999}"}) {
    try {
      handsight::haptics::parse_haptic_command(line);
      ADD_FAILURE() << "accepted " << line;
    } catch (const handsight::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("haptic command"), std::string::npos) << e.what();
    }
  }
}
