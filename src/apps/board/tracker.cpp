// The board's per-frame path (apps/board/board.hpp): skin -> components -> hand network ->
// gesture -> debounce -> homography; stereo touch by triangulation; the IR spot.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "handsight/apps/board/board.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/geometry/triangulation.hpp"

namespace handsight {

using board::Action;

struct BoardTracker::Impl {
  BoardAppOptions opt;
  geometry::CornerCalibration corners;
  std::optional<StereoRig> rig;
  std::optional<geometry::RigTriangulator> tri;
  std::shared_ptr<const SkinLut> skin;
  std::shared_ptr<const board::Models> models;
  board::GestureMap map;
  board::Debounce debounce;
  cv::Rect roi;
  std::vector<board::RegionFinder> finders;  ///< one per view (none in IR mode)
  int scale = 1;  ///< skin and components on every scale-th pixel of the ROI
  int since_touch = 1 << 20;  ///< stereo: frames since the fingertip last touched (two frames running)
  int touch_run = 0;          ///< stereo: frames in a row the fingertip touched
  std::vector<double> scores;                 ///< hand score of each of finders[0]'s regions
  std::vector<std::vector<float>> features;  ///< and its features (the digit reads the best one's)
  static inline const std::vector<board::Region> kNoRegions{};
  static inline const cv::Mat kNoMask{};
  cv::Mat scratch;
  BoardResult result;
  std::optional<cv::Point2d> held_screen;  ///< the cursor stays here while a click gesture is held

  // The fingertip at full resolution: the topmost skin pixels near the coarse tip (the seed's
  // topmost point: the first skin row, mean x of the skin in its top 3 rows).
  cv::Point2d refine_tip(const cv::Mat& img, const cv::Point2d& coarse) {
    if (scale == 1) return coarse;
    const int r = 3 * scale;
    const cv::Rect w = cv::Rect(cvRound(coarse.x) - r, cvRound(coarse.y) - r, 2 * r + 1, 2 * r + 1) & roi;
    if (w.area() == 0) return coarse;
    skin->classify(img(w), tip_mask, tip_hsv);
    for (int y = 0; y < tip_mask.rows; ++y) {
      double sx = 0;
      int n = 0;
      for (int yy = y; yy < std::min(y + 3, tip_mask.rows); ++yy)
        for (int x = 0; x < tip_mask.cols; ++x)
          if (tip_mask.at<uchar>(yy, x) && (yy > y || cv::countNonZero(tip_mask.row(y)) > 0)) sx += x, ++n;
      if (cv::countNonZero(tip_mask.row(y)) == 0) continue;
      return {w.x + sx / n, double(w.y + y)};
    }
    return coarse;
  }
  cv::Mat tip_mask, tip_hsv;

  // The most hand-like region of the left view (score >= hand_threshold), or -1.
  int best_hand(const cv::Mat& img) {
    scores.clear(), features.clear();
    int best = -1;
    for (const board::Region& reg : finders[0].find(img, roi, scale)) {
      features.push_back(models->features(reg));
      scores.push_back(models->hand_score(features.back()));
      if (scores.back() >= opt.hand_threshold && (best < 0 || scores.back() > scores[static_cast<size_t>(best)]))
        best = static_cast<int>(scores.size()) - 1;
    }
    return best;
  }
  const std::vector<board::Region>& regions() const { return finders.empty() ? kNoRegions : finders[0].regions(); }
};

BoardTracker::BoardTracker(const BoardAppOptions& opt, geometry::CornerCalibration corners,
                           std::optional<StereoRig> rig, std::shared_ptr<const SkinLut> skin,
                           std::shared_ptr<const board::Models> models)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = opt;
  m.corners = std::move(corners);
  m.skin = std::move(skin);
  m.models = std::move(models);
  m.map = board::GestureMap::parse(opt.gesture_move, opt.gesture_left, opt.gesture_right);
  m.debounce = board::Debounce(opt.debounce_frames);
  if (opt.mode != BoardMode::Ir && (!m.skin || m.skin->empty() || !m.models))
    throw InputError("board: mono and stereo modes need a skin model and a model set");
  if (opt.mode == BoardMode::Stereo) {
    if (!rig) throw InputError("board: stereo mode needs the stereo rig's calibration (M1 D1 M2 D2 R T)");
    if (!m.corners.plane)
      throw InputError(
          "board: stereo mode needs the picture's plane: make the corner calibration on the stereo source "
          "('handsight calibrate corners --source SRC' writes 'plane' from both views)");
    m.rig = rig;
    m.tri.emplace(*rig);
  }
  const cv::Size is = m.corners.image_size;
  m.roi = cv::Rect(0, 0, is.width, is.height);
  if (opt.roi) {
    std::vector<cv::Point2f> c;
    for (size_t i = 0; i < std::min<size_t>(4, m.corners.image_pts.size()); ++i)
      c.emplace_back(m.corners.image_pts[i]);
    const int margin = std::max(8, is.width / 20);
    cv::Rect b = cv::boundingRect(c);
    b = cv::Rect(b.x - margin, b.y - margin, b.width + 2 * margin, b.height + 2 * margin) & m.roi;
    if (b.area() > 0) m.roi = b;
  }
  m.scale = board::RegionFinder::auto_scale(opt.scale, m.roi.width);
  if (opt.mode != BoardMode::Ir)
    for (int v = 0; v < 2; ++v) m.finders.emplace_back(m.skin, opt.min_area, opt.max_regions);
}
BoardTracker::~BoardTracker() = default;
BoardTracker::BoardTracker(BoardTracker&&) noexcept = default;
BoardTracker& BoardTracker::operator=(BoardTracker&&) noexcept = default;

const BoardResult& BoardTracker::process(const cv::Mat& left, const cv::Mat& right) {
  Impl& m = *impl_;
  const cv::Size is = m.corners.image_size;
  if (left.size() != is)
    throw InputError(fmt::format("board: the corner calibration is for {}x{} images, the frames are {}x{} "
                                 "(calibrate the corners again with this camera)",
                                 is.width, is.height, left.cols, left.rows));
  if (left.type() != CV_8UC3) throw InputError("board: needs colour (BGR) frames");
  BoardResult r;
  if (m.opt.mode == BoardMode::Ir) {
    if (auto p = board::ir_spot(left(m.roi), m.opt.ir_threshold, m.opt.ir_min_area, m.scratch)) {
      r.hand = true;
      r.image = *p + cv::Point2d(m.roi.x, m.roi.y);
      r.screen = m.corners.to_screen(r.image);
      r.raw = r.action = Action::Move;
    }
    m.result = r;
    return m.result;
  }
  if (m.opt.mode == BoardMode::Stereo && (right.size() != left.size() || right.type() != CV_8UC3))
    throw InputError("board: stereo mode needs a stereo source (two colour views of one size)");
  const int best = m.best_hand(left);
  if (best >= 0) {
    const board::Region& reg = m.regions()[static_cast<size_t>(best)];
    r.hand = true;
    r.image = m.refine_tip(left, reg.tip);
    const int d = m.models->digit(m.features[static_cast<size_t>(best)]);
    r.digit = d;
    r.raw = m.map.of[static_cast<size_t>(d)];
    if (m.opt.mode == BoardMode::Stereo) {
      // The same hand in the right view: the largest region whose tip is on (nearly) the same
      // row and left of the left tip (positive disparity).
      double best_gap = 1e9;
      std::optional<cv::Point2d> tip_r;
      for (const board::Region& rr : m.finders[1].find(right, m.roi, m.scale)) {
        if (rr.tip.x > r.image.x + 2) continue;
        const double gap = std::abs(rr.tip.y - r.image.y);
        if (gap < best_gap) best_gap = gap, tip_r = rr.tip;
      }
      if (tip_r && best_gap < 20) {
        const cv::Point3d X = m.tri->midpoint(r.image, m.refine_tip(right, *tip_r));
        const cv::Vec4d& P = *m.corners.plane;
        r.world = X;
        r.distance_mm = std::abs(P[0] * X.x + P[1] * X.y + P[2] * X.z + P[3]) /
                        std::sqrt(P[0] * P[0] + P[1] * P[1] + P[2] * P[2]);
        r.touching = *r.distance_mm < m.opt.touch_mm;
      } else {
        r.touching = false;
      }
      // A click gesture made at the picture counts: a fist's topmost point is its knuckles, a
      // finger's width or more off the wall, so a hand that touched within the last half
      // second may click.
      // Only a touch seen on two frames in a row opens the window: a single frame's wrong
      // right-view match can put a hovering fingertip on the wall.
      m.touch_run = r.touching ? m.touch_run + 1 : 0;
      m.since_touch = m.touch_run >= 2 ? 0 : m.since_touch + 1;
      const bool click = r.raw == Action::LeftClick || r.raw == Action::RightClick;
      if (!r.touching && !(click && m.since_touch <= 15)) r.raw = Action::None;
      if (click && m.since_touch <= 15) r.touching = true;
    }
  }
  r.action = m.debounce.update(r.hand ? r.raw : Action::None, &r.action_changed);
  if (r.hand) {
    // While a click gesture is held the cursor stays where the gesture began (a fist's
    // topmost point is not the pointing fingertip's).
    const cv::Point2d s = m.corners.to_screen(r.image);
    if (r.action == Action::Move || r.action == Action::None || !m.held_screen) m.held_screen = s;
    r.screen = (r.action == Action::LeftClick || r.action == Action::RightClick) ? *m.held_screen : s;
  }
  m.result = r;
  return m.result;
}

const cv::Mat& BoardTracker::skin_mask(int view) const {
  const auto& f = impl_->finders;
  return static_cast<size_t>(view) < f.size() ? f[static_cast<size_t>(view)].mask() : Impl::kNoMask;
}
cv::Rect BoardTracker::roi() const { return impl_->roi; }
const std::vector<board::Region>& BoardTracker::regions() const { return impl_->regions(); }
const geometry::CornerCalibration& BoardTracker::corners() const { return impl_->corners; }

void BoardTracker::draw(const cv::Mat& left, cv::Mat& out) const {
  const Impl& m = *impl_;
  left.copyTo(out);
  if (!skin_mask(0).empty()) {
    cv::Mat sub = out(m.roi), full;
    cv::resize(skin_mask(0), full, sub.size(), 0, 0, cv::INTER_NEAREST);
    sub.setTo(cv::Scalar(60, 60, 230), full);
  }
  std::vector<cv::Point> quad;
  for (size_t i = 0; i < std::min<size_t>(4, m.corners.image_pts.size()); ++i) quad.emplace_back(m.corners.image_pts[i]);
  cv::polylines(out, quad, true, {0, 200, 0}, 1, cv::LINE_AA);
  const auto& regions = m.regions();
  for (size_t i = 0; i < regions.size() && i < m.scores.size(); ++i) {
    const bool hand = m.scores[i] >= m.opt.hand_threshold;
    cv::rectangle(out, regions[i].box, hand ? cv::Scalar(0, 255, 255) : cv::Scalar(128, 128, 128), 1);
  }
  const BoardResult& r = m.result;
  if (r.hand) {
    cv::drawMarker(out, r.image, {255, 255, 0}, cv::MARKER_CROSS, 18, 2);
    std::string text = fmt::format("screen ({:.0f}, {:.0f}) {}", r.screen.x, r.screen.y, to_string(r.action));
    if (r.digit >= 0) text += fmt::format(" digit {}", r.digit);
    if (r.distance_mm) text += fmt::format(" {:.0f} mm{}", *r.distance_mm, r.touching ? " TOUCH" : "");
    cv::putText(out, text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(out, text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 1, cv::LINE_AA);
  }
}

std::shared_ptr<const board::Models> load_board_models(const BoardAppOptions& opt) {
  std::string path = opt.model;
  if (opt.model == "seed" || opt.model == "default") path = opt.model_dir + "/" + opt.model + "_models.yml.gz";
  return std::make_shared<const board::Models>(board::Models::load(resolve_data_path(path)));
}

std::shared_ptr<const SkinLut> load_board_skin(const BoardAppOptions& opt) {
  return std::make_shared<const SkinLut>(SkinLut::load(resolve_data_path(opt.skin)));
}

}  // namespace handsight
