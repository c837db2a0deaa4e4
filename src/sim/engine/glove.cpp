// Glove palette, patch sites, palette files and the built-in rotation set.
#include "handsight/sim/glove.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "handsight/core/error.hpp"
#include "handsight/core/filestorage_guard.hpp"
#include "handsight/core/fs.hpp"

namespace handsight::sim {

const std::vector<GloveColor>& default_glove_palette() {
  // Hues (OpenCV 0..180): red 0, orange ~14, yellow ~29, green ~60, cyan ~90, blue ~112,
  // purple ~138, magenta ~152; all saturated and mid-bright so they stay apart under drift.
  static const std::vector<GloveColor> p{
      {"red", {40, 30, 215}},      {"green", {50, 175, 30}}, {"blue", {210, 90, 20}},    {"yellow", {20, 215, 230}},
      {"magenta", {190, 40, 205}}, {"cyan", {215, 200, 20}}, {"orange", {15, 120, 245}}, {"purple", {150, 35, 95}},
  };
  return p;
}

const std::vector<std::string>& glove_patch_sites() {
  static const std::vector<std::string> s{"thumb_tip", "index_tip", "middle_tip", "ring_tip",  "little_tip",
                                          "palm",      "back",      "wrist",      "index_pip", "thumb_mcp"};
  return s;
}

void validate_glove_palette(const std::vector<GloveColor>& p, const std::string& what) {
  if (p.size() < kMinGloveColors || p.size() > kMaxGloveColors)
    throw InputError(what + ": a glove palette needs " + std::to_string(kMinGloveColors) + " to " +
                     std::to_string(kMaxGloveColors) + " colours, got " + std::to_string(p.size()));
  std::set<std::string> names;
  for (const auto& c : p) {
    if (c.name.empty()) throw InputError(what + ": a palette colour has an empty name");
    if (!names.insert(c.name).second) throw InputError(what + ": colour name '" + c.name + "' appears twice");
  }
}

std::vector<GloveColor> read_glove_palette(const std::string& path) {
  const std::string text = read_file(path);
  std::vector<GloveColor> out;
  try {
    const cv::FileStorage fs = open_filestorage_text(text, "palette file '" + path + "'");
    const cv::FileNode list = fs["glove_palette"];
    if (list.empty() || !list.isSeq())
      throw InputError("palette file '" + path + "': missing sequence 'glove_palette'");
    int i = 0;
    for (const auto& node : list) {
      GloveColor c;
      if (!node.isMap()) throw InputError("palette file '" + path + "': entry " + std::to_string(i) + " is not a map");
      c.name = static_cast<std::string>(node["name"]);
      std::vector<int> bgr;
      node["bgr"] >> bgr;
      if (bgr.size() != 3)
        throw InputError("palette file '" + path + "': entry " + std::to_string(i) + " needs bgr: [b, g, r]");
      for (int k = 0; k < 3; ++k) {
        if (bgr[k] < 0 || bgr[k] > 255)
          throw InputError("palette file '" + path + "': entry " + std::to_string(i) + " bgr value out of 0..255");
        c.bgr[k] = static_cast<uint8_t>(bgr[k]);
      }
      out.push_back(c);
      ++i;
    }
  } catch (const cv::Exception& e) {
    throw InputError("palette file '" + path + "': malformed (" + e.err + ")");
  }
  validate_glove_palette(out, "palette file '" + path + "'");
  return out;
}

const std::vector<cv::Vec3d>& glove_rotation_set() {
  static const std::vector<cv::Vec3d> r{{0, 0, 0}, {0, 35, 0}, {0, -35, 0}, {30, 0, 0}, {0, 0, 30}};
  return r;
}

cv::Vec3d parse_rotation(const std::string& text, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    while (used < item.size() && item[used] == ' ') ++used;
    if (item.empty() || used != item.size() || !std::isfinite(x))
      throw InputError(what + ": '" + text + "' is not three numbers rx,ry,rz (degrees)");
    if (x < -180 || x > 180) throw InputError(what + ": angle " + item + " outside [-180, 180] degrees");
    v.push_back(x);
  }
  if (v.size() != 3 || (!text.empty() && text.back() == ','))
    throw InputError(what + ": '" + text + "' is not three numbers rx,ry,rz (degrees)");
  return {v[0], v[1], v[2]};
}

}  // namespace handsight::sim
