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
// WAV files are written with libsndfile (16-bit PCM, atomic); DevicePlayer plays effects on an
// audio output device through PortAudio. Commands on the control channel
// are JSON lines, e.g. {"haptic":"heartbeat","frequency":60,"duration":1.0,"amplitude":0.8}.
#include <cstdint>
#include <memory>
#include <mutex>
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
  double frequency = 60;   ///< carrier, Hz
  double amplitude = 0.8;  ///< peak, [0,1]
  double duration = 1.0;   ///< s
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

/// Mono samples waiting for the audio callback: a ring buffer whose storage is allocated once
/// (constructor / reset), so the real-time side never allocates. Every member takes the mutex, so
/// push() from a control thread and pull() from the audio callback may run concurrently.
///
/// The consumer stops when it runs dry: a pull() that finds fewer samples than it wants marks the
/// queue idle (the device player's callback then ends the stream), and the next push() reports
/// that it woke an idle queue (the player then restarts the stream). Both happen under the same
/// lock, so a push can never land between "the queue is empty" and "the stream stops" unnoticed.
class SampleQueue {
 public:
  explicit SampleQueue(size_t capacity = 0);
  /// Drops every queued sample, sets the capacity (allocates) and marks the queue idle.
  void reset(size_t capacity);
  struct PushResult {
    bool accepted = false;   ///< false: the samples do not fit in the free space (nothing was queued)
    bool woke_idle = false;  ///< the queue was idle before this push (the consumer must be restarted)
  };
  /// Appends all n samples, or none when they do not fit.
  PushResult push(const float* samples, size_t n);
  /// Writes n samples to out: the oldest queued samples first, then silence (0). Returns how
  /// many came from the queue; fewer than n marks the queue idle. Never allocates.
  size_t pull(float* out, size_t n);
  size_t size() const;
  size_t capacity() const;
  bool idle() const;
  /// Total samples pull() has taken from the queue since construction / reset.
  uint64_t pulled() const;

 private:
  mutable std::mutex mutex_;
  std::vector<float> ring_;
  size_t head_ = 0;   ///< index of the oldest queued sample
  size_t count_ = 0;  ///< queued samples
  bool idle_ = true;
  uint64_t pulled_ = 0;
};

/// One PortAudio output device.
struct AudioOutputDevice {
  int index = -1;  ///< PortAudio device index
  std::string name;
  std::string host_api;  ///< "ALSA", "OSS", ...
  int max_output_channels = 0;
  double default_sample_rate = 0;
  double default_low_latency = 0;  ///< s
  bool is_default = false;         ///< PortAudio's default output device
};

/// The output devices PortAudio finds (initialises PortAudio for the call). Throws SinkError
/// when PortAudio cannot initialise.
std::vector<AudioOutputDevice> list_output_devices();

/// True when PortAudio finds at least one output device.
bool audio_device_available();

/// Plays effects on an audio output device through PortAudio (the Vivitouch actuator is driven
/// by an audio signal, seed 000 §3.6). play() synthesises the effect, appends it to a SampleQueue
/// and returns at once; the stream's callback plays queued effects back to back and the stream
/// stops when the queue runs dry (restarted by the next play()), so an idle player does not keep
/// the device busy. Stream: float32, mono (or every channel carrying the same signal when the
/// device has no mono mode), at the effect's sample rate when the device supports it, else the
/// device's default rate. An effect whose rate differs from the stream's reopens the stream
/// when nothing is queued; while samples are queued it is synthesised at the stream's rate
/// instead (the waveform is defined in continuous time), so queued effects are never cut.
/// play() and the accessors may be called from any thread.
class DevicePlayer : public HapticPlayer {
 public:
  /// name_filter empty: PortAudio's default output device; otherwise the first output device
  /// whose name contains name_filter. Throws InputError when there is no output device or none
  /// matches (the message lists the devices), SinkError naming the device and PortAudio's error
  /// text when the stream cannot be opened.
  explicit DevicePlayer(const std::string& name_filter = "");
  ~DevicePlayer() override;
  DevicePlayer(const DevicePlayer&) = delete;
  DevicePlayer& operator=(const DevicePlayer&) = delete;
  /// Queues the effect; throws InputError for an invalid effect, SinkError when the queue is full
  /// (more than kQueueSeconds of effects pending) or the stream cannot be (re)started.
  void play(const Effect& e) override;
  /// "device:NAME (HOSTAPI)"
  std::string describe() const override;
  const AudioOutputDevice& device() const;
  /// Samples queued and not yet handed to the device.
  size_t queued_samples() const;
  /// Samples the callback has taken from the queue (since the stream was last reopened).
  uint64_t played_samples() const;
  int stream_sample_rate() const;
  int stream_channels() const;
  static constexpr double kQueueSeconds = 40;  ///< queue capacity, seconds at the stream's rate

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// "wav:DIR", "none", "device" (the default output device) or "device:NAME" (the first output
/// device whose name contains NAME); anything else throws InputError.
std::unique_ptr<HapticPlayer> open_haptic_player(const std::string& spec);

}  // namespace handsight::haptics
