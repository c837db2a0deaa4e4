#pragma once
// Header-only (the evaluation in src/apps uses it without linking handsight_reference).
// Seed 000's own identifier string (appendix A, last loop) and library matcher (appendix B),
// written literally — for the side-by-side evaluation and tests only, never for the app.
//  - identifier: for every colour seen (sampleMap) and every colour after it INCLUDING
//    ITSELF, the key {i, j} (a TreeSet, so {i,i} has size 1) gets atan2(x1 - x0, y1 - y0)
//    of the integer centroids (xTotal / count, C++ integer division), radians, or -1000.0
//    when either component has fewer than 50 pixels. (Colours are visited in ascending
//    index order here; the seed's unordered_map order is not reproducible.)
//  - distance (appendix B): sum over the library map's keys, skipping size-1 keys, of
//    (current - library)^2 or PI^2 when the current map lacks the key, divided by the
//    library map's size (self keys included); plus the same the other way round. Raw
//    differences, no wrap-around; -1000 values are compared like any other value.
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace handsight::reference {

using SeedAngleMap = std::map<std::set<int>, double>;

struct SeedColor {
  cv::Point2d centroid;
  long long count = 0;  ///< 0 = the colour does not occur at all (no sampleMap entry)
};

/// Appendix A's map for one frame (min_count: the seed's hard-coded 50).
SeedAngleMap seed_identifier(const std::vector<SeedColor>& colors, long long min_count = 50);
/// Appendix A's output string: "i j angle\n" per key, in the map's order.
std::string seed_identifier_string(const SeedAngleMap& m);

struct SeedLibraryEntry {
  std::string pose;
  SeedAngleMap match;
  std::vector<cv::Point2d> centroids;  ///< stored "2-D projection constraints" (§3.1)
  std::vector<uint8_t> present;
  cv::Point2d center;
};

/// Appendix B's distance between the library entry's map and the current map.
double seed_distance(const SeedAngleMap& lib, const SeedAngleMap& current);
/// Appendix B's matchToLibrary(): linear scan, minDistance starts at 10000000, strict <.
/// Returns -1 when nothing beats the start value.
int seed_match(const std::vector<SeedLibraryEntry>& library, const SeedAngleMap& current, double* distance = nullptr);

/// §3.1: the matched entry's centroids transformed into the query image — the seed had no
/// orientation (future work), so translation and scale only (centroid mean and RMS spread of
/// the colours both have). Returns false when no colour is shared.
bool seed_place_hand(const SeedLibraryEntry& e, const std::vector<SeedColor>& observed, cv::Point2d& center);

// ---------------------------------------------------------------- definitions

inline SeedAngleMap seed_identifier(const std::vector<SeedColor>& colors, long long min_count) {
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

inline std::string seed_identifier_string(const SeedAngleMap& m) {
  std::stringstream convert;
  for (const auto& [key, angle] : m) {
    const int i = *key.begin(), j = *key.rbegin();
    convert << i << " " << j << " " << angle << "\n";
  }
  return convert.str();
}

inline double seed_distance(const SeedAngleMap& lib, const SeedAngleMap& current) {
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

inline int seed_match(const std::vector<SeedLibraryEntry>& library, const SeedAngleMap& current, double* distance_out) {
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

inline bool seed_place_hand(const SeedLibraryEntry& e, const std::vector<SeedColor>& observed, cv::Point2d& center) {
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
