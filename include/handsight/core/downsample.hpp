#pragma once
// Integer-factor resampling of 8-bit images. Box downsampling: out(x, y) = the rounded mean of the f x f
// block at (f x, f y) — what cv::resize(INTER_AREA) computes for an exact integer factor, in one
// pass with 16-bit row sums (about 7x faster than cv::resize's area path at 640x480 -> 160x120,
// measured in bench/glove_tracker.cpp). Used wherever a stage works at 1/4 resolution.
#include <opencv2/core.hpp>

namespace handsight {

/// `src`: CV_8UC1 or CV_8UC3; `factor` 1..16. The output is src.cols / factor x src.rows /
/// factor (a partial block at the right or bottom edge is dropped). No allocation once `dst`
/// has the size. Throws InputError for other types, a factor out of range or an image smaller
/// than one block.
void box_downsample(const cv::Mat& src, int factor, cv::Mat& dst);

/// The inverse grid step for masks: dst(x, y) = src(x / factor, y / factor), CV_8UC1, dst of
/// factor times src's size — cv::resize(INTER_NEAREST) for an integer factor, without its
/// per-pixel offset table (a 75x75 -> 300x300 glove mask: 0.028 ms there). dst may be a view
/// of that size (it is written, not reallocated). Throws InputError for other types or a factor
/// outside 1..16.
void nearest_upsample(const cv::Mat& src, int factor, cv::Mat& dst);

}  // namespace handsight
