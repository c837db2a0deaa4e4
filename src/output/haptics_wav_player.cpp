// WAV files through libsndfile and the haptic players (see effects.hpp).
#include <sndfile.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/output/haptics.hpp"

namespace fs = std::filesystem;

namespace handsight::haptics {

void write_wav(const std::string& path, const std::vector<float>& samples, int sample_rate) {
  if (sample_rate <= 0) throw InputError("WAV '" + path + "': sample rate must be positive");
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const fs::path tmp = temp_sibling(target);
  SF_INFO info{};
  info.samplerate = sample_rate;
  info.channels = 1;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
  if (!f) throw Error("WAV '" + path + "': cannot write (" + std::string(sf_strerror(nullptr)) + ")");
  sf_command(f, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  const sf_count_t n = sf_write_float(f, samples.data(), sf_count_t(samples.size()));
  const int close_rc = sf_close(f);
  if (n != sf_count_t(samples.size()) || close_rc != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw Error("WAV '" + path + "': short write (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw Error("WAV '" + path + "': cannot rename the temporary file into place");
  }
}

std::vector<float> read_wav(const std::string& path, int* sample_rate) {
  require_file(path, "sound file");
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) throw InputError("sound file '" + path + "': " + std::string(sf_strerror(nullptr)));
  std::vector<float> inter(size_t(info.frames) * size_t(std::max(1, info.channels)));
  const sf_count_t got = sf_readf_float(f, inter.data(), info.frames);
  sf_close(f);
  if (got != info.frames) throw InputError("sound file '" + path + "': truncated");
  std::vector<float> out(size_t(info.frames));
  for (size_t i = 0; i < out.size(); ++i) out[i] = inter[i * size_t(info.channels)];
  if (sample_rate) *sample_rate = info.samplerate;
  return out;
}

WavFilePlayer::WavFilePlayer(std::string folder) : folder_(std::move(folder)) {
  if (folder_.empty()) throw InputError("haptic player wav:DIR needs a folder");
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec || !fs::is_directory(folder_)) throw SinkError("haptic player: cannot create folder '" + folder_ + "'");
}

void WavFilePlayer::play(const Effect& e) {
  const std::vector<float> samples = synthesize(e);
  char name[64];
  std::snprintf(name, sizeof name, "haptic_%04d_%s.wav", count_, kind_name(e.kind).c_str());
  const fs::path file = fs::path(folder_) / name;
  write_wav(file.string(), samples, e.sample_rate);
  nlohmann::json line = {{"index", count_}, {"file", name}, {"samples", samples.size()}, {"effect", to_json(e)}};
  std::ofstream log(fs::path(folder_) / "haptics.jsonl", std::ios::app);
  if (!log) throw SinkError("haptic player: cannot append to '" + (fs::path(folder_) / "haptics.jsonl").string() + "'");
  log << line.dump() << "\n";
  ++count_;
}

std::unique_ptr<HapticPlayer> open_haptic_player(const std::string& spec) {
  if (spec == "none" || spec.empty()) return std::make_unique<NullPlayer>();
  if (spec.rfind("wav:", 0) == 0) return std::make_unique<WavFilePlayer>(spec.substr(4));
  if (spec == "device") return std::make_unique<DevicePlayer>();
  if (spec.rfind("device:", 0) == 0) {
    const std::string name = spec.substr(7);
    if (name.empty())
      throw InputError(
          "haptic player 'device:': name a device (see `handsight haptics devices`), or use plain 'device'");
    return std::make_unique<DevicePlayer>(name);
  }
  throw InputError("haptic player '" + spec + "': expected none, wav:DIR, device or device:NAME");
}

}  // namespace handsight::haptics
