// See depth_split.hpp.
#include "depth_split.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace handsight::mocap {

DepthSplitStage::DepthSplitStage(const MocapSkinOptions& o, double max_face_areas, const StereoRig& rig)
    : StageOf("depth_split"), opt_(o), max_face_areas_(max_face_areas), rig_(rig), rect_(geometry::rectify(rig, 1)) {
  // alpha = 1: every raw pixel has a place in the rectified frame, the frame's edges too.
  focal_baseline_ = std::abs(rect_.P2(0, 3));
  // The rectification's look-up tables at the skin mask's scale: the rectified small pixel
  // (x, y) samples the small raw frame where the full-resolution table sends the pixel at its
  // centre. (Sampling the full frame instead aliases a fine backdrop texture: the two views'
  // samples then fall on different threads of the wool, and nothing matches.)
  const int ds = std::max(1, opt_.downscale);
  const cv::Size small(rect_.size.width / ds, rect_.size.height / ds);
  const double half = (ds - 1) / 2.0;  // a small pixel's centre in full-resolution pixels
  const std::array<const cv::Mat*, 2> mx{&rect_.map1x, &rect_.map2x}, my{&rect_.map1y, &rect_.map2y};
  for (int v = 0; v < 2; ++v) {
    map_x_[v].create(small, CV_32FC1), map_y_[v].create(small, CV_32FC1);
    for (int y = 0; y < small.height; ++y)
      for (int x = 0; x < small.width; ++x) {
        const int fy = std::min(y * ds + ds / 2, rect_.size.height - 1), fx = std::min(x * ds + ds / 2, rect_.size.width - 1);
        map_x_[v].at<float>(y, x) = static_cast<float>((mx[v]->at<float>(fy, fx) - half) / ds);
        map_y_[v].at<float>(y, x) = static_cast<float>((my[v]->at<float>(fy, fx) - half) / ds);
      }
  }
  const int k = std::max(3, opt_.median | 1);
  open_ = cv::getStructuringElement(cv::MORPH_RECT, {k, k});
  matcher_ = cv::StereoBM::create(16, std::max(5, opt_.split_block | 1));
  matcher_->setTextureThreshold(10);
  matcher_->setUniquenessRatio(15);
  matcher_->setSpeckleWindowSize(0);
  matcher_->setPreFilterCap(31);
}

bool DepthSplitStage::drop_far(int v, const SplitInput& in, const cv::Rect& box, double head_mm, cv::Mat& skin) {
  const int ds = std::max(1, opt_.downscale);
  const CameraModel& cam = v == 0 ? rig_.left : rig_.right;
  // The box's outline (8 points, full resolution) into the rectified frame: its rows there.
  corners_.clear();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != 1 || j != 1)
        corners_.emplace_back(static_cast<float>((box.x + box.width * i / 2.0) * ds),
                              static_cast<float>((box.y + box.height * j / 2.0) * ds));
  cv::undistortPoints(corners_, rect_corners_, cv::Mat(cam.K), cv::Mat(cam.dist),
                      cv::Mat(v == 0 ? rect_.R1 : rect_.R2), cv::Mat(v == 0 ? rect_.P1 : rect_.P2));
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
  for (const auto& p : rect_corners_)
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  const cv::Size small = map_x_[0].size();
  // Disparities searched: from 0 to a point a metre before the head (a hand reaching toward
  // the cameras), so no near pixel is matched at a wrong, far disparity for want of range.
  const double near_mm = std::max(opt_.split_near_min_mm, head_mm - 1000);
  const int range = std::min(256, ((static_cast<int>(focal_baseline_ / near_mm / ds) + 16) / 16) * 16);
  const int block = std::max(5, opt_.split_block | 1);
  const int m = block / 2 + 1;
  // The rows and columns matched: the box's, `m` more on each side for the blocks, and `range`
  // more on the side the reference view's matches lie (the left view's are to the left in the
  // right view). Beyond the frame the images are padded by replication, so the box's pixels at
  // the frame's edges are matched too (a backdrop reaching the edge is where the match range
  // would otherwise not fit).
  int rx0 = static_cast<int>(std::floor(x0 / ds)) - m, rx1 = static_cast<int>(std::ceil(x1 / ds)) + m;
  const int ry0 = static_cast<int>(std::floor(y0 / ds)) - m, ry1 = static_cast<int>(std::ceil(y1 / ds)) + m;
  if (v == 0) rx0 -= range; else rx1 += range;
  const cv::Rect ext(rx0, ry0, rx1 - rx0, ry1 - ry0);
  const cv::Rect in_frame = ext & cv::Rect(0, 0, small.width, small.height);
  if (in_frame.width < block + 2 || in_frame.height < block + 2) return false;
  for (int w = 0; w < 2; ++w) {
    cv::remap(in.small[w], bgr_[w], map_x_[w](in_frame), map_y_[w](in_frame), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    cv::cvtColor(bgr_[w], grey_[w], cv::COLOR_BGR2GRAY);
    cv::copyMakeBorder(grey_[w], gray_[w], in_frame.y - ext.y, ext.br().y - in_frame.br().y, in_frame.x - ext.x,
                       ext.br().x - in_frame.br().x, cv::BORDER_REPLICATE);
  }
  matcher_->setNumDisparities(range);
  matcher_->setBlockSize(block);
  if (v == 0) {
    matcher_->compute(gray_[0], gray_[1], disp_);
  } else {
    // The right view as the reference: mirrored, its matches lie to the left in the mirrored
    // left view, as OpenCV's matcher expects.
    cv::flip(gray_[1], gray_[1], 1), cv::flip(gray_[0], gray_[0], 1);
    matcher_->compute(gray_[1], gray_[0], disp_);
    cv::flip(disp_, disp_, 1);
  }
  // Far: a valid match (16ths of a small pixel) at a smaller disparity than a point
  // split_behind_mm behind the head.
  const double far_d = focal_baseline_ / (head_mm + opt_.split_behind_mm) / ds * 16;
  far_.create(skin.size(), CV_8UC1);
  far_(box).setTo(0);
  const cv::Mat& mx = map_x_[v];
  const cv::Mat& my = map_y_[v];
  const int ox = in_frame.x - ext.x, oy = in_frame.y - ext.y;  // in_frame's place in the padded images
  for (int y = 0; y < in_frame.height; ++y) {
    const int16_t* d = disp_.ptr<int16_t>(y + oy) + ox;
    const float* px = mx.ptr<float>(in_frame.y + y) + in_frame.x;
    const float* py = my.ptr<float>(in_frame.y + y) + in_frame.x;
    for (int x = 0; x < in_frame.width; ++x) {
      if (d[x] < 0 || d[x] >= far_d) continue;
      // Splatted back to the raw pixel it came from (the tables map rectified -> raw).
      const int rx = cvRound(px[x]), ry = cvRound(py[x]);
      if (box.contains({rx, ry})) far_.at<uint8_t>(ry, rx) = 255;
    }
  }
  // Close the splat's pinholes, then drop the far pixels from the skin.
  cv::dilate(far_(box), grown_, cv::Mat());
  cv::Mat s = skin(box);
  s.setTo(0, grown_);
  // The matcher's unmatched seams between far pixels (block borders, the frame's edge) are
  // thin: an opening by the skin stage's median aperture drops them, so a hand is not joined
  // to the backdrop's remains by a thread.
  cv::morphologyEx(s, s, cv::MORPH_OPEN, open_);
  return true;
}

void DepthSplitStage::process(const SplitInput& in, SplitOutput& out) {
  out.split = 0;
  for (int v = 0; v < 2; ++v) out.skin[v] = in.skin[v];
  if (!opt_.split_far || !in.face || in.face->area() <= 0 || !(in.head_depth_mm > 0) || max_face_areas_ <= 0) return;
  const int ds = std::max(1, opt_.downscale);
  if (in.small[0].size() != map_x_[0].size() || in.small[1].size() != map_x_[1].size()) return;
  const double limit = max_face_areas_ * in.face->area();
  for (int v = 0; v < 2; ++v) {
    std::vector<MocapRegion>& regions = *in.regions[v];
    kept_.clear();
    bool copied = false;
    int split_here = 0;
    for (const MocapRegion& r : regions) {
      const cv::Rect box = cv::Rect(r.box.x / ds, r.box.y / ds, (r.box.width + ds - 1) / ds, (r.box.height + ds - 1) / ds) &
                           cv::Rect(0, 0, in.skin[v].cols, in.skin[v].rows);
      if (r.area <= limit || box.area() <= 0) {
        kept_.push_back(r);
        continue;
      }
      if (!copied) {  // into the stage's own buffer (no allocation per frame once it is sized)
        in.skin[v].copyTo(skin_copy_[v]);
        out.skin[v] = skin_copy_[v];
        copied = true;
      }
      if (!drop_far(v, in, box, in.head_depth_mm, out.skin[v])) {
        kept_.push_back(r);
        continue;
      }
      // What is left near becomes the region's pieces (at most `regions`, each above min_area).
      builder_.build(out.skin[v](box), box.tl(), opt_, pieces_);
      for (auto& piece : pieces_) piece.split = true;
      kept_.insert(kept_.end(), pieces_.begin(), pieces_.end());
      ++split_here;
    }
    out.split += split_here;
    if (split_here == 0) continue;
    // Largest first, but a piece still larger than a hand (backdrop the matcher found no depth
    // on) after every region that can be a hand or holds the face: when more than `regions`
    // are left, it is what goes.
    const cv::Point fc(in.face->x + in.face->width / 2, in.face->y + in.face->height / 2);
    const auto keep_first = [&](const MocapRegion& r) { return r.area <= limit || (v == 0 && r.box.contains(fc)); };
    std::stable_sort(kept_.begin(), kept_.end(), [&](const MocapRegion& a, const MocapRegion& b) {
      const bool ka = keep_first(a), kb = keep_first(b);
      return ka != kb ? ka : a.area > b.area;
    });
    if (kept_.size() > static_cast<size_t>(std::max(0, opt_.regions))) kept_.resize(static_cast<size_t>(std::max(0, opt_.regions)));
    regions.swap(kept_);
  }
}

}  // namespace handsight::mocap
