// handsight haptics play EFFECT --out FILE.wav [--frequency F --duration S --amplitude A ...]
// handsight haptics play --json '{"haptic":"heartbeat","bpm":72}' --out FILE.wav
// Synthesises one haptic effect (seed 000 §3.6) and writes it as a WAV file.
#include <cmath>
#include <cstdio>
#include <map>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/haptics/effects.hpp"

namespace handsight::cli {

void register_haptics_commands(Cli& cli) {
  CLI::App* group = cli.root.add_subcommand("haptics", "synthesise glove haptic effects (heartbeat, impact, rumble, ramp, sine) to WAV");
  group->require_subcommand(1);
  struct Args {
    std::string effect, out, json;
  };
  auto a = std::make_shared<Args>();
  CLI::App* play = group->add_subcommand("play", "write one effect to a WAV file (16-bit PCM, mono)");
  play->add_option("effect", a->effect, "sine | heartbeat | impact (arrow) | rumble | ramp");
  play->add_option("--json", a->json, "the effect as a control-channel JSON command instead of EFFECT and flags");
  play->add_option("--out,-o", a->out, "WAV file to write")->required();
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
  play->callback([a, opts] {
    nlohmann::json cmd;
    if (!a->json.empty()) {
      if (!a->effect.empty() || !opts->empty()) throw InputError("haptics play: give either --json or EFFECT with flags, not both");
      try {
        cmd = nlohmann::json::parse(a->json);
      } catch (const nlohmann::json::parse_error& e) {
        throw InputError("--json: not valid JSON (" + std::string(e.what()) + ")");
      }
    } else {
      if (a->effect.empty()) throw InputError("haptics play: name an EFFECT (sine, heartbeat, impact, rumble, ramp) or give --json");
      cmd = {{"haptic", a->effect}};
      for (const auto& [k, v] : *opts) {
        std::string key = k;
        for (char& c : key)
          if (c == '-') c = '_';
        cmd[key] = v;
      }
    }
    const haptics::Effect e = haptics::effect_from_json(cmd);
    const std::vector<float> s = haptics::synthesize(e);
    haptics::write_wav(a->out, s, e.sample_rate);
    float peak = 0;
    for (float x : s) peak = std::max(peak, std::abs(x));
    std::printf("%s: %zu samples at %d Hz (%.3f s), carrier %.1f Hz, peak %.3f -> %s\n", haptics::kind_name(e.kind).c_str(),
                s.size(), e.sample_rate, e.duration, e.frequency, double(peak), a->out.c_str());
    std::printf("%s\n", haptics::to_json(e).dump().c_str());
  });
}

}  // namespace handsight::cli
