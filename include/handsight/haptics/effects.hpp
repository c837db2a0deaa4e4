#pragma once
// Haptic effects for the glove (seed 000 §3.6: the Vivitouch actuator "is controlled using
// waveforms created as audio files ... capable of recreating effects such as the beating of a
// heart, or the impact of an arrow in a target. As an integrated product, a dedicated haptic
// control channel should be used to drive the haptics").
//
// An Effect is synthesised into mono float samples in [-1, 1]: a sine carrier at `frequency`
// times an amplitude envelope that depends on the kind:
//   sine      ADSR envelope (attack, decay to sustain level, release at the end)
//   rumble    ADSR x slow irregular modulation 0.65 + 0.35 m(t), m = mean of 7.3/11.1/17.9 Hz sines
//   ramp      linear level from start_level to end_level over the duration
//   impact    linear attack over `attack`, then exp(-(t - attack) / decay)  (arrow hitting a target)
//   heartbeat per beat (rate_bpm): "lub" at 0 and "dub" (0.6x) at 0.3 of the beat period, each an
//             impact-shaped pulse (attack, decay)
// WAV files are written with libsndfile (16-bit PCM, atomic). Commands on the control channel
// are JSON lines, e.g. {"haptic":"heartbeat","frequency":60,"duration":1.0,"amplitude":0.8}.
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace handsight::haptics {

enum class EffectKind { Sine, Heartbeat, Impact, Rumble, Ramp };

/// "sine", "heartbeat", "impact" (alias "arrow"), "rumble", "ramp".
std::string kind_name(EffectKind k);
/// Throws InputError listing the known names.
EffectKind kind_from_name(const std::string& name);

struct Envelope {
  double attack = 0.01;   ///< s
  double decay = 0.05;    ///< s (impact/heartbeat: exponential time constant)
  double sustain = 0.8;   ///< level [0,1] (sine, rumble)
  double release = 0.05;  ///< s (sine, rumble)
};

struct Effect {
  EffectKind kind = EffectKind::Sine;
  double frequency = 60;     ///< carrier, Hz
  double amplitude = 0.8;    ///< peak, [0,1]
  double duration = 1.0;     ///< s
  Envelope envelope;
  double rate_bpm = 60;      ///< heartbeat: beats per minute
  double start_level = 0.0;  ///< ramp
  double end_level = 1.0;    ///< ramp
  int sample_rate = 44100;
  /// Throws InputError naming the field and the allowed range.
  void validate() const;
  /// round(duration * sample_rate)
  size_t sample_count() const;
};

/// An effect of kind `k` with that kind's default carrier and envelope.
Effect default_effect(EffectKind k);

/// The envelope (0..1, before amplitude) at time t seconds.
double envelope_at(const Effect& e, double t);

/// Mono samples, sample_count() of them, |x| <= amplitude. Validates first.
std::vector<float> synthesize(const Effect& e);

/// JSON command -> Effect: "haptic" (kind, required) plus any of frequency, amplitude, duration,
/// attack, decay, sustain, release, bpm, start_level, end_level, sample_rate; missing fields
/// take the kind's defaults. Throws InputError with the reason (not an object, missing/unknown
/// kind, unknown key, wrong type, out of range).
Effect effect_from_json(const nlohmann::json& j);
/// One control-channel line (JSON text) -> Effect; throws InputError on malformed JSON.
Effect parse_haptic_command(const std::string& line);
/// True when `j` is an object with a "haptic" key (a haptic command, not another message).
bool is_haptic_command(const nlohmann::json& j);
nlohmann::json to_json(const Effect& e);

/// 16-bit PCM mono WAV via libsndfile, written to a temporary sibling and renamed.
void write_wav(const std::string& path, const std::vector<float>& samples, int sample_rate);
/// Reads the first channel of a sound file; throws InputError naming the file.
std::vector<float> read_wav(const std::string& path, int* sample_rate = nullptr);

/// Where triggered effects go.
class HapticPlayer {
 public:
  virtual ~HapticPlayer() = default;
  virtual void play(const Effect& e) = 0;
  virtual std::string describe() const = 0;
};

/// Writes each triggered effect to DIR/haptic_NNNN_KIND.wav and appends one JSON line per
/// effect to DIR/haptics.jsonl.
class WavFilePlayer : public HapticPlayer {
 public:
  explicit WavFilePlayer(std::string folder);
  void play(const Effect& e) override;
  std::string describe() const override { return "wav:" + folder_; }
  int played() const { return count_; }

 private:
  std::string folder_;
  int count_ = 0;
};

/// Accepts effects and drops them (validating them).
class NullPlayer : public HapticPlayer {
 public:
  void play(const Effect& e) override { e.validate(); }
  std::string describe() const override { return "none"; }
};

/// True when this build can play on an audio device. It cannot: neither PortAudio nor the ALSA
/// development headers are installed (Debian packages portaudio19-dev / libasound2-dev), so
/// there is no device player; use wav:DIR and play the files with any audio tool.
bool audio_device_available();

/// "wav:DIR", "none", or "device" (throws InputError explaining that no audio API is built in).
std::unique_ptr<HapticPlayer> open_haptic_player(const std::string& spec);

}  // namespace handsight::haptics
