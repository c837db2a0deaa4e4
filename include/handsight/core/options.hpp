#pragma once
// Typed options: one table per app and per stage (key, field, default, range, unit, one-line
// doc). Config files, `--set KEY=VALUE`, `handsight run APP --help-config` and the studio's
// settings page all read the same table, so a key is declared exactly once.
//
//   struct MyOptions { int radius = 5; double gain = 1.0; bool draw = true; };
//   const OptionSchema<MyOptions>& schema() {
//     static const auto s = OptionSchema<MyOptions>("my")
//         .add("radius", &MyOptions::radius, 1, 100, "px", "search radius")
//         .add("gain", &MyOptions::gain, 0.0, 10.0, "", "output gain")
//         .add("draw", &MyOptions::draw, "draw the overlay").live();  // taken while running
//     return s;
//   }
//   MyOptions o = schema().read(config);   // throws InputError naming the key and its range
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "handsight/core/config.hpp"
#include "handsight/core/error.hpp"

namespace handsight {

/// One row of an options table, type-erased: what --help-config, the studio and the
/// unknown-key check read.
struct OptionInfo {
  std::string key;
  std::string type;   ///< "int", "number", "bool", "string" or "choice"
  std::string value;  ///< the default, as text
  std::string range;  ///< e.g. "[1, 100]", "true|false", "glove|largest"; "" = any
  std::string unit;   ///< e.g. "px", "ms"; "" = none
  std::string doc;    ///< one line
  std::string owner;  ///< the app or stage that declared it
  /// A running app takes a change without being made anew (App::apply_live_options); the
  /// studio restarts the app for a change of any other key.
  bool live = false;
  nlohmann::json to_json() const;
};

/// The table as aligned text (key, type, default, range, unit, doc), one row per key.
std::string format_option_table(const std::vector<OptionInfo>& rows);
/// The table as a JSON array of OptionInfo objects (the studio's settings page).
nlohmann::json option_table_json(const std::vector<OptionInfo>& rows);
/// Throws InputError for each key the config sets that no row declares (naming the key, the
/// closest known key, and `--help-config`). `who` names the app in the message.
void check_known_keys(const Config& config, const std::vector<OptionInfo>& rows, const std::string& who);

template <class Options>
class OptionSchema {
 public:
  explicit OptionSchema(std::string owner) : owner_(std::move(owner)) {}

  /// A whole number in [lo, hi].
  OptionSchema& add(const char* key, int Options::*field, int lo, int hi, const char* unit, const char* doc) {
    return add_ranged<int>(key, field, lo, hi, unit, doc, "int");
  }
  /// A real number in [lo, hi] (NaN is rejected).
  OptionSchema& add(const char* key, double Options::*field, double lo, double hi, const char* unit, const char* doc) {
    return add_ranged<double>(key, field, lo, hi, unit, doc, "number");
  }
  /// true/false (also 1/0, yes/no, on/off).
  OptionSchema& add(const char* key, bool Options::*field, const char* doc) {
    return add_unranged(key, field, "bool", Options{}.*field ? "true" : "false", "true|false", doc);
  }
  /// Free text (a path, a device name, ...).
  OptionSchema& add(const char* key, std::string Options::*field, const char* doc) {
    return add_unranged(key, field, "string", Options{}.*field, "", doc);
  }
  /// One of a fixed set of names, stored as an enum (or any value type).
  template <class E>
  OptionSchema& add_choice(const char* key, E Options::*field, std::vector<std::pair<std::string, E>> choices,
                           const char* doc) {
    const Options d{};
    std::string range, value;
    for (const auto& [name, v] : choices) {
      range += (range.empty() ? "" : "|") + name;
      if (v == d.*field) value = name;
    }
    rows_.push_back({key, "choice", value, range, "", doc, owner_, false});
    readers_.push_back([key = std::string(key), field, choices, range, owner = owner_](const Config& c, Options& o) {
      if (!c.has(key)) return;
      const std::string got = c.get(key, std::string());
      for (const auto& [name, v] : choices)
        if (name == got) return void(o.*field = v);
      throw InputError(owner + ": " + key + " must be one of " + range + ", got '" + got + "'");
    });
    return *this;
  }
  /// Rows of another table (a stage's options inside an app's), read into a member.
  template <class Sub>
  OptionSchema& include(Sub Options::*member, const OptionSchema<Sub>& sub) {
    for (const auto& r : sub.rows()) rows_.push_back(r);
    readers_.push_back([member, &sub](const Config& c, Options& o) { sub.read_into(c, o.*member); });
    return *this;
  }

  /// Marks the row added last as live: the app re-reads it while running (App::apply_live_options).
  OptionSchema& live() {
    if (rows_.empty()) throw Error(owner_ + ": live() before any add()");
    rows_.back().live = true;
    return *this;
  }

  /// Options{} with every key the config sets applied. Throws InputError naming the key and
  /// its range for a value out of range or of the wrong type.
  Options read(const Config& c) const {
    Options o{};
    read_into(c, o);
    return o;
  }
  void read_into(const Config& c, Options& o) const {
    for (const auto& r : readers_) r(c, o);
  }
  const std::vector<OptionInfo>& rows() const { return rows_; }
  const std::string& owner() const { return owner_; }

 private:
  /// A value Config::get reads as it is (bool, string): no range to check.
  template <class T>
  OptionSchema& add_unranged(const char* key, T Options::*field, const char* type, std::string value, const char* range,
                             const char* doc) {
    rows_.push_back({key, type, std::move(value), range, "", doc, owner_, false});
    readers_.push_back(
        [key = std::string(key), field](const Config& c, Options& o) { o.*field = c.get(key, o.*field); });
    return *this;
  }
  template <class T>
  OptionSchema& add_ranged(const char* key, T Options::*field, T lo, T hi, const char* unit, const char* doc,
                           const char* type) {
    const Options d{};
    rows_.push_back({key, type, fmt::format("{}", d.*field), fmt::format("[{}, {}]", lo, hi), unit, doc, owner_,
                     false});
    readers_.push_back(
        [key = std::string(key), field, lo, hi, unit = std::string(unit), owner = owner_](const Config& c, Options& o) {
          const T v = c.get(key, o.*field);
          if (!(v >= lo && v <= hi))  // NaN fails too
            throw InputError(fmt::format("{}: {} must be in [{}, {}]{}, got {}", owner, key, lo, hi,
                                         unit.empty() ? "" : " " + unit, v));
          o.*field = v;
        });
    return *this;
  }

  std::string owner_;
  std::vector<OptionInfo> rows_;
  std::vector<std::function<void(const Config&, Options&)>> readers_;
};

}  // namespace handsight
