#include "handsight/core/config.hpp"
#include "handsight/core/filestorage_guard.hpp"

#include <algorithm>
#include <cstdlib>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight {

Config Config::load(const std::string& path) {
  Config c;
  c.path_ = path;
  c.fs_ = open_filestorage_file(path, "config file");
  return c;
}

void Config::set_override(const std::string& key, const std::string& value) { overrides_[key] = value; }

void Config::set_override(const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos || eq == 0) throw InputError("--set '" + kv + "': expected KEY=VALUE");
  overrides_[kv.substr(0, eq)] = kv.substr(eq + 1);
}

bool Config::has(const std::string& key) const {
  return overrides_.count(key) || (fs_.isOpened() && !fs_[key].empty());
}

std::vector<std::string> Config::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : overrides_) out.push_back(k);
  if (fs_.isOpened())
    for (const auto& k : fs_.root().keys()) out.push_back(k);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

cv::FileNode Config::node(const std::string& key) const {
  if (!fs_.isOpened()) return cv::FileNode();
  return fs_[key];
}

std::optional<std::string> Config::raw(const std::string& key) const {
  if (auto it = overrides_.find(key); it != overrides_.end()) return it->second;
  return std::nullopt;
}

namespace {
std::string where(const std::string& path, const std::string& key) {
  return path.empty() ? "--set " + key : "config '" + path + "' key '" + key + "'";
}
}  // namespace

double Config::get(const std::string& key, double fallback) const {
  if (auto r = raw(key)) {
    char* end = nullptr;
    const double v = std::strtod(r->c_str(), &end);
    if (end == r->c_str() || *end != '\0') throw InputError(where("", key) + ": '" + *r + "' is not a number");
    return v;
  }
  const auto n = node(key);
  if (n.empty()) return fallback;
  if (!n.isReal() && !n.isInt()) throw InputError(where(path_, key) + ": expected a number");
  return static_cast<double>(n);
}

int Config::get(const std::string& key, int fallback) const {
  if (auto r = raw(key)) {
    char* end = nullptr;
    const long v = std::strtol(r->c_str(), &end, 10);
    if (end == r->c_str() || *end != '\0') throw InputError(where("", key) + ": '" + *r + "' is not a whole number");
    return static_cast<int>(v);
  }
  const auto n = node(key);
  if (n.empty()) return fallback;
  if (!n.isInt()) throw InputError(where(path_, key) + ": expected a whole number");
  return static_cast<int>(n);
}

bool Config::get(const std::string& key, bool fallback) const {
  auto parse = [&](const std::string& s, const std::string& src) {
    if (s == "1" || s == "true" || s == "yes" || s == "on") return true;
    if (s == "0" || s == "false" || s == "no" || s == "off") return false;
    throw InputError(src + ": '" + s + "' is not true/false");
  };
  if (auto r = raw(key)) return parse(*r, where("", key));
  const auto n = node(key);
  if (n.empty()) return fallback;
  if (n.isInt()) return static_cast<int>(n) != 0;
  if (n.isString()) return parse(static_cast<std::string>(n), where(path_, key));
  throw InputError(where(path_, key) + ": expected true/false");
}

std::string Config::get(const std::string& key, const std::string& fallback) const {
  if (auto r = raw(key)) return *r;
  const auto n = node(key);
  if (n.empty()) return fallback;
  if (!n.isString()) throw InputError(where(path_, key) + ": expected a string");
  return static_cast<std::string>(n);
}

}  // namespace handsight
