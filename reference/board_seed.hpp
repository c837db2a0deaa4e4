#pragma once
// Seed 002's first two approaches as its authors wrote them (§2.1-2.2, Appendix B), for the
// bench only: every pixel converted to HSV by the seed's formulas and classified by the Bayes
// classifier's predict (both Gaussian densities evaluated per pixel); two-pass connected
// component labelling with an equivalence table; each label cropped and resized to 100 x 100,
// its 100 row + 100 column sums into the hand network, then the gesture network. The stereo
// approach also runs block matching over the whole pair (cvFindStereoCorrespondenceBM with the
// seed's parameters) before looking at the skin spots.
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "handsight/segment/skin.hpp"

namespace handsight::reference {

struct SeedBoardResult {
  int regions = 0;  ///< labels with area >= min_area
  int hands = 0;    ///< of them, called hands
  int digit = -1;   ///< gesture of the first hand
};

/// The seed's per-pixel classification: 255 = skin.
cv::Mat seed_skin_per_pixel(const cv::Mat& bgr, const SkinBayes& model);
/// Two-pass 8-connected labelling with an equivalence table (labels 1..N, 0 = background);
/// returns N.
int seed_two_pass_label(const cv::Mat& binary, cv::Mat& labels);
/// One mono frame through the seed's path.
SeedBoardResult seed_board_mono(const cv::Mat& bgr, const SkinBayes& model, const cv::ml::ANN_MLP& hand,
                                const cv::ml::ANN_MLP& gesture, int min_area);
/// One stereo pair: both views as mono plus the full-frame block matching.
SeedBoardResult seed_board_stereo(const cv::Mat& left, const cv::Mat& right, const SkinBayes& model,
                                  const cv::ml::ANN_MLP& hand, const cv::ml::ANN_MLP& gesture, int min_area);

}  // namespace handsight::reference
