// handsight haptics play EFFECT --out FILE.wav [--frequency F --duration S --amplitude A ...]
// handsight haptics play --json '{"haptic":"heartbeat","bpm":72}' --out FILE.wav
// handsight haptics play EFFECT --device [device | device:NAME]   (plays it on an audio output)
// handsight haptics devices                                        (lists the output devices)
// Synthesises one haptic effect (seed 000 §3.6) and writes it as a WAV file and/or plays it.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/output/haptics.hpp"

namespace handsight::cli {

void register_haptics_commands(Cli& cli) {
  CLI::App* group = cli.root.add_subcommand(
      "haptics", "synthesise glove haptic effects (heartbeat, impact, rumble, ramp, sine) to WAV or an audio device");
  group->require_subcommand(1);
  struct Args {
    std::string effect, out, json, device;
  };
  auto a = std::make_shared<Args>();
  CLI::App* play = group->add_subcommand(
      "play", "write one effect to a WAV file (16-bit PCM, mono) and/or play it on an audio device");
  play->add_option("effect", a->effect, "sine | heartbeat | impact (arrow) | rumble | ramp");
  play->add_option("--json", a->json, "the effect as a control-channel JSON command instead of EFFECT and flags");
  play->add_option("--out,-o", a->out, "WAV file to write");
  play->add_option("--device", a->device,
                   "play on an audio output: 'device' (the default one) or 'device:NAME' (see `haptics devices`)")
      ->expected(0, 1)
      ->default_str("device");
  static const char* kFields[][2] = {{"frequency", "carrier frequency, Hz"},
                                     {"duration", "seconds"},
                                     {"amplitude", "peak amplitude [0, 1]"},
                                     {"attack", "attack time, s"},
                                     {"decay", "decay time (impact/heartbeat: exponential time constant), s"},
                                     {"sustain", "sustain level [0, 1] (sine, rumble)"},
                                     {"release", "release time, s (sine, rumble)"},
                                     {"bpm", "heartbeat rate, beats per minute"},
                                     {"start-level", "ramp start level [0, 1]"},
                                     {"end-level", "ramp end level [0, 1]"},
                                     {"sample-rate", "samples per second"}};
  auto opts = std::make_shared<std::map<std::string, double>>();
  for (const auto& f : kFields) {
    const std::string key = f[0];
    play->add_option_function<double>(
        "--" + key, [opts, key](double v) { (*opts)[key] = v; }, f[1]);
  }
  play->callback([a, opts, play] {
    nlohmann::json cmd;
    if (!a->json.empty()) {
      if (!a->effect.empty() || !opts->empty())
        throw InputError("haptics play: give either --json or EFFECT with flags, not both");
      try {
        cmd = nlohmann::json::parse(a->json);
      } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range (1e999)
        throw InputError("--json: not valid JSON (" + std::string(e.what()) + ")");
      }
    } else {
      if (a->effect.empty())
        throw InputError("haptics play: name an EFFECT (sine, heartbeat, impact, rumble, ramp) or give --json");
      cmd = {{"haptic", a->effect}};
      for (const auto& [k, v] : *opts) {
        std::string key = k;
        for (char& c : key)
          if (c == '-') c = '_';
        cmd[key] = v;
      }
    }
    const bool to_device = play->count("--device") > 0;
    if (a->out.empty() && !to_device) throw InputError("haptics play: give --out FILE.wav and/or --device");
    const haptics::Effect e = haptics::effect_from_json(cmd);
    std::unique_ptr<haptics::HapticPlayer> player;  // opened first: a missing device fails before any output
    if (to_device) {
      const std::string spec = a->device.empty() ? "device" : a->device;
      if (spec != "device" && spec.rfind("device:", 0) != 0)
        throw InputError("--device '" + spec + "': expected device or device:NAME");
      player = haptics::open_haptic_player(spec);
    }
    const std::vector<float> s = haptics::synthesize(e);
    float peak = 0;
    for (float x : s) peak = std::max(peak, std::abs(x));
    const std::string where = a->out.empty() ? std::string() : " -> " + a->out;
    if (!a->out.empty()) haptics::write_wav(a->out, s, e.sample_rate);
    std::printf("%s: %zu samples at %d Hz (%.3f s), carrier %.1f Hz, peak %.3f%s\n", haptics::kind_name(e.kind).c_str(),
                s.size(), e.sample_rate, e.duration, e.frequency, double(peak), where.c_str());
    std::printf("%s\n", haptics::to_json(e).dump().c_str());
    if (player) {
      auto* dev = dynamic_cast<haptics::DevicePlayer*>(player.get());
      player->play(e);
      std::printf("playing on %s\n", player->describe().c_str());
      std::fflush(stdout);
      // play() only queues: wait until the callback took every sample (bounded by the effect's
      // duration plus slack), then the player's destructor lets the device's buffers drain.
      const auto limit = std::chrono::steady_clock::now() + std::chrono::duration<double>(e.duration + 5.0);
      while (dev && dev->queued_samples() > 0 && std::chrono::steady_clock::now() < limit)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });

  CLI::App* devices =
      group->add_subcommand("devices", "list the audio output devices PortAudio finds (for haptics=device:NAME)");
  devices->callback([] {
    const std::vector<haptics::AudioOutputDevice> list = haptics::list_output_devices();
    if (list.empty()) {
      std::printf("no audio output device found; use haptics=wav:DIR to write the effects as WAV files\n");
      return;
    }
    for (const auto& d : list)
      std::printf("%3d  %-40s  %-6s  %3d ch  %6.0f Hz%s\n", d.index, d.name.c_str(), d.host_api.c_str(),
                  d.max_output_channels, d.default_sample_rate, d.is_default ? "  (default)" : "");
  });
}

}  // namespace handsight::cli
