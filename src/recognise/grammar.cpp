// The visual grammar of seed 004 §4.3-4.4 (Fig. 10-12): locations, relations, sentences.
#include "handsight/recognise/grammar.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight::grammar {

uint16_t location_bit(const cv::Point2d& p, const cv::Rect2d& box) {
  auto cell = [](double v, double lo, double len) {
    if (!(len > 0)) return 0;
    return std::clamp(static_cast<int>(std::floor(4 * (v - lo) / len)), 0, 3);
  };
  const int col = cell(p.x, box.x, box.width), row = cell(p.y, box.y, box.height);
  return static_cast<uint16_t>(1u << ((3 - row) * 4 + col));
}

uint16_t mask_below(int row) {
  uint16_t m = 0;
  for (int r = row + 1; r < 4; ++r) m |= row_mask(r);
  return m;
}
uint16_t mask_above(int row) {
  uint16_t m = 0;
  for (int r = 0; r < row; ++r) m |= row_mask(r);
  return m;
}
uint16_t mask_right_of(int col) {
  uint16_t m = 0;
  for (int c = col + 1; c < 4; ++c) m |= col_mask(c);
  return m;
}
uint16_t mask_left_of(int col) {
  uint16_t m = 0;
  for (int c = 0; c < col; ++c) m |= col_mask(c);
  return m;
}

namespace {
int top_row(uint16_t l) {
  for (int r = 0; r < 4; ++r)
    if (l & row_mask(r)) return r;
  return -1;
}
int bottom_row(uint16_t l) {
  for (int r = 3; r >= 0; --r)
    if (l & row_mask(r)) return r;
  return -1;
}
int left_col(uint16_t l) {
  for (int c = 0; c < 4; ++c)
    if (l & col_mask(c)) return c;
  return -1;
}
int right_col(uint16_t l) {
  for (int c = 3; c >= 0; --c)
    if (l & col_mask(c)) return c;
  return -1;
}
const std::pair<const char*, Relation> kRelations[] = {
    {"any", Relation::Any},
    {"above", Relation::Above},
    {"below", Relation::Below},
    {"leftOf", Relation::LeftOf},
    {"rightOf", Relation::RightOf},
    {"aboveAndLeft", Relation::AboveAndLeft},
    {"aboveAndRight", Relation::AboveAndRight},
    {"belowAndLeft", Relation::BelowAndLeft},
    {"belowAndRight", Relation::BelowAndRight},
};
}  // namespace

std::optional<Relation> relation_from_string(const std::string& s) {
  for (const auto& [n, r] : kRelations)
    if (s == n) return r;
  return std::nullopt;
}
const char* to_string(Relation r) {
  for (const auto& [n, v] : kRelations)
    if (v == r) return n;
  return "any";
}

bool holds(Relation r, uint16_t a, uint16_t b) {
  if (r == Relation::Any) return true;
  if (!a || !b) return false;
  // Joint 1 above joint 2: some cell of HJL2 is in the rows below HJL1's top row (a mask).
  const bool above = (b & mask_below(top_row(a))) != 0;
  const bool below = (b & mask_above(bottom_row(a))) != 0;
  const bool left = (b & mask_right_of(left_col(a))) != 0;
  const bool right = (b & mask_left_of(right_col(a))) != 0;
  switch (r) {
    case Relation::Above: return above;
    case Relation::Below: return below;
    case Relation::LeftOf: return left;
    case Relation::RightOf: return right;
    case Relation::AboveAndLeft: return above && left;
    case Relation::AboveAndRight: return above && right;
    case Relation::BelowAndLeft: return below && left;
    case Relation::BelowAndRight: return below && right;
    case Relation::Any: return true;
  }
  return false;
}

bool seed_relation_above(uint16_t hjl1, uint16_t hjl2) {
  if (hjl1 >= 16384) {                          // the first HJ is UP positioned
    const uint16_t masked = hjl2 & 255;         // 0000000011111111
    if (((masked >> 2) & 1) == 1) return true;  // the second bit in HJL2
  }
  return false;
}

// ----------------------------------------------------------------------------- parsing

namespace {

[[noreturn]] void fail(const std::string& origin, const YAML::Node& n, const std::string& what) {
  const auto m = n.Mark();
  throw InputError(fmt::format("grammar '{}' line {}: {}", origin, m.is_null() ? 0 : m.line + 1, what));
}

std::string trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(s.begin());
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

std::vector<std::string> joints_of(const std::string& origin, const YAML::Node& n, const std::string& key) {
  std::vector<std::string> out;
  if (n.IsSequence()) {
    for (const auto& e : n) {
      if (!e.IsScalar()) fail(origin, e, "key '" + key + "': each joint must be a name");
      out.push_back(trim(e.as<std::string>()));
    }
  } else if (n.IsScalar()) {  // the seed's "thumb, fist"
    std::string s = n.as<std::string>(), cur;
    for (char c : s + ",") {
      if (c == ',') {
        if (!trim(cur).empty()) out.push_back(trim(cur));
        cur.clear();
      } else {
        cur += c;
      }
    }
  } else {
    fail(origin, n, "key '" + key + "': expected a list of joint names or \"a, b\"");
  }
  for (const auto& j : out)
    if (j.empty()) fail(origin, n, "key '" + key + "': empty joint name");
  return out;
}

Relation relation_of(const std::string& origin, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(origin, n, "key '" + key + "': expected a relation name");
  const auto r = relation_from_string(trim(n.as<std::string>()));
  if (!r) {
    std::string names;
    for (const auto& [k, v] : kRelations) names += (names.empty() ? "" : ", ") + std::string(k);
    fail(origin, n, fmt::format("key '{}': unknown relation '{}' (known: {})", key, n.as<std::string>(), names));
  }
  return *r;
}

/// A map key as text: a key that is a list or a map (`? [a, b]: x`) is an error naming its line.
std::string key_of(const std::string& origin, const YAML::Node& k) {
  if (!k.IsScalar()) fail(origin, k, "a key must be a name, not a list or a map");
  return k.as<std::string>();
}

std::string scalar(const std::string& origin, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) fail(origin, n, "key '" + key + "': expected a single value");
  return trim(n.as<std::string>());
}

double number(const std::string& origin, const YAML::Node& n, const std::string& key, double lo, double hi) {
  const std::string s = scalar(origin, n, key);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !(v >= lo && v <= hi))
    fail(origin, n, fmt::format("key '{}': expected a number in [{}, {}], got '{}'", key, lo, hi, s));
  return v;
}

Grammar parse_grammar_checked(const std::string& text, const std::string& origin);

}  // namespace

Grammar parse_grammar(const std::string& text, const std::string& origin) {
  try {
    return parse_grammar_checked(text, origin);
  } catch (const YAML::Exception& e) {
    // Whatever yaml-cpp still refuses (a conversion the checks above did not foresee) is the
    // file's error too, never an escaped foreign exception.
    throw InputError(fmt::format("grammar '{}' line {}: {}", origin, e.mark.line + 1, e.msg));
  }
}

namespace {

Grammar parse_grammar_checked(const std::string& text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("grammar '{}' line {}: not valid YAML ({})", origin, e.mark.line + 1, e.msg));
  }
  Grammar g;
  g.origin = origin;
  if (!root.IsMap()) throw InputError("grammar '" + origin + "': expected a map with the key 'gestures'");
  for (const auto& kv : root) {
    const std::string k = key_of(origin, kv.first);
    if (k != "gestures" && k != "version") fail(origin, kv.first, "unknown key '" + k + "' (expected 'gestures')");
  }
  const YAML::Node list = root["gestures"];
  if (!list || !list.IsSequence()) throw InputError("grammar '" + origin + "': key 'gestures' must be a list");
  static const std::set<std::string> known = {"name",        "nameG",           "min_fingers",        "HJs",
                                              "pose",        "beginning_pose",  "beginning_relation", "beginning_HJs",
                                              "ending_pose", "ending_relation", "ending_HJs",         "runtime"};
  std::set<std::string> names;
  for (const auto& item : list) {
    if (!item.IsMap()) fail(origin, item, "each gesture must be a map (name, HJs, beginning_..., ending_..., runtime)");
    GestureSentence s;
    s.line = item.Mark().line + 1;
    bool has_begin_joints = false, has_end = false, has_end_joints = false;
    for (const auto& kv : item) {
      const std::string k = key_of(origin, kv.first);
      if (!known.count(k)) {
        std::string all;
        for (const auto& n : known) all += (all.empty() ? "" : ", ") + n;
        fail(origin, kv.first, "unknown key '" + k + "' (known: " + all + ")");
      }
    }
    for (const char* key : {"name", "nameG"})
      if (item[key]) s.name = scalar(origin, item[key], key);
    if (s.name.empty()) fail(origin, item, "key 'name': every gesture needs a name");
    if (!names.insert(s.name).second) fail(origin, item, "key 'name': gesture '" + s.name + "' is declared twice");
    if (item["min_fingers"])
      s.min_fingers = static_cast<int>(number(origin, item["min_fingers"], "min_fingers", 0, 10));
    if (item["HJs"]) s.joints = joints_of(origin, item["HJs"], "HJs");
    if (item["runtime"]) s.runtime_ms = number(origin, item["runtime"], "runtime", 0, 3.6e6);
    if (item["pose"]) s.begin.pose = s.end.pose = scalar(origin, item["pose"], "pose");
    if (item["beginning_HJs"])
      s.begin.joints = joints_of(origin, item["beginning_HJs"], "beginning_HJs"), has_begin_joints = true;
    if (item["beginning_relation"])
      s.begin.relation = relation_of(origin, item["beginning_relation"], "beginning_relation");
    if (item["beginning_pose"]) s.begin.pose = scalar(origin, item["beginning_pose"], "beginning_pose");
    if (!has_begin_joints) s.begin.joints = s.joints;
    PoseSpec end = s.begin;
    if (item["ending_HJs"])
      end.joints = joints_of(origin, item["ending_HJs"], "ending_HJs"), has_end = has_end_joints = true;
    if (item["ending_relation"])
      end.relation = relation_of(origin, item["ending_relation"], "ending_relation"), has_end = true;
    if (item["ending_pose"]) end.pose = scalar(origin, item["ending_pose"], "ending_pose"), has_end = true;
    if (has_end && !has_end_joints && !item["ending_relation"]) end.relation = s.begin.relation;
    s.end = end;
    for (const PoseSpec* p : {&s.begin, &s.end})
      if (p->relation != Relation::Any && p->joints.size() < 2)
        fail(origin, item, "gesture '" + s.name + "': a relation needs two joints (beginning_HJs / ending_HJs)");
    if (s.begin.joints.empty() && s.begin.pose.empty() && s.end.joints.empty() && s.end.pose.empty())
      fail(origin, item, "gesture '" + s.name + "': says nothing to recognise (give HJs or pose)");
    g.gestures.push_back(std::move(s));
  }
  return g;
}

}  // namespace

Grammar load_grammar(const std::string& path) {
  require_file(path, "grammar file");
  return parse_grammar(read_file(path), path);
}

// ----------------------------------------------------------------------------- matching

bool matches(const PoseSpec& spec, int min_fingers, const PoseObservation& obs) {
  if (!obs.hand) return false;
  if (obs.fingers < min_fingers) return false;
  if (!spec.pose.empty() && spec.pose != obs.pose) return false;
  std::vector<uint16_t> loc(spec.joints.size(), 0);
  for (size_t i = 0; i < spec.joints.size(); ++i) {
    for (const auto& j : obs.joints)
      if (j.type == spec.joints[i]) loc[i] |= j.location;
    if (!loc[i]) return false;
  }
  if (spec.relation != Relation::Any && loc.size() >= 2) return holds(spec.relation, loc[0], loc[1]);
  return true;
}

GrammarRunner::GrammarRunner(Grammar g) : g_(std::move(g)), st_(g_.gestures.size()) {}

std::vector<GestureHit> GrammarRunner::update(const PoseObservation& obs, int64_t frame, double t) {
  std::vector<GestureHit> hits;
  for (size_t i = 0; i < g_.gestures.size(); ++i) {
    const auto& s = g_.gestures[i];
    State& st = st_[i];
    const bool b = matches(s.begin, s.min_fingers, obs);
    if (!s.dynamic()) {
      // Static: one event per run of the pose, [first, last] frame; a run longer than
      // runtime_ms is reported every runtime_ms (a held pose keeps being announced).
      if (b) {
        if (!st.active) st.active = true, st.t0 = t, st.f0 = frame;
        st.t_last = t, st.f_last = frame;
        if (s.runtime_ms > 0 && (t - st.t0) * 1000 >= s.runtime_ms) {
          hits.push_back({s.name, false, st.t0, t, st.f0, frame});
          st.active = false;
        }
      } else if (st.active) {
        st.active = false;
        hits.push_back({s.name, false, st.t0, st.t_last, st.f0, st.f_last});
      }
      continue;
    }
    // Dynamic: remember the last time the beginning pose held; the ending pose completes it.
    if (b)
      st.active = true, st.t0 = t, st.f0 = frame;
    else if (st.active && matches(s.end, s.min_fingers, obs)) {
      if ((t - st.t0) * 1000 <= s.runtime_ms) hits.push_back({s.name, true, st.t0, t, st.f0, frame});
      st.active = false;
    }
    if (st.active && (t - st.t0) * 1000 > s.runtime_ms) st.active = false;
  }
  return hits;
}

std::vector<GestureHit> GrammarRunner::finish() {
  std::vector<GestureHit> hits;
  for (size_t i = 0; i < g_.gestures.size(); ++i) {
    State& st = st_[i];
    if (!g_.gestures[i].dynamic() && st.active)
      hits.push_back({g_.gestures[i].name, false, st.t0, st.t_last, st.f0, st.f_last});
    st.active = false;
  }
  return hits;
}

}  // namespace handsight::grammar
