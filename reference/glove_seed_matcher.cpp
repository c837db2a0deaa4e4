// Seed 000 appendix A (identifier string) and appendix B (matchToLibrary), literally.
#include "glove_seed_matcher.hpp"

#include <cmath>
#include <sstream>

namespace handsight::reference {

SeedAngleMap seed_identifier(const std::vector<SeedColor>& colors, long long min_count) {
  SeedAngleMap m;
  const int n = static_cast<int>(colors.size());
  for (int i = 0; i < n; ++i) {
    if (colors[i].count <= 0) continue;
    for (int j = i; j < n; ++j) {
      if (colors[j].count <= 0) continue;
      // x0 = xTotal / count with ints: the floor of the (non-negative) centroid.
      const int x0 = static_cast<int>(std::floor(colors[i].centroid.x));
      const int y0 = static_cast<int>(std::floor(colors[i].centroid.y));
      const int x1 = static_cast<int>(std::floor(colors[j].centroid.x));
      const int y1 = static_cast<int>(std::floor(colors[j].centroid.y));
      const double angle = std::atan2(x1 - x0, y1 - y0);  // sic: "I think I may have somehow switched x and y?"
      const bool small = colors[i].count < min_count || colors[j].count < min_count;
      m[std::set<int>{i, j}] = small ? -1000.0 : angle;
    }
  }
  return m;
}

std::string seed_identifier_string(const SeedAngleMap& m) {
  std::stringstream convert;
  for (const auto& [key, angle] : m) {
    const int i = *key.begin(), j = *key.rbegin();
    convert << i << " " << j << " " << angle << "\n";
  }
  return convert.str();
}

double seed_distance(const SeedAngleMap& lib, const SeedAngleMap& current) {
  double distance = 0;
  for (const auto& [key, value] : lib) {
    if (key.size() == 1) continue;
    auto it = current.find(key);
    if (it != current.end())
      distance += std::pow(it->second - value, 2);
    else
      distance += std::pow(M_PI, 2);
  }
  distance /= static_cast<double>(lib.size());  // Java: NaN for an empty map (0/0)
  double distance2 = 0;
  for (const auto& [key, value] : current) {
    if (key.size() == 1) continue;
    auto it = lib.find(key);
    if (it != lib.end())
      distance2 += std::pow(it->second - value, 2);
    else
      distance2 += std::pow(M_PI, 2);
  }
  distance2 /= static_cast<double>(current.size());
  distance += distance2;
  return distance;
}

int seed_match(const std::vector<SeedLibraryEntry>& library, const SeedAngleMap& current, double* distance_out) {
  double min_distance = 10000000;
  int min_lib = -1;
  for (size_t k = 0; k < library.size(); ++k) {
    const double distance = seed_distance(library[k].match, current);
    if (distance < min_distance) {  // NaN never wins, as in Java
      min_distance = distance;
      min_lib = static_cast<int>(k);
    }
  }
  if (distance_out) *distance_out = min_distance;
  return min_lib;
}

bool seed_place_hand(const SeedLibraryEntry& e, const std::vector<SeedColor>& observed, cv::Point2d& center) {
  std::vector<cv::Point2d> a, b;
  for (size_t c = 0; c < observed.size() && c < e.centroids.size(); ++c)
    if (observed[c].count >= 50 && e.present[c]) a.push_back(e.centroids[c]), b.push_back(observed[c].centroid);
  if (a.empty()) return false;
  cv::Point2d ma{0, 0}, mb{0, 0};
  for (size_t i = 0; i < a.size(); ++i) ma += a[i], mb += b[i];
  ma *= 1.0 / a.size();
  mb *= 1.0 / b.size();
  double sa = 0, sb = 0;
  for (size_t i = 0; i < a.size(); ++i) sa += (a[i] - ma).dot(a[i] - ma), sb += (b[i] - mb).dot(b[i] - mb);
  const double s = (a.size() >= 2 && sa > 1e-9) ? std::sqrt(sb / sa) : 1.0;
  center = mb + (e.center - ma) * s;
  return true;
}

}  // namespace handsight::reference
