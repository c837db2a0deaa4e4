// Effect synthesis and the JSON control-channel commands (see effects.hpp).
#include "handsight/output/haptics.hpp"

#include <cmath>
#include <set>

#include "handsight/core/error.hpp"

namespace handsight::haptics {

namespace {
constexpr double kTwoPi = 6.28318530717958647692;
}

std::string kind_name(EffectKind k) {
  switch (k) {
    case EffectKind::Sine: return "sine";
    case EffectKind::Heartbeat: return "heartbeat";
    case EffectKind::Impact: return "impact";
    case EffectKind::Rumble: return "rumble";
    case EffectKind::Ramp: return "ramp";
  }
  return "?";
}

EffectKind kind_from_name(const std::string& name) {
  if (name == "sine") return EffectKind::Sine;
  if (name == "heartbeat") return EffectKind::Heartbeat;
  if (name == "impact" || name == "arrow") return EffectKind::Impact;
  if (name == "rumble") return EffectKind::Rumble;
  if (name == "ramp") return EffectKind::Ramp;
  throw InputError("haptic effect '" + name + "': unknown (known: sine, heartbeat, impact, arrow, rumble, ramp)");
}

Effect default_effect(EffectKind k) {
  Effect e;
  e.kind = k;
  switch (k) {
    case EffectKind::Sine: e.frequency = 150; break;
    case EffectKind::Rumble:
      e.frequency = 60;
      e.envelope = {0.05, 0.1, 0.9, 0.1};
      break;
    case EffectKind::Ramp: e.frequency = 120; break;
    case EffectKind::Impact:
      e.frequency = 180;
      e.duration = 0.4;
      e.envelope = {0.002, 0.06, 0, 0};
      break;
    case EffectKind::Heartbeat:
      e.frequency = 50;
      e.duration = 2.0;
      e.envelope = {0.005, 0.04, 0, 0};
      break;
  }
  return e;
}

void Effect::validate() const {
  auto bad = [&](const std::string& what) { throw InputError("haptic " + kind_name(kind) + ": " + what); };
  if (sample_rate < 4000 || sample_rate > 192000)
    bad("sample_rate must be in [4000, 192000] Hz, got " + std::to_string(sample_rate));
  if (!(frequency > 0 && frequency < sample_rate / 2.0))
    bad("frequency must be in (0, " + std::to_string(sample_rate / 2) + ") Hz, got " + std::to_string(frequency));
  if (!(amplitude >= 0 && amplitude <= 1)) bad("amplitude must be in [0, 1], got " + std::to_string(amplitude));
  if (!(duration > 0 && duration <= 30)) bad("duration must be in (0, 30] s, got " + std::to_string(duration));
  const Envelope& v = envelope;
  if (!(v.attack >= 0 && v.decay >= 0 && v.release >= 0)) bad("attack, decay and release must be >= 0 s");
  if (!(v.sustain >= 0 && v.sustain <= 1)) bad("sustain must be in [0, 1], got " + std::to_string(v.sustain));
  if (kind == EffectKind::Sine || kind == EffectKind::Rumble) {
    if (v.attack + v.decay + v.release > duration + 1e-12)
      bad("attack + decay + release (" + std::to_string(v.attack + v.decay + v.release) + " s) exceed the duration (" +
          std::to_string(duration) + " s)");
  }
  if (kind == EffectKind::Impact || kind == EffectKind::Heartbeat) {
    if (!(v.decay > 0)) bad("decay (the pulse's time constant) must be > 0 s");
  }
  if (kind == EffectKind::Heartbeat && !(rate_bpm >= 20 && rate_bpm <= 300))
    bad("bpm must be in [20, 300], got " + std::to_string(rate_bpm));
  if (kind == EffectKind::Ramp && !(start_level >= 0 && start_level <= 1 && end_level >= 0 && end_level <= 1))
    bad("start_level and end_level must be in [0, 1]");
}

size_t Effect::sample_count() const { return size_t(std::llround(duration * sample_rate)); }

namespace {

// Impact-shaped pulse starting at t = 0: linear attack then exponential decay.
double pulse(double t, double attack, double decay) {
  if (t < 0) return 0;
  if (t < attack) return t / attack;
  return std::exp(-(t - attack) / decay);
}

// Attack-decay-sustain part (A = 0 or D = 0 skip their phase: t < 0 never holds).
double ads(const Envelope& v, double t) {
  if (t < v.attack) return t / v.attack;
  if (t < v.attack + v.decay) return 1.0 - (1.0 - v.sustain) * (t - v.attack) / v.decay;
  return v.sustain;
}

// ADSR: the release ramps linearly to 0 at the end from the level reached when it starts.
double adsr(const Envelope& v, double duration, double t) {
  if (t < 0 || t > duration) return 0;
  const double release_start = duration - v.release;
  if (v.release > 0 && t > release_start) return ads(v, release_start) * (duration - t) / v.release;
  return ads(v, t);
}

}  // namespace

double envelope_at(const Effect& e, double t) {
  if (t < 0 || t > e.duration) return 0;
  const Envelope& v = e.envelope;
  switch (e.kind) {
    case EffectKind::Sine: return adsr(v, e.duration, t);
    case EffectKind::Rumble: {
      const double m =
          (std::sin(kTwoPi * 7.3 * t) + std::sin(kTwoPi * 11.1 * t + 1.0) + std::sin(kTwoPi * 17.9 * t + 2.0)) / 3.0;
      return adsr(v, e.duration, t) * (0.65 + 0.35 * m);
    }
    case EffectKind::Ramp: return e.start_level + (e.end_level - e.start_level) * t / e.duration;
    case EffectKind::Impact: return pulse(t, v.attack, v.decay);
    case EffectKind::Heartbeat: {
      const double period = 60.0 / e.rate_bpm;
      const double phase = std::fmod(t, period);
      // This beat's lub + dub, plus the tail of the previous beat's dub.
      double s = pulse(phase, v.attack, v.decay) + 0.6 * pulse(phase - 0.3 * period, v.attack, v.decay);
      if (t >= period) s += 0.6 * pulse(phase + 0.7 * period, v.attack, v.decay);
      return std::min(1.0, s);
    }
  }
  return 0;
}

std::vector<float> synthesize(const Effect& e) {
  e.validate();
  const size_t n = e.sample_count();
  std::vector<float> out(n);
  const double w = kTwoPi * e.frequency / e.sample_rate;
  for (size_t i = 0; i < n; ++i) {
    const double t = double(i) / e.sample_rate;
    out[i] = float(e.amplitude * envelope_at(e, t) * std::sin(w * double(i)));
  }
  return out;
}

// ------------------------------------------------------------------ JSON commands

bool is_haptic_command(const nlohmann::json& j) { return j.is_object() && j.contains("haptic"); }

Effect effect_from_json(const nlohmann::json& j) {
  if (!j.is_object())
    throw InputError("haptic command: expected a JSON object like {\"haptic\":\"heartbeat\",\"frequency\":60}");
  if (!j.contains("haptic")) throw InputError("haptic command: missing \"haptic\" (the effect name)");
  if (!j["haptic"].is_string()) throw InputError("haptic command: \"haptic\" must be a string (the effect name)");
  Effect e = default_effect(kind_from_name(j["haptic"].get<std::string>()));
  static const std::set<std::string> known = {"haptic", "frequency",   "amplitude", "duration",
                                              "attack", "decay",       "sustain",   "release",
                                              "bpm",    "start_level", "end_level", "sample_rate"};
  for (const auto& [key, value] : j.items()) {
    if (!known.count(key))
      throw InputError("haptic command: unknown key \"" + key +
                       "\" (known: frequency, amplitude, duration, attack, decay, sustain, release, bpm, start_level, "
                       "end_level, sample_rate)");
    if (key == "haptic") continue;
    if (!value.is_number()) throw InputError("haptic command: \"" + key + "\" must be a number, got " + value.dump());
    const double v = value.get<double>();
    if (key == "frequency")
      e.frequency = v;
    else if (key == "amplitude")
      e.amplitude = v;
    else if (key == "duration")
      e.duration = v;
    else if (key == "attack")
      e.envelope.attack = v;
    else if (key == "decay")
      e.envelope.decay = v;
    else if (key == "sustain")
      e.envelope.sustain = v;
    else if (key == "release")
      e.envelope.release = v;
    else if (key == "bpm")
      e.rate_bpm = v;
    else if (key == "start_level")
      e.start_level = v;
    else if (key == "end_level")
      e.end_level = v;
    else if (key == "sample_rate") {
      if (v != std::floor(v)) throw InputError("haptic command: \"sample_rate\" must be an integer");
      e.sample_rate = int(v);
    }
  }
  e.validate();
  return e;
}

Effect parse_haptic_command(const std::string& line) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& ex) {  // parse_error, and out_of_range for a number like 1e999
    throw InputError("haptic command: not valid JSON (" + std::string(ex.what()) + ")");
  }
  return effect_from_json(j);
}

nlohmann::json to_json(const Effect& e) {
  nlohmann::json j = {{"haptic", kind_name(e.kind)}, {"frequency", e.frequency},    {"amplitude", e.amplitude},
                      {"duration", e.duration},      {"attack", e.envelope.attack}, {"decay", e.envelope.decay},
                      {"sample_rate", e.sample_rate}};
  if (e.kind == EffectKind::Sine || e.kind == EffectKind::Rumble) {
    j["sustain"] = e.envelope.sustain;
    j["release"] = e.envelope.release;
  }
  if (e.kind == EffectKind::Heartbeat) j["bpm"] = e.rate_bpm;
  if (e.kind == EffectKind::Ramp) {
    j["start_level"] = e.start_level;
    j["end_level"] = e.end_level;
  }
  return j;
}

}  // namespace handsight::haptics
