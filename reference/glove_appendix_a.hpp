#pragma once
// Seed 000, appendix A (ImageProcessor::process), re-implemented as literally as C++20 allows,
// for tests and the benchmark only. What it does, as in the listing:
//  * every pixel: RGB -> "hue" by the listing's convertRGBToHSV: alpha = (2r-g-b)/2,
//    beta = sqrt(3)/2 (g-b), hue = atan2(beta, alpha) in degrees, -1000 when the lightness
//    (r+g+b)/3 is outside [minLightThresh, lightnessThresh];
//  * colorPalette->findSampleIndex(hue) against the palette;
//  * first pass in the listing's order (x = column outer, y = row inner), checking the pixel
//    "above" (y-1) and "to the left" (x-1), re-converting those neighbours' colours each time;
//    equivalences in an unordered_map<int, unordered_set<int>> searched by getMapKey, which
//    walks every map entry (linear key search);
//  * second pass: getMapKey again for every coloured pixel, count / xTotal / yTotal per
//    component in a hash map, then the largest component of each colour.
// Deviations, each needed to make the listing well-defined (documented, not optimisations):
//  1. findSampleIndex is not in the listing: it returns the first palette colour whose hue mean
//     (the palette's HSV hue, converted to the listing's (-180,180] range) is within
//     hue_sigmas * hue_std of the pixel's hue on the circle; -1 otherwise.
//  2. atan2(0, 0) = 0 would make every grey pixel "red": a pixel whose chroma
//     sqrt(alpha^2 + beta^2) is below chroma_min also returns -1000 (the seed has no saturation
//     test at all).
//  3. When the top and left labels are already in the SAME equivalence set, the listing merges
//     the set into itself and erases it (undefined behaviour); here the pixel just takes the key.
//     When two different sets merge, the erased key is the merged set's key (the listing erases
//     the neighbour's label, which is not always the key).
//  4. Centroids are returned as double xTotal / count (the listing divides integers).
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "handsight/blobs/color_blobs.hpp"
#include "handsight/segment/palette.hpp"

namespace handsight::reference {

struct AppendixAOptions {
  int scale = 1;               ///< the listing's `scale` (sub-sampling); 1 = every pixel
  double lightness_max = 250;  ///< lightnessThresh
  double lightness_min = 20;   ///< minLightThresh
  double chroma_min = 30;      ///< deviation 2
  int min_area = 50;           ///< "count < 50" -> missing (angle -1000 in the listing)
};

class AppendixAGlove {
 public:
  explicit AppendixAGlove(const Palette& palette, AppendixAOptions opt = {});
  /// Largest component per palette colour, in the same shape as ColorBlobExtractor::process
  /// (area 0 = missing). Allocates per frame, like the listing.
  std::vector<ColorBlob> process(const cv::Mat& bgr) const;
  /// The listing's convertRGBToHSV (+ deviation 2): degrees in (-180, 180] or -1000.
  double convert_rgb_to_hsv(int r, int g, int b) const;
  /// Deviation 1; -1 = not a glove colour.
  int find_sample_index(double hue) const;

 private:
  Palette palette_;
  AppendixAOptions opt_;
};

}  // namespace handsight::reference
