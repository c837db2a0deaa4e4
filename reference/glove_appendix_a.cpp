// Seed 000 appendix A, ImageProcessor::process (see the header for the three documented
// deviations). Structure, names and order of operations follow the listing.
#include "glove_appendix_a.hpp"

#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "handsight/core/error.hpp"

namespace handsight::reference {

namespace {

using imMap = std::unordered_map<int, std::unordered_set<int>>;

struct centroidInfo {
  int64_t count = 0, xTotal = 0, yTotal = 0;
  int colorIndex = -1, ccIndex = -1;
  int minX = 0, maxX = 0, minY = 0, maxY = 0;  // for the ColorBlob bbox (not in the listing)
};

// The listing's getMapKey: walks every entry of the map and looks `num` up in its set.
imMap::iterator getMapKey(int num, imMap& mapToCheck) {
  for (auto iter = mapToCheck.begin(); iter != mapToCheck.end(); ++iter) {
    if (iter->second.find(num) != iter->second.end()) return iter;
  }
  return mapToCheck.end();
}

// For one of top or left in equiv.
void addValToMapVector(imMap::iterator iter, int val) { iter->second.insert(val); }

// For both top and left in equiv (deviation 3: erase the merged set's own key).
void addValToMapVector(imMap::iterator& iterTo, imMap::iterator& iterFrom, imMap& equivTemp,
                       std::vector<std::vector<int>>& ccTemp, int oldX, int oldY, int currX, int currY) {
  for (int v : iterFrom->second) iterTo->second.insert(v);
  const int to = iterTo->first;
  equivTemp.erase(iterFrom);
  ccTemp[size_t(oldX)][size_t(oldY)] = to;
  ccTemp[size_t(currX)][size_t(currY)] = to;
}

// For neither top nor left in equiv. Small: small value, Big: bigger value.
void addValToMapVector(imMap& equivTemp, std::vector<std::vector<int>>& ccTemp, int smallX, int smallY, int bigX,
                       int bigY, int currX, int currY) {
  const int small = ccTemp[size_t(smallX)][size_t(smallY)];
  equivTemp[small].insert(small);
  equivTemp[small].insert(ccTemp[size_t(bigX)][size_t(bigY)]);
  ccTemp[size_t(currX)][size_t(currY)] = small;
  ccTemp[size_t(bigX)][size_t(bigY)] = small;
}

}  // namespace

AppendixAGlove::AppendixAGlove(const Palette& palette, AppendixAOptions opt) : palette_(palette), opt_(opt) {
  palette_.validate("appendix A palette");
  if (opt_.scale < 1) throw InputError("appendix A: scale must be >= 1");
}

double AppendixAGlove::convert_rgb_to_hsv(int r, int g, int b) const {
  const float alpha = .5f * float(2 * r - g - b);
  const float beta = float(std::sqrt(3.0) / 2) * float(g - b);
  const float hue = std::atan2(beta, alpha);
  const float lightness = float(r + g + b) / 3;
  if (lightness > opt_.lightness_max || lightness < opt_.lightness_min) return -1000;
  if (std::sqrt(alpha * alpha + beta * beta) < opt_.chroma_min) return -1000;  // deviation 2
  return hue * 180 / 3.1415926535;
}

int AppendixAGlove::find_sample_index(double hue) const {
  if (hue <= -999) return -1;
  for (size_t i = 0; i < palette_.colors.size(); ++i) {
    const PaletteColor& c = palette_.colors[i];
    const double mean = c.hue_mean > 180 ? c.hue_mean - 360 : c.hue_mean;  // listing range (-180, 180]
    double d = std::fabs(hue - mean);
    if (d > 180) d = 360 - d;
    if (d <= palette_.hue_sigmas * c.hue_std) return int(i);
  }
  return -1;
}

std::vector<ColorBlob> AppendixAGlove::process(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("appendix A: expected a non-empty 8-bit BGR image");
  const int scale = opt_.scale;
  const int dims[2] = {bgr.cols / scale, bgr.rows / scale};
  auto pixel = [&](int x, int y) { return bgr.at<cv::Vec3b>(y * scale, x * scale); };
  auto sample_index = [&](const cv::Vec3b& p) { return find_sample_index(convert_rgb_to_hsv(p[2], p[1], p[0])); };

  // First loop: determine what the "colorSample" for each pixel is, and do the first pass of
  // connected components.
  int colorIndex, ccIndex = 0, colorIndexUp, colorIndexLeft;
  bool newColor;
  imMap::iterator leftIter, upIter;
  std::vector<std::vector<int>> cc(static_cast<size_t>(dims[0]));
  imMap equivalence;
  for (int x = 0; x < dims[0]; x++) {
    cc[size_t(x)].assign(size_t(dims[1]), 0);
    for (int y = 0; y < dims[1]; y++) {
      newColor = true;
      colorIndex = sample_index(pixel(x, y));
      if (colorIndex == -1) {
        cc[size_t(x)][size_t(y)] = -1;
        continue;
      }
      // Check above
      if (y > 0) {
        colorIndexUp = sample_index(pixel(x, y - 1));
        if (colorIndex == colorIndexUp) {
          newColor = false;
          cc[size_t(x)][size_t(y)] = cc[size_t(x)][size_t(y - 1)];
        }
      }
      // Check left
      if (x > 0) {
        colorIndexLeft = sample_index(pixel(x - 1, y));
        if ((colorIndex == colorIndexLeft) && newColor) {
          newColor = false;
          cc[size_t(x)][size_t(y)] = cc[size_t(x - 1)][size_t(y)];
        } else if (colorIndex == colorIndexLeft) {
          // newColor is already false: the same colour as both the left and the top pixel.
          const int left = cc[size_t(x - 1)][size_t(y)], up = cc[size_t(x)][size_t(y - 1)];
          if (left == up) {
            cc[size_t(x)][size_t(y)] = left;
            continue;
          }
          leftIter = getMapKey(left, equivalence);
          upIter = getMapKey(up, equivalence);
          if (leftIter != equivalence.end() && upIter != equivalence.end()) {
            if (leftIter == upIter) {  // deviation 3
              cc[size_t(x)][size_t(y)] = leftIter->first;
            } else if (left < up) {
              addValToMapVector(leftIter, upIter, equivalence, cc, x, (y - 1), x, y);
            } else {
              addValToMapVector(upIter, leftIter, equivalence, cc, x - 1, y, x, y);
            }
          } else if (leftIter != equivalence.end()) {
            addValToMapVector(leftIter, up);
            cc[size_t(x)][size_t(y)] = leftIter->first;
          } else if (upIter != equivalence.end()) {
            addValToMapVector(upIter, left);
            cc[size_t(x)][size_t(y)] = upIter->first;
          } else {
            if (left < up)
              addValToMapVector(equivalence, cc, (x - 1), y, x, (y - 1), x, y);
            else
              addValToMapVector(equivalence, cc, x, (y - 1), (x - 1), y, x, y);
          }
        }
      }
      if (newColor) {
        cc[size_t(x)][size_t(y)] = ccIndex;
        ccIndex++;
      }
    }
  }

  // Second loop: do the second pass of connected components and get centroids.
  std::unordered_map<int, centroidInfo> CCPixelMap, sampleMap;
  for (int x = 0; x < dims[0]; x++) {
    for (int y = 0; y < dims[1]; y++) {
      int& label = cc[size_t(x)][size_t(y)];
      if (label == -1) continue;
      const auto iter = getMapKey(label, equivalence);
      if (iter != equivalence.end()) label = iter->first;
      auto found = CCPixelMap.find(label);
      if (found == CCPixelMap.end()) {
        centroidInfo& info = CCPixelMap[label];
        info.count = 1;
        info.xTotal = x * scale;
        info.yTotal = y * scale;
        info.colorIndex = sample_index(pixel(x, y));
        info.minX = info.maxX = x * scale;
        info.minY = info.maxY = y * scale;
      } else {
        centroidInfo& info = found->second;
        info.count += 1;
        info.xTotal += x * scale;
        info.yTotal += y * scale;
        info.minX = std::min(info.minX, x * scale);
        info.maxX = std::max(info.maxX, x * scale);
        info.minY = std::min(info.minY, y * scale);
        info.maxY = std::max(info.maxY, y * scale);
      }
    }
  }
  // Go through all the CCPixelMap entries, and find the largest of each colour.
  for (auto iter = CCPixelMap.begin(); iter != CCPixelMap.end(); iter++) {
    if (sampleMap[iter->second.colorIndex].count < iter->second.count) {
      sampleMap[iter->second.colorIndex] = iter->second;
      sampleMap[iter->second.colorIndex].ccIndex = iter->first;
    }
  }

  std::vector<ColorBlob> out(palette_.colors.size());
  for (size_t i = 0; i < out.size(); ++i) out[i].color = int(i);
  for (const auto& [color, info] : sampleMap) {
    if (color < 0 || info.count < opt_.min_area) continue;
    ColorBlob& b = out[size_t(color)];
    b.area = info.count;
    b.centroid = {double(info.xTotal) / double(info.count), double(info.yTotal) / double(info.count)};
    b.bbox = cv::Rect(info.minX, info.minY, info.maxX - info.minX + 1, info.maxY - info.minY + 1);
    b.touches_edge = info.minX == 0 || info.minY == 0 || info.maxX >= bgr.cols - scale || info.maxY >= bgr.rows - scale;
  }
  return out;
}

}  // namespace handsight::reference
