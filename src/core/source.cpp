// Source strings and calibrations: the parts of the source interface every layer shares.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "handsight/core/filestorage_guard.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/source.hpp"

namespace handsight {

SourceSpec SourceSpec::parse(const std::string& spec) {
  SourceSpec s;
  const auto colon = spec.find(':');
  if (spec.empty()) throw InputError("empty source string (try sim:glove, video:PATH, camera:0)");
  if (colon == std::string::npos) {
    // Bare words a user might type.
    if (spec == "stdin" || spec == "-") throw InputError("source '-' is not supported");
    throw InputError("source '" + spec + "': expected SCHEME:ARG, e.g. camera:0, video:PATH, sim:glove");
  }
  s.scheme = spec.substr(0, colon);
  std::string rest = spec.substr(colon + 1);
  // A stereo pair's parts carry their own options; everything after "stereo:" is its arg.
  const auto q = s.scheme == "stereo" ? std::string::npos : rest.find('?');
  s.arg = rest.substr(0, q);
  if (q != std::string::npos) {
    std::string opts = rest.substr(q + 1);
    size_t start = 0;
    while (start <= opts.size()) {
      const auto amp = opts.find('&', start);
      const std::string kv = opts.substr(start, amp == std::string::npos ? std::string::npos : amp - start);
      if (!kv.empty()) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          throw InputError("source '" + spec + "': option '" + kv + "' should be KEY=VALUE");
        s.options[kv.substr(0, eq)] = kv.substr(eq + 1);
      }
      if (amp == std::string::npos) break;
      start = amp + 1;
    }
  }
  return s;
}

std::string SourceSpec::option(const std::string& key, const std::string& fallback) const {
  auto it = options.find(key);
  return it == options.end() ? fallback : it->second;
}

double SourceSpec::option_number(const std::string& key, double fallback) const {
  auto it = options.find(key);
  if (it == options.end()) return fallback;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0')
    throw InputError("source option '" + key + "=" + it->second + "': not a number");
  return v;
}

SourceCalibration SourceCalibration::load(const std::string& path) {
  require_file(path, "calibration file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in && !in.eof()) throw InputError("calibration file '" + path + "': cannot be read");
  SourceCalibration c{text.str(), path};
  try {
    c.open();
  } catch (const InputError& e) {
    throw InputError("calibration file '" + path + "': " + e.what());
  }
  return c;
}

cv::FileStorage SourceCalibration::open() const {
  if (yaml.empty()) throw InputError("no calibration (give one with --calibration FILE)");
  check_filestorage_text(yaml, origin.empty() ? std::string("calibration") : "calibration " + origin);
  try {
    cv::FileStorage fs(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) throw InputError("not an OpenCV FileStorage document");
    if (!fs.root().isMap()) throw InputError("calibration: expected a map of keys at the top");
    return fs;
  } catch (const cv::Exception& e) {
    throw InputError("malformed calibration (" + e.err + ")");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    // OpenCV's parser throws more than cv::Exception on some malformed input (std::length_error
    // from a bad length: fuzz/palette.cpp): the file's error too.
    throw InputError("malformed calibration (" + std::string(e.what()) + ")");
  }
}

SourceControl check_control(const std::vector<SourceControl>& list, const std::string& name, double value,
                            const std::string& who) {
  const auto it = std::find_if(list.begin(), list.end(), [&](const SourceControl& c) { return c.name == name; });
  if (it == list.end()) {
    std::string known;
    for (const auto& c : list) known += (known.empty() ? "" : ", ") + c.name;
    throw InputError(who + ": no camera control '" + name + "' (" +
                     (known.empty() ? std::string("this source has none") : "controls: " + known) + ")");
  }
  if (!std::isfinite(value)) throw InputError(who + ": " + name + " must be a finite number");
  if (it->kind == SourceControl::Kind::Toggle && value != 0 && value != 1)
    throw InputError(fmt::format("{}: {} is on (1) or off (0), got {}", who, name, value));
  if (value < it->min || value > it->max)
    throw InputError(fmt::format("{}: {} must be in [{}, {}]{}, got {}", who, name, it->min, it->max,
                                 it->unit.empty() ? "" : " " + it->unit, value));
  return *it;
}

double Source::set_control(const std::string& name, double value) {
  check_control(controls(), name, value, info().spec);
  throw InputError(info().spec + ": control '" + name + "' cannot be set");  // listed but not settable: a source's bug
}

}  // namespace handsight
