// The board's skin regions of one view (apps/board/board.hpp, RegionFinder).
#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "handsight/apps/board/board.hpp"

namespace handsight::board {

RegionFinder::RegionFinder(std::shared_ptr<const SkinLut> skin, int min_area, int max_regions)
    : skin_(std::move(skin)), min_area_(min_area), max_regions_(max_regions) {}

const std::vector<Region>& RegionFinder::find(const cv::Mat& bgr, const cv::Rect& roi, int scale) {
  regions_.clear();
  const cv::Mat sub = bgr(roi);
  if (scale > 1)
    cv::resize(sub, small_, {roi.width / scale, roi.height / scale}, 0, 0, cv::INTER_NEAREST);
  else
    small_ = sub;
  skin_->classify(small_, mask_, hsv_);
  const int n = cv::connectedComponentsWithStats(mask_, labels_, stats_, cents_, 8, CV_32S);
  ids_.clear();
  for (int i = 1; i < n; ++i)
    if (stats_.at<int>(i, cv::CC_STAT_AREA) * scale * scale >= min_area_) ids_.push_back(i);
  std::sort(ids_.begin(), ids_.end(), [&](int a, int b) {
    return stats_.at<int>(a, cv::CC_STAT_AREA) > stats_.at<int>(b, cv::CC_STAT_AREA);
  });
  if (static_cast<int>(ids_.size()) > max_regions_) ids_.resize(static_cast<size_t>(std::max(0, max_regions_)));
  // Back to full-resolution image pixels (a small pixel's centre is at scale * (x + 0.5) - 0.5).
  const double k = scale, c = 0.5 * (scale - 1);
  const cv::Point2d off(roi.x + c, roi.y + c);
  for (int id : ids_) {
    const cv::Rect box(stats_.at<int>(id, 0), stats_.at<int>(id, 1), stats_.at<int>(id, 2), stats_.at<int>(id, 3));
    Region r = make_region(small_, labels_, id, box, stats_.at<int>(id, cv::CC_STAT_AREA),
                           {cents_.at<double>(id, 0), cents_.at<double>(id, 1)});
    r.box = cv::Rect(r.box.x * scale + roi.x, r.box.y * scale + roi.y, r.box.width * scale, r.box.height * scale);
    r.area *= scale * scale;
    r.tip = r.tip * k + off, r.centroid = r.centroid * k + off;
    regions_.push_back(std::move(r));
  }
  return regions_;
}

}  // namespace handsight::board
