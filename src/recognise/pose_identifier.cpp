// Seed 000 §3.3.2 / appendix A: pairwise centroid angles and the published text block.
#include "handsight/recognise/pose_identifier.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "handsight/core/error.hpp"

namespace handsight {

int PoseIdentifier::colors_present() const {
  int n = 0;
  for (uint8_t p : color_present) n += p ? 1 : 0;
  return n;
}

void compute_identifier(const std::vector<ColorObservation>& colors, int64_t min_area, PoseIdentifier& out) {
  const int n = static_cast<int>(colors.size());
  if (n > kMaxGloveColors)
    throw InputError("pose identifier: " + std::to_string(n) + " glove colours, at most " +
                     std::to_string(kMaxGloveColors) + " are supported");
  out.num_colors = n;
  out.centroids.resize(n);
  out.areas.resize(n);
  out.covariances.resize(n);
  out.color_present.resize(n);
  out.angles.resize(PoseIdentifier::pair_count(n));
  out.pair_mask = 0;
  out.pairs_present = 0;
  for (int i = 0; i < n; ++i) {
    out.centroids[i] = colors[i].centroid;
    out.areas[i] = colors[i].area;
    out.covariances[i] = colors[i].covariance;
    out.color_present[i] = colors[i].area > 0 && colors[i].area >= min_area;
  }
  int p = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j, ++p) {
      if (out.color_present[i] && out.color_present[j]) {
        const cv::Point2d d = out.centroids[j] - out.centroids[i];
        out.angles[p] = std::atan2(d.y, d.x);
        out.pair_mask |= uint64_t{1} << p;
        ++out.pairs_present;
      } else {
        out.angles[p] = std::numeric_limits<double>::quiet_NaN();
      }
    }
}

void identifier_text_lines(const PoseIdentifier& id, std::vector<std::string>& lines) {
  const int n = id.num_colors;
  char buf[64];
  int p = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j, ++p) {
      if (id.areas[i] <= 0 || id.areas[j] <= 0) continue;  // never seen: no line (as the seed)
      if (id.has_pair(p))
        std::snprintf(buf, sizeof buf, "%d %d %.6f", i, j, id.angles[p]);
      else
        std::snprintf(buf, sizeof buf, "%d %d %.1f", i, j, kSeedMissingAngle);
      lines.emplace_back(buf);
    }
  lines.emplace_back();  // block terminator
}

PoseIdentifier parse_identifier_text(const std::vector<std::string>& lines, int num_colors) {
  if (num_colors < 0 || num_colors > kMaxGloveColors)
    throw InputError("identifier text: bad colour count " + std::to_string(num_colors));
  PoseIdentifier id;
  id.num_colors = num_colors;
  id.centroids.assign(num_colors, {});
  id.areas.assign(num_colors, 0);
  id.color_present.assign(num_colors, 0);
  id.angles.assign(PoseIdentifier::pair_count(num_colors), std::numeric_limits<double>::quiet_NaN());
  for (const auto& line : lines) {
    if (line.empty()) break;  // terminator
    std::istringstream is(line);
    int i = -1, j = -1;
    double a = 0;
    std::string rest;
    if (!(is >> i >> j >> a) || (is >> rest))
      throw InputError("identifier text: line '" + line + "' is not 'i j angle'");
    if (i < 0 || j <= i || j >= num_colors)
      throw InputError("identifier text: line '" + line + "': colour indices must satisfy 0 <= i < j < " +
                       std::to_string(num_colors));
    id.areas[i] = id.areas[j] = 1;
    if (a == kSeedMissingAngle) continue;
    if (!(a > -M_PI - 1e-6 && a <= M_PI + 1e-6))
      throw InputError("identifier text: line '" + line + "': angle outside (-pi, pi]");
    const int p = PoseIdentifier::pair_index(i, j, num_colors);
    id.angles[p] = a;
    if (!id.has_pair(p)) ++id.pairs_present;
    id.pair_mask |= uint64_t{1} << p;
    id.color_present[i] = id.color_present[j] = 1;
  }
  return id;
}

double angle_difference(double a, double b) {
  double d = std::remainder(a - b, 2.0 * M_PI);  // [-pi, pi]
  if (d <= -M_PI) d += 2.0 * M_PI;
  return d;
}

}  // namespace handsight
