// Haptic effects on an audio output device through PortAudio (see effects.hpp): the sample
// queue the stream's callback plays from, device listing and the DevicePlayer.
#include <fcntl.h>
#include <portaudio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "handsight/core/error.hpp"
#include "handsight/output/haptics.hpp"

namespace handsight::haptics {

// ------------------------------------------------------------------ SampleQueue

SampleQueue::SampleQueue(size_t capacity) { reset(capacity); }

void SampleQueue::reset(size_t capacity) {
  std::lock_guard<std::mutex> lock(mutex_);
  ring_.assign(capacity, 0.0f);
  head_ = 0;
  count_ = 0;
  idle_ = true;
  pulled_ = 0;
}

SampleQueue::PushResult SampleQueue::push(const float* samples, size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  PushResult r;
  const size_t cap = ring_.size();
  if (n > cap - count_) return r;  // does not fit: nothing queued, the idle state is unchanged
  r.accepted = true;
  if (n == 0) return r;
  const size_t tail = (head_ + count_) % cap;
  const size_t first = std::min(n, cap - tail);  // up to the end of the ring, then from its start
  std::memcpy(ring_.data() + tail, samples, first * sizeof(float));
  std::memcpy(ring_.data(), samples + first, (n - first) * sizeof(float));
  count_ += n;
  r.woke_idle = idle_;
  idle_ = false;
  return r;
}

size_t SampleQueue::pull(float* out, size_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  const size_t cap = ring_.size();
  const size_t k = std::min(n, count_);
  if (k > 0) {
    const size_t first = std::min(k, cap - head_);
    std::memcpy(out, ring_.data() + head_, first * sizeof(float));
    std::memcpy(out + first, ring_.data(), (k - first) * sizeof(float));
    head_ = (head_ + k) % cap;
    count_ -= k;
    pulled_ += k;
  }
  std::fill(out + k, out + n, 0.0f);
  if (k < n) idle_ = true;
  return k;
}

size_t SampleQueue::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return count_;
}

size_t SampleQueue::capacity() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ring_.size();
}

bool SampleQueue::idle() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return idle_;
}

uint64_t SampleQueue::pulled() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pulled_;
}

// ------------------------------------------------------------------ PortAudio plumbing

namespace {

// ALSA and the JACK client library print pages of probe warnings to stderr while PortAudio
// enumerates devices ("Unknown PCM cards.pcm.rear", "jack server is not running", ...), even
// when nothing is wrong. Errors that matter reach the user as exceptions carrying PortAudio's
// error text, so stderr is pointed at /dev/null while PortAudio probes (set
// HANDSIGHT_AUDIO_VERBOSE=1 to see the messages). Anything another thread writes to stderr in
// that window is lost too; the windows are short (initialisation, opening a stream).
class QuietStderr {
 public:
  QuietStderr() {
    if (std::getenv("HANDSIGHT_AUDIO_VERBOSE")) return;
    std::fflush(stderr);
    const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null_fd < 0) return;
    saved_ = ::fcntl(2, F_DUPFD_CLOEXEC, 3);
    if (saved_ >= 0 && ::dup2(null_fd, 2) < 0) {
      ::close(saved_);
      saved_ = -1;
    }
    ::close(null_fd);
  }
  ~QuietStderr() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
  }
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;

 private:
  int saved_ = -1;
};

std::mutex& session_mutex() {
  static std::mutex m;
  return m;
}

// Pa_Initialize while any holder lives, Pa_Terminate when the last one goes. Pa_Initialize and
// Pa_Terminate are not thread-safe, so both run under one mutex (PortAudio counts nested
// initialisations, so a new session starting while the old one terminates is still balanced).
class PortAudioSession {
 public:
  static std::shared_ptr<PortAudioSession> acquire() {
    static std::weak_ptr<PortAudioSession> current;
    std::lock_guard<std::mutex> lock(session_mutex());
    if (auto s = current.lock()) return s;
    PaError err;
    {
      QuietStderr quiet;
      err = Pa_Initialize();
    }
    if (err != paNoError) throw SinkError("PortAudio: cannot initialise (" + std::string(Pa_GetErrorText(err)) + ")");
    std::shared_ptr<PortAudioSession> s(new PortAudioSession);
    current = s;
    return s;
  }
  ~PortAudioSession() {
    std::lock_guard<std::mutex> lock(session_mutex());
    QuietStderr quiet;
    Pa_Terminate();
  }
  PortAudioSession(const PortAudioSession&) = delete;
  PortAudioSession& operator=(const PortAudioSession&) = delete;

 private:
  PortAudioSession() = default;
};

// PortAudio's error text, plus the host API's own message for host errors (e.g. ALSA's).
std::string pa_error_text(PaError err) {
  std::string text = Pa_GetErrorText(err);
  if (err == paUnanticipatedHostError) {
    const PaHostErrorInfo* host = Pa_GetLastHostErrorInfo();
    if (host && host->errorText && *host->errorText) text += ": " + std::string(host->errorText);
  }
  return text;
}

// Needs a live session.
std::vector<AudioOutputDevice> enumerate_output_devices() {
  const PaDeviceIndex count = Pa_GetDeviceCount();
  if (count < 0) throw SinkError("PortAudio: cannot list devices (" + pa_error_text(count) + ")");
  const PaDeviceIndex default_out = Pa_GetDefaultOutputDevice();
  std::vector<AudioOutputDevice> out;
  for (PaDeviceIndex i = 0; i < count; ++i) {
    const PaDeviceInfo* info = Pa_GetDeviceInfo(i);
    if (!info || info->maxOutputChannels <= 0) continue;
    AudioOutputDevice d;
    d.index = i;
    d.name = info->name ? info->name : "?";
    const PaHostApiInfo* api = Pa_GetHostApiInfo(info->hostApi);
    d.host_api = api && api->name ? api->name : "?";
    d.max_output_channels = info->maxOutputChannels;
    d.default_sample_rate = info->defaultSampleRate;
    d.default_low_latency = info->defaultLowOutputLatency;
    d.is_default = i == default_out;
    out.push_back(std::move(d));
  }
  return out;
}

// "ALSA, OSS": the host APIs this PortAudio build probed.
std::string host_api_names() {
  std::string s;
  for (PaHostApiIndex h = 0; h < Pa_GetHostApiCount(); ++h) {
    const PaHostApiInfo* api = Pa_GetHostApiInfo(h);
    if (!api || !api->name) continue;
    if (!s.empty()) s += ", ";
    s += api->name;
  }
  return s.empty() ? "none" : s;
}

}  // namespace

std::vector<AudioOutputDevice> list_output_devices() {
  const auto session = PortAudioSession::acquire();
  return enumerate_output_devices();
}

bool audio_device_available() {
  try {
    return !list_output_devices().empty();
  } catch (const Error&) {
    return false;
  }
}

// ------------------------------------------------------------------ DevicePlayer

struct DevicePlayer::Impl {
  std::shared_ptr<PortAudioSession> session;
  AudioOutputDevice device;
  mutable std::mutex mutex;  ///< stream state: play(), reopening, closing
  PaStream* stream = nullptr;
  int rate = 0;
  int channels = 1;
  SampleQueue queue;

  // Real-time thread: queued samples (then silence) into the first `frames` floats, widened in
  // place to every channel when the stream is not mono (backwards, so no sample is overwritten
  // before it is read). Ends the stream once the queue runs dry; play() restarts it.
  static int callback(const void*, void* output, unsigned long frames, const PaStreamCallbackTimeInfo*,
                      PaStreamCallbackFlags, void* user) {
    auto* self = static_cast<Impl*>(user);
    float* out = static_cast<float*>(output);
    const size_t got = self->queue.pull(out, frames);
    const int ch = self->channels;
    if (ch > 1) {
      for (size_t i = frames; i-- > 0;) {
        const float v = out[i];
        for (int c = 0; c < ch; ++c) out[i * size_t(ch) + size_t(c)] = v;
      }
    }
    return got < frames ? paComplete : paContinue;
  }

  std::string who() const { return "haptic device '" + device.name + "'"; }

  void close() {
    if (!stream) return;
    QuietStderr quiet;
    if (Pa_IsStreamStopped(stream) == 0) Pa_StopStream(stream);
    Pa_CloseStream(stream);
    stream = nullptr;
  }

  // (Re)opens the stream at wanted_rate, or at the device's default rate when the device does
  // not take wanted_rate; mono, else stereo. Drops anything queued.
  void open(int wanted_rate) {
    close();
    std::vector<int> rates = {wanted_rate};
    const int default_rate = int(std::lround(device.default_sample_rate));
    if (default_rate > 0 && default_rate != wanted_rate) rates.push_back(default_rate);
    std::vector<int> channel_counts = {1};
    if (device.max_output_channels >= 2) channel_counts.push_back(2);
    PaError last = paNoError;
    QuietStderr quiet;
    for (int r : rates) {
      for (int ch : channel_counts) {
        PaStreamParameters p{};
        p.device = device.index;
        p.channelCount = ch;
        p.sampleFormat = paFloat32;
        p.suggestedLatency = device.default_low_latency;
        p.hostApiSpecificStreamInfo = nullptr;
        last = Pa_IsFormatSupported(nullptr, &p, r);
        if (last != paFormatIsSupported) continue;
        channels = ch;  // read by the callback only once the stream runs
        last = Pa_OpenStream(&stream, nullptr, &p, r, paFramesPerBufferUnspecified, paClipOff, &Impl::callback, this);
        if (last == paNoError) {
          rate = r;
          queue.reset(size_t(std::ceil(kQueueSeconds * r)));
          return;
        }
        stream = nullptr;
      }
    }
    rate = 0;
    throw SinkError(who() + " (" + device.host_api + "): cannot open a float32 output stream at " +
                    std::to_string(wanted_rate) + " Hz" +
                    (rates.size() > 1 ? " or " + std::to_string(default_rate) + " Hz" : std::string()) + " (" +
                    pa_error_text(last) + ")");
  }

  // After the callback ended the stream (queue ran dry) or before the first effect.
  void restart() {
    PaError err = paNoError;
    // Not quietened: this runs on every effect after an idle spell, and stderr is shared with
    // the app's other threads (starting an open stream prints nothing).
    if (Pa_IsStreamStopped(stream) == 0) err = Pa_StopStream(stream);
    if (err == paNoError) err = Pa_StartStream(stream);
    if (err != paNoError) {
      queue.reset(queue.capacity());  // back to idle so that the next play() tries again
      throw SinkError(who() + ": cannot start the output stream (" + pa_error_text(err) + ")");
    }
  }
};

DevicePlayer::DevicePlayer(const std::string& name_filter) : impl_(std::make_unique<Impl>()) {
  impl_->session = PortAudioSession::acquire();
  const std::vector<AudioOutputDevice> devices = enumerate_output_devices();
  const std::string spec = name_filter.empty() ? "device" : "device:" + name_filter;
  if (devices.empty())
    throw InputError("haptic player '" + spec + "': PortAudio found no audio output device (host APIs probed: " +
                     host_api_names() + "); use wav:DIR to write the effects as WAV files instead");
  const AudioOutputDevice* chosen = nullptr;
  if (name_filter.empty()) {
    for (const auto& d : devices)
      if (d.is_default) chosen = &d;
    if (!chosen) chosen = &devices.front();
  } else {
    for (const auto& d : devices) {
      if (d.name.find(name_filter) != std::string::npos) {
        chosen = &d;
        break;
      }
    }
    if (!chosen) {
      std::string names;
      for (const auto& d : devices) names += (names.empty() ? "'" : ", '") + d.name + "'";
      throw InputError("haptic player '" + spec + "': no output device name contains '" + name_filter +
                       "' (output devices: " + names + ")");
    }
  }
  impl_->device = *chosen;
  impl_->open(Effect{}.sample_rate);
}

DevicePlayer::~DevicePlayer() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->close();
}

void DevicePlayer::play(const Effect& e) {
  e.validate();
  Impl& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  if (e.sample_rate != m.rate) {
    Effect at_stream_rate = e;
    at_stream_rate.sample_rate = m.rate;
    bool fits_stream = true;
    try {
      at_stream_rate.validate();
    } catch (const InputError&) {
      fits_stream = false;  // e.g. the carrier is above half the stream's rate
    }
    // Reopen when nothing is queued (the stream waits for its last buffer); while effects are
    // queued, only when this one cannot be played at the stream's rate (the queued ones are cut).
    if (m.queue.size() == 0 || !fits_stream) m.open(e.sample_rate);
  }
  Effect r = e;
  r.sample_rate = m.rate;
  std::vector<float> samples;
  try {
    samples = synthesize(r);
  } catch (const InputError& ex) {
    throw InputError(m.who() + " plays at " + std::to_string(m.rate) + " Hz (it does not take " +
                     std::to_string(e.sample_rate) + " Hz): " + ex.what());
  }
  const SampleQueue::PushResult pushed = m.queue.push(samples.data(), samples.size());
  if (!pushed.accepted) {
    char pending[64];
    std::snprintf(pending, sizeof pending, "%.1f s of effects already queued (capacity %.0f s)",
                  double(m.queue.size()) / m.rate, kQueueSeconds);
    throw SinkError(m.who() + ": " + pending + "; this " + kind_name(e.kind) + " effect was dropped");
  }
  if (pushed.woke_idle) m.restart();
}

std::string DevicePlayer::describe() const {
  return "device:" + impl_->device.name + " (" + impl_->device.host_api + ")";
}

const AudioOutputDevice& DevicePlayer::device() const { return impl_->device; }

size_t DevicePlayer::queued_samples() const { return impl_->queue.size(); }

uint64_t DevicePlayer::played_samples() const { return impl_->queue.pulled(); }

int DevicePlayer::stream_sample_rate() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->rate;
}

int DevicePlayer::stream_channels() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->channels;
}

}  // namespace handsight::haptics
