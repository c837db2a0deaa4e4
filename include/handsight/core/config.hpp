#pragma once
// Config structs load from OpenCV FileStorage YAML (the same format as calibrations) so
// OpenCV tools can read them. Errors name the file, the key and what was expected.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace handsight {

/// Read access to one YAML/JSON file plus "--set key=value" overrides from the command
/// line (overrides win). Keys are top-level names.
class Config {
 public:
  Config() = default;
  /// Throws InputError when the file is missing or malformed.
  static Config load(const std::string& path);
  void set_override(const std::string& key, const std::string& value);
  /// "key=value" form; throws InputError when there is no '='.
  void set_override(const std::string& key_equals_value);

  double get(const std::string& key, double fallback) const;
  int get(const std::string& key, int fallback) const;
  bool get(const std::string& key, bool fallback) const;
  std::string get(const std::string& key, const std::string& fallback) const;
  std::string get(const std::string& key, const char* fallback) const { return get(key, std::string(fallback)); }
  bool has(const std::string& key) const;
  /// Every key set: the file's top-level keys and the overrides, sorted, each once.
  std::vector<std::string> keys() const;
  const std::string& path() const { return path_; }
  /// The file's node for structured content (empty node when no file / no key).
  cv::FileNode node(const std::string& key) const;

 private:
  std::optional<std::string> raw(const std::string& key) const;
  std::string path_;
  cv::FileStorage fs_;
  std::map<std::string, std::string> overrides_;
};

}  // namespace handsight
