#include "handsight/segment/background.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight {

void BackgroundConfig::validate() const {
  auto bad = [](const std::string& what) { throw InputError("background model: " + what); };
  if (learn_frames < 1 || learn_frames > 60000) bad("learn_frames must be in [1, 60000]");
  if (cell < 2 || cell > 64) bad("cell must be in [2, 64] pixels");
  if (!(clutter_fraction > 0 && clutter_fraction <= 1)) bad("clutter_fraction must be in (0, 1]");
  if (!(static_ratio > 0 && static_ratio <= 1)) bad("static_ratio must be in (0, 1]");
  if (!(change_threshold > 0)) bad("change_threshold must be positive");
  if (!(motion_threshold > 0)) bad("motion_threshold must be positive");
  if (motion_hold < 0) bad("motion_hold must be >= 0");
  if (!(pixel_threshold > 0 && pixel_threshold < 255)) bad("pixel_threshold must be in (0, 255)");
  if (!(adapt_rate >= 0 && adapt_rate <= 1)) bad("adapt_rate must be in [0, 1]");
  if (late_frames < 0) bad("late_frames must be >= 0");
}

BackgroundModel::BackgroundModel(const ColorLut& lut, BackgroundConfig cfg) : lut_(&lut), cfg_(cfg) {
  cfg_.validate();
  if (lut.empty()) throw InputError("background model: the colour LUT is not built");
  // The per-cell tests "mean of three differences > threshold" as one compare of their sum
  // against a limit found once, so no cell divides: exactly the same decisions.
  moved_limit_ = -1;  // the largest integer sum s with s / 3.0 <= motion_threshold (sums are 0..765)
  for (int sum = 0; sum <= 3 * 255; ++sum)
    if (sum / 3.0 <= cfg_.motion_threshold) moved_limit_ = sum;
  // The largest float f with double(f) / 3.0 <= change_threshold (x / 3.0 is monotone in x).
  float f = static_cast<float>(3.0 * cfg_.change_threshold);
  const float inf = std::numeric_limits<float>::infinity();
  while (std::isfinite(f) && static_cast<double>(f) / 3.0 > cfg_.change_threshold) f = std::nextafter(f, -inf);
  while (std::isfinite(f) && static_cast<double>(std::nextafter(f, inf)) / 3.0 <= cfg_.change_threshold)
    f = std::nextafter(f, inf);
  changed_limit_ = f;
}

void BackgroundModel::reset() {
  frames_ = 0;
  frame_size_ = cv::Size();
}

void BackgroundModel::start(const cv::Size& frame_size) {
  frame_size_ = frame_size;
  grid_ = cv::Size((frame_size.width + cfg_.cell - 1) / cfg_.cell, (frame_size.height + cfg_.cell - 1) / cfg_.cell);
  frames_ = 0;
  learned_ = cv::Mat::zeros(grid_, CV_32FC3);
  counts_.assign(size_t(grid_.area()) * size_t(std::max(1, lut_->num_colors())), 0);
  hold_.assign(size_t(grid_.area()), 0);
  late_.assign(size_t(grid_.area()), 0);
  late_ref_ = cv::Mat::zeros(grid_, CV_8UC3);
  learned_pixels_ = cv::Mat::zeros(frame_size, CV_32FC3);
  clutter_ = cv::Mat::zeros(grid_, CV_8U);
  suppressed_ = cv::Mat::zeros(grid_, CV_8U);
  mask_.create(frame_size, CV_8U);
  mask_.setTo(255);
  clutter_count_ = suppressed_count_ = 0;
  prev_small_.release();
}

cv::Rect BackgroundModel::cell_rect(int cx, int cy) const {
  return cv::Rect(cx * cfg_.cell, cy * cfg_.cell, cfg_.cell, cfg_.cell) &
         cv::Rect(0, 0, frame_size_.width, frame_size_.height);
}

void BackgroundModel::paint_cell(int cx, int cy, uint8_t state, const cv::Mat& bgr) {
  const cv::Rect r = cell_rect(cx, cy);
  if (state != kPerPixel) {
    mask_(r).setTo(state == kSuppressed ? 0 : 255);
    return;
  }
  // Covered clutter cell: keep only the pixels that differ from the learned background (the
  // glove in front), suppress the clutter pixels still visible around it.
  const float thr = float(cfg_.pixel_threshold);
  const float rate = float(cfg_.adapt_rate);
  for (int y = r.y; y < r.y + r.height; ++y) {
    const uint8_t* p = bgr.ptr<uint8_t>(y) + 3 * r.x;
    float* l = learned_pixels_.ptr<float>(y) + 3 * r.x;
    uint8_t* m = mask_.ptr<uint8_t>(y) + r.x;
    for (int x = 0; x < r.width; ++x, p += 3, l += 3) {
      const float d = std::max({std::abs(p[0] - l[0]), std::abs(p[1] - l[1]), std::abs(p[2] - l[2])});
      const bool background = d <= thr;
      m[x] = background ? 0 : 255;
      // Selective update: pixels that still look like the background follow it (lighting drift).
      if (background && rate > 0)
        for (int k = 0; k < 3; ++k) l[k] += rate * (float(p[k]) - l[k]);
    }
  }
}

void BackgroundModel::learn(const cv::Mat& bgr) {
  lut_->classify_image(bgr, classes_);
  const int n = std::max(1, lut_->num_colors());
  std::vector<int> cell_counts(static_cast<size_t>(n), 0);
  for (int cy = 0; cy < grid_.height; ++cy)
    for (int cx = 0; cx < grid_.width; ++cx) {
      const cv::Rect r =
          cv::Rect(cx * cfg_.cell, cy * cfg_.cell, cfg_.cell, cfg_.cell) & cv::Rect(0, 0, bgr.cols, bgr.rows);
      // Static: no frame-to-frame change (the first frame counts as static).
      if (!prev_small_.empty()) {
        const cv::Vec3b a = small_.at<cv::Vec3b>(cy, cx), b = prev_small_.at<cv::Vec3b>(cy, cx);
        if (std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > moved_limit_) continue;
      }
      std::fill(cell_counts.begin(), cell_counts.end(), 0);
      for (int y = r.y; y < r.y + r.height; ++y) {
        const uint8_t* row = classes_.ptr<uint8_t>(y);
        for (int x = r.x; x < r.x + r.width; ++x)
          if (row[x]) ++cell_counts[size_t(row[x] - 1)];
      }
      const double need = cfg_.clutter_fraction * r.area();
      for (int c = 0; c < n; ++c)
        if (cell_counts[size_t(c)] >= need && cell_counts[size_t(c)] > 0)
          ++counts_[size_t(cy * grid_.width + cx) * size_t(n) + size_t(c)];
    }
  // Learned appearance: running mean of the learning frames, per cell and per pixel.
  cv::Mat f;
  small_.convertTo(f, CV_32FC3);
  cv::addWeighted(learned_, double(frames_) / (frames_ + 1), f, 1.0 / (frames_ + 1), 0, learned_);
  cv::accumulateWeighted(bgr, learned_pixels_, 1.0 / (frames_ + 1));
}

void BackgroundModel::finish_learning() {
  const int n = std::max(1, lut_->num_colors());
  const double need = cfg_.static_ratio * cfg_.learn_frames;
  cv::Mat core = cv::Mat::zeros(grid_, CV_8U);
  for (int i = 0; i < grid_.area(); ++i)
    for (int c = 0; c < n; ++c)
      if (counts_[size_t(i) * size_t(n) + size_t(c)] >= need) core.data[i] = 1;
  cv::dilate(core, clutter_, cv::Mat::ones(3, 3, CV_8U));  // clutter edges spill into neighbours
  clutter_count_ = cv::countNonZero(clutter_);
}

void BackgroundModel::relearn_cell(int cx, int cy, const cv::Mat& bgr) {
  const cv::Rect r = cell_rect(cx, cy);
  bgr(r).convertTo(learned_pixels_(r), CV_32FC3);
  learned_.at<cv::Vec3f>(cy, cx) = cv::Vec3f(small_.at<cv::Vec3b>(cy, cx));
}

void BackgroundModel::learn_late(int cx, int cy, const cv::Mat& bgr, const cv::Rect& keep_out) {
  for (int y = std::max(0, cy - 1); y <= std::min(grid_.height - 1, cy + 1); ++y)
    for (int x = std::max(0, cx - 1); x <= std::min(grid_.width - 1, cx + 1); ++x) {
      uint8_t& c = clutter_.at<uint8_t>(y, x);
      if (c || keep_out.contains({x, y})) continue;
      c = 1;
      ++clutter_count_;
      relearn_cell(x, y, bgr);
    }
}

void BackgroundModel::update(const cv::Mat& bgr, const cv::Rect& keep_out) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("background model: expected a non-empty 8-bit BGR frame");
  if (bgr.size() != frame_size_) start(bgr.size());
  cv::resize(bgr, small_, grid_, 0, 0, cv::INTER_AREA);
  if (learning()) {
    learn(bgr);
    ++frames_;
    if (!learning()) finish_learning();
    small_.copyTo(prev_small_);
    return;
  }
  ++frames_;
  suppressed_count_ = per_pixel_count_ = 0;
  const float a = float(cfg_.adapt_rate);
  // The keep-out box in cells (every cell it touches).
  const cv::Rect keep_cells =
      keep_out.empty() ? cv::Rect()
                       : cv::Rect(keep_out.x / cfg_.cell, keep_out.y / cfg_.cell,
                                  (keep_out.x + keep_out.width - 1) / cfg_.cell - keep_out.x / cfg_.cell + 1,
                                  (keep_out.y + keep_out.height - 1) / cfg_.cell - keep_out.y / cfg_.cell + 1);
  for (int cy = 0; cy < grid_.height; ++cy) {
    const uint8_t* clutter = clutter_.ptr<uint8_t>(cy);
    uint8_t* sup = suppressed_.ptr<uint8_t>(cy);
    const cv::Vec3b* now = small_.ptr<cv::Vec3b>(cy);
    const cv::Vec3b* prev = prev_small_.ptr<cv::Vec3b>(cy);
    cv::Vec3f* bg = learned_.ptr<cv::Vec3f>(cy);
    for (int cx = 0; cx < grid_.width; ++cx) {
      const int i = cy * grid_.width + cx;
      const int moved = std::abs(now[cx][0] - prev[cx][0]) + std::abs(now[cx][1] - prev[cx][1]) +
                        std::abs(now[cx][2] - prev[cx][2]);  // 3 x the mean difference
      if (moved > moved_limit_)
        hold_[size_t(i)] = cfg_.motion_hold;
      else if (hold_[size_t(i)] > 0)
        --hold_[size_t(i)];
      const float changed =
          std::abs(now[cx][0] - bg[cx][0]) + std::abs(now[cx][1] - bg[cx][1]) + std::abs(now[cx][2] - bg[cx][2]);
      const bool covered = changed > changed_limit_;
      const bool moving = hold_[size_t(i)] > 0;
      if (!covered && !moving) {
        for (int k = 0; k < 3; ++k) bg[cx][k] += a * (float(now[cx][k]) - bg[cx][k]);
        if (clutter[cx] && a > 0) {
          // cv::accumulateWeighted's own formula, inline: a call per cell of a few pixels cost
          // more in dispatch than in arithmetic (BM_Tracker/glove 0.775 -> 0.74 ms).
          const cv::Rect r = cell_rect(cx, cy);
          for (int y = r.y; y < r.y + r.height; ++y) {
            const uint8_t* p = bgr.ptr<uint8_t>(y) + 3 * r.x;
            float* l = learned_pixels_.ptr<float>(y) + 3 * r.x;
            for (int k = 0; k < 3 * r.width; ++k) l[k] = float(p[k]) * a + l[k] * (1.0f - a);
          }
        }
      }
      if (cfg_.late_frames > 0) {
        // Late learning: a cell away from the glove whose look has held (within
        // change_threshold of its look when the count began) for late_frames frames is backdrop:
        // glove-coloured, it becomes clutter; clutter that looks other than learned (the light
        // changed, the camera's balance moved) is learned again.
        int& late = late_[size_t(i)];
        cv::Vec3b& ref = late_ref_.at<cv::Vec3b>(cy, cx);
        const int held = std::abs(now[cx][0] - ref[0]) + std::abs(now[cx][1] - ref[1]) + std::abs(now[cx][2] - ref[2]);
        if (keep_cells.contains({cx, cy}) || held > 3 * cfg_.change_threshold) {
          late = 0, ref = now[cx];
        } else if (++late >= cfg_.late_frames) {
          late = 0, ref = now[cx];
          if (!clutter[cx] && lut_->classify(now[cx][0], now[cx][1], now[cx][2]) != 0)
            learn_late(cx, cy, bgr, keep_cells);
          else if (clutter[cx] && covered)
            relearn_cell(cx, cy, bgr);
        }
      }
      uint8_t state = kOpen;
      if (clutter[cx]) state = (covered || moving) ? kPerPixel : kSuppressed;
      if (state != sup[cx] || state == kPerPixel) paint_cell(cx, cy, state, bgr);
      sup[cx] = state;
      suppressed_count_ += state == kSuppressed;
      per_pixel_count_ += state == kPerPixel;
    }
  }
  std::swap(small_, prev_small_);
}

}  // namespace handsight
