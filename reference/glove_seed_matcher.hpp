#pragma once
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
#include <map>
#include <set>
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

}  // namespace handsight::reference
