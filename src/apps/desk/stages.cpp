// The desk app's stages: blob, contour, fingertip, 3-D, touch (seed 003 §4-5).
#include "stages.hpp"

#include "handsight/core/paths.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace handsight::desk {

// ----------------------------------------------------------------------------- blob

namespace {
// Otsu's threshold of the grey levels under `mask`: the level that maximises the between-class
// variance; a pixel below it belongs to the dark class.
int otsu_threshold(const cv::Mat& gray, const cv::Mat& mask) {
  std::array<double, 256> h{};
  double n = 0, sum = 0;
  for (int y = 0; y < gray.rows; ++y) {
    const uchar* g = gray.ptr<uchar>(y);
    const uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < gray.cols; ++x)
      if (m[x]) h[g[x]] += 1;
  }
  for (int i = 0; i < 256; ++i) n += h[i], sum += i * h[i];
  if (n == 0) return 0;
  double w0 = 0, s0 = 0, best = -1;
  int t = 0;
  for (int i = 0; i < 256; ++i) {
    w0 += h[i];
    s0 += i * h[i];
    if (w0 == 0 || w0 == n) continue;
    const double m0 = s0 / w0, m1 = (sum - s0) / (n - w0), b = w0 * (n - w0) * (m0 - m1) * (m0 - m1);
    if (b > best) best = b, t = i + 1;
  }
  return t;
}
}  // namespace

BlobStage::BlobStage(const DeskBlobOptions& o, const StereoRig& rig, const geometry::ScreenCalibration& screen)
    : StageOf("blob"), opt_(o) {
  if (opt_.background && !opt_.skin.empty()) skin_lut_ = SkinLut::load(resolve_data_path(opt_.skin));
  // The screen's outline in each view: its edges are straight on the desk but bent by the
  // lens, so each edge is sampled.
  const double W = screen.screen_size.width, H = screen.screen_size.height;
  const cv::Point2d corners[5] = {{0, 0}, {W, 0}, {W, H}, {0, H}, {0, 0}};
  constexpr int kSteps = 24;
  for (int v = 0; v < 2; ++v) {
    const CameraModel& cam = v == 0 ? rig.left : rig.right;
    for (int e = 0; e < 4; ++e)
      for (int k = 0; k < kSteps; ++k) {
        const cv::Point2d s = corners[e] + (corners[e + 1] - corners[e]) * (k / double(kSteps));
        cv::Point3d P = screen.screen_to_world(s);
        if (v == 1) P = rig.to_right(P);
        if (P.z <= 0) continue;
        const cv::Point2d p = cam.project(P);
        polygon_[v].emplace_back(cvRound(p.x), cvRound(p.y));
      }
    area_[v] = cv::Mat::zeros(cam.size, CV_8UC1);
    if (polygon_[v].size() >= 3) cv::fillPoly(area_[v], std::vector<std::vector<cv::Point>>{polygon_[v]}, 255);
    if (opt_.border_px > 0)
      cv::erode(area_[v], area_[v],
                cv::getStructuringElement(cv::MORPH_RECT, {2 * opt_.border_px + 1, 2 * opt_.border_px + 1}));
    cv::Mat inner;
    cv::erode(area_[v], inner, cv::Mat(), cv::Point(-1, -1), 2);
    area_edge_[v] = area_[v] - inner;
    area_box_[v] = cv::boundingRect(area_[v]);
    if (area_box_[v].area() == 0) area_box_[v] = cv::Rect(0, 0, cam.size.width, cam.size.height);
  }
  if (opt_.close_px > 0)
    close_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * opt_.close_px + 1, 2 * opt_.close_px + 1});
  if (opt_.open_px > 0)
    kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * opt_.open_px + 1, 2 * opt_.open_px + 1});
}

void BlobStage::process(const Views& in, Masks& out) {
  for (int v = 0; v < 2; ++v) {
    const cv::Mat& img = in.image[v];
    if (img.channels() == 3)
      cv::cvtColor(img, gray_, cv::COLOR_BGR2GRAY);
    else
      gray_ = img;
    const cv::Mat* roi = &area_[v];
    if (!windows_[v].empty()) {
      roi_ = cv::Mat::zeros(area_[v].size(), CV_8UC1);
      for (const auto& w : windows_[v]) {
        const cv::Rect r = w & cv::Rect(0, 0, roi_.cols, roi_.rows);
        if (r.area() > 0) roi_(r).setTo(255);
      }
      cv::bitwise_and(roi_, area_[v], roi_);
      roi = &roi_;
      cv::Mat inner;
      cv::erode(roi_, inner, cv::Mat(), cv::Point(-1, -1), 2);
      out.edge[v] = roi_ - inner;
    } else {
      out.edge[v] = area_edge_[v];
    }
    if (opt_.luminance == DeskLuminance::Mask) {
      // Seed 003 §4.1: (grey AND mask) == 0 is the hand's shadow on the glowing screen.
      cv::bitwise_and(gray_, cv::Scalar(opt_.mask), out.hand[v]);
      cv::compare(out.hand[v], 0, out.hand[v], cv::CMP_EQ);
    } else {
      int t = opt_.threshold;
      if (opt_.luminance == DeskLuminance::Otsu)
        t = std::clamp(otsu_threshold(gray_(area_box_[v]), (*roi)(area_box_[v])), opt_.otsu_min, opt_.otsu_max);
      threshold_[v] = t;
      cv::compare(gray_, t, out.hand[v], cv::CMP_LT);
    }
    if (opt_.background && img.channels() == 3) {
      // Only inside the screen area's box: outside it the hand mask is cleared below anyway.
      const cv::Rect b = area_box_[v];
      const cv::Mat im = img(b);
      if (picture8_[v].size() != im.size()) {  // the first frame starts the picture
        im.copyTo(picture8_[v]);
        im.convertTo(picture_[v], CV_32FC3);
        if (opt_.background_warmup_frames > 0)
          out.hand[v](b).copyTo(unknown_[v]);  // its dark pixels: hand or dark picture parts
        else
          unknown_[v] = cv::Mat::zeros(im.size(), CV_8UC1);
        unknown_age_[v] = cv::Mat::zeros(im.size(), CV_8UC1);
      }
      cv::absdiff(im, picture8_[v], diff3_);
      cv::transform(diff3_, diff_, cv::Matx13f(1, 1, 1));  // |dB| + |dG| + |dR|, saturated at 255
      cv::compare(diff_, opt_.background_contrast, diff_, cv::CMP_GT);
      cv::bitwise_or(diff_, unknown_[v], diff_);  // where the picture is not known yet, luminance decides
      cv::Mat hand_box = out.hand[v](b);
      if (!close_kernel_.empty()) hand_box.copyTo(dark_);
      cv::bitwise_and(hand_box, diff_, hand_box);
      if (!close_kernel_.empty()) {
        // Gaps the picture test cut into the hand are closed again, but only with dark pixels.
        // A closing by a disc stays inside the mask's bounding box, so only that box (and a
        // margin the dilation reaches into) is worked; the result is the whole image's closing.
        const cv::Rect r = cv::boundingRect(hand_box);
        if (r.area() > 0) {
          const int pad = 2 * opt_.close_px;
          const cv::Rect w = cv::Rect(r.x - pad, r.y - pad, r.width + 2 * pad, r.height + 2 * pad) &
                             cv::Rect(0, 0, hand_box.cols, hand_box.rows);
          cv::morphologyEx(hand_box(w), closed_, cv::MORPH_CLOSE, close_kernel_);
          cv::bitwise_and(closed_, dark_(w), hand_box(w));
        }
      }
    }
    cv::bitwise_and(out.hand[v], *roi, out.hand[v]);
    if (!kernel_.empty()) cv::morphologyEx(out.hand[v], out.hand[v], cv::MORPH_OPEN, kernel_);
    if (opt_.background && img.channels() == 3) {
      // The unknown picture this frame's mask was made with (learning below may resolve it).
      if (frames_[v] <= opt_.background_warmup_frames + 2 * opt_.background_every) unknown_[v].copyTo(unknown_used_[v]);
      learn_picture(v, img(area_box_[v]), out.hand[v](area_box_[v]));
    }
  }
}

bool BlobStage::known(int v, const cv::Point2d& p) const {
  const cv::Mat& u = unknown_used_[v];
  if (u.empty()) return true;
  const cv::Point q(cvRound(p.x) - area_box_[v].x, cvRound(p.y) - area_box_[v].y);
  return !cv::Rect(0, 0, u.cols, u.rows).contains(q) || u.at<uchar>(q) == 0;
}

void BlobStage::learn_picture(int v, const cv::Mat& img, const cv::Mat& hand) {
  // Every `background_every` frames, with the rates scaled to match: outside the (dilated) hand
  // quickly, under it slowly. Per-frame cost stays a fraction of one pass over the image.
  if (frames_[v]++ % opt_.background_every != 0) return;
  const double k = opt_.background_every;
  if (guard_kernel_.empty() && opt_.background_guard_px > 0)
    guard_kernel_ = cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                              {2 * opt_.background_guard_px + 1, 2 * opt_.background_guard_px + 1});
  // With predicted windows a hand is cut by the window, not only by the screen's edge.
  const cv::Mat& hands = opt_.background_islands && windows_[v].empty() ? hands_entering(v, hand) : hand;
  if (!guard_kernel_.empty())
    cv::dilate(hands, guard_, guard_kernel_);
  else
    hands.copyTo(guard_);
  cv::bitwise_not(guard_, free_);
  // Pixels seen for the first time without the hand: the picture starts there from this frame
  // (with a warm-up, a hand present when the app starts is not learnt as the screen).
  cv::bitwise_and(free_, unknown_[v], fresh_);
  cv::accumulateWeighted(img, picture_[v], 1.0, fresh_);
  cv::bitwise_and(unknown_[v], guard_, unknown_[v]);  // still unknown: only what the hand covers
  cv::bitwise_xor(free_, fresh_, free_);              // free and known before this frame
  if (opt_.background_warmup_frames > 0) {
    // Unknown for longer than the warm-up under the hand: take the picture as it is now.
    cv::add(unknown_age_[v], cv::Scalar(1), unknown_age_[v], unknown_[v]);
    const int limit =
        std::min(255, (opt_.background_warmup_frames + opt_.background_every - 1) / opt_.background_every);
    cv::compare(unknown_age_[v], limit, fresh_, cv::CMP_GE);
    cv::bitwise_and(fresh_, unknown_[v], fresh_);
    cv::accumulateWeighted(img, picture_[v], 1.0, fresh_);
    cv::bitwise_xor(unknown_[v], fresh_, unknown_[v]);
  }
  cv::accumulateWeighted(img, picture_[v], std::min(1.0, opt_.background_rate * k), free_);
  if (opt_.background_rate_hand > 0) {
    cv::bitwise_xor(guard_, unknown_[v], guard_);  // under the hand, only where the picture is known
    if (!skin_lut_.empty()) {
      // Skin is classified only inside the hand's box, where it can matter.
      const cv::Rect r = cv::boundingRect(guard_);
      if (r.area() > 0) {
        skin_lut_.classify(img(r), skin_, hsv_);
        cv::Mat g = guard_(r);
        g.setTo(0, skin_);
      }
    }
    cv::accumulateWeighted(img, picture_[v], std::min(1.0, opt_.background_rate_hand * k), guard_);
  }
  picture_[v].convertTo(picture8_[v], CV_8U);
}

const cv::Mat& BlobStage::hands_entering(int v, const cv::Mat& hand) {
  entering_.create(hand.size(), CV_8UC1);
  entering_.setTo(0);
  // Only the hand's bounding box is labelled; a component inside it is whole.
  const cv::Rect r = cv::boundingRect(hand);
  if (r.area() == 0) return entering_;
  const int n = cv::connectedComponents(hand(r), labels_, 8, CV_32S);
  entering_label_.assign(static_cast<size_t>(n), 0);
  const cv::Mat edge = area_edge_[v](area_box_[v])(r);
  for (int y = 0; y < r.height; ++y) {
    const int* l = labels_.ptr<int>(y);
    const uchar* e = edge.ptr<uchar>(y);
    for (int x = 0; x < r.width; ++x)
      if (e[x] && l[x] > 0) entering_label_[static_cast<size_t>(l[x])] = 255;
  }
  cv::Mat out = entering_(r);
  for (int y = 0; y < r.height; ++y) {
    const int* l = labels_.ptr<int>(y);
    uchar* o = out.ptr<uchar>(y);
    for (int x = 0; x < r.width; ++x) o[x] = entering_label_[static_cast<size_t>(l[x])];
  }
  return entering_;
}

// ----------------------------------------------------------------------------- contour

void ContourStage::process(const Masks& in, Contours& out) {
  for (int v = 0; v < 2; ++v) {
    std::vector<ChainContour> all;
    trace_contours(in.hand[v], ContourOptions{opt_.min_area}, all, in.edge[v]);
    out.views[v].clear();
    out.on_edge[v].clear();
    for (auto& c : all) {
      if (opt_.require_edge && !c.touches_roi_edge) continue;
      if (static_cast<int>(out.views[v].size()) >= opt_.max_tips) break;
      std::vector<uint8_t> flags(c.points.size());
      for (size_t k = 0; k < c.points.size(); ++k) flags[k] = in.edge[v].at<uchar>(c.points[k]) ? 1 : 0;
      out.on_edge[v].push_back(std::move(flags));
      out.views[v].push_back(std::move(c));
    }
  }
}

// ----------------------------------------------------------------------------- fingertip

void FingertipStage::fit_end(const ChainContour& cc, int i, DeskTip& t) {
  const auto n = static_cast<int>(cc.points.size());
  if (n < 40) return;
  auto at = [&](int k) { return cv::Point2d(cc.points[static_cast<size_t>(((i + k) % n + n) % n)]); };
  // The midline: midpoints of the contour points 7..14 codes either side (the finger's sides).
  cv::Point2d mid(0, 0);
  for (int k = 7; k <= 14; ++k) mid += (at(k) + at(-k)) * 0.5;
  mid *= 1.0 / 8;
  cv::Point2d u = t.image - mid;
  const double len = cv::norm(u);
  if (len < 1) return;
  u *= 1.0 / len;
  const cv::Point2d w(-u.y, u.x);
  // The half width: the median distance of the sides (6..18 codes either side) from the midline.
  std::array<double, 26> side{};
  for (int k = 6, j = 0; k <= 18; ++k) {
    side[static_cast<size_t>(j++)] = std::abs((at(k) - mid).dot(w));
    side[static_cast<size_t>(j++)] = std::abs((at(-k) - mid).dot(w));
  }
  std::nth_element(side.begin(), side.begin() + 13, side.end());
  // The point farthest along the midline, then a parabola along = c0 + c1 x + c2 x² (x across)
  // through the 13 contour points around it: its vertex is the end of the outline.
  int far = 0;
  double best = -1e18;
  for (int k = -10; k <= 10; ++k)
    if (const double a = (at(k) - mid).dot(u); a > best) best = a, far = k;
  cv::Matx33d ata = cv::Matx33d::zeros();
  cv::Vec3d atb(0, 0, 0);
  for (int k = -6; k <= 6; ++k) {
    const cv::Point2d d = at(far + k) - mid;
    const double x = d.dot(w), y = d.dot(u);
    const cv::Vec3d r(1, x, x * x);
    ata += r * r.t();
    atb += r * y;
  }
  cv::Vec3d c;
  if (!cv::solve(ata, atb, c, cv::DECOMP_SVD)) return;
  const double x0 = c[2] < -1e-6 ? std::clamp(-c[1] / (2 * c[2]), -3.0, 3.0) : 0.0;
  t.end = mid + u * (c[0] + c[1] * x0 + c[2] * x0 * x0) + w * x0;
  t.axis = u;
  t.half_width_px = side[13];
}

void FingertipStage::process(const Contours& in, Tips& out) {
  const FingertipCriteria crit = opt_.criteria();
  for (int v = 0; v < 2; ++v) {
    out.views[v].clear();
    for (size_t c = 0; c < in.views[v].size(); ++c) {
      const ChainContour& cc = in.views[v][c];
      const std::vector<uint8_t>& edge = in.on_edge[v][c];
      int norm = 0, i = -1;
      if (opt_.pick == DeskTipPick::Norm) {
        i = find_fingertip(cc.codes, crit, scratch_, &edge, &norm);
      } else {
        // Where the blob enters the searched area: the mean of its points on the area's edge.
        cv::Point2d entry(0, 0);
        int ne = 0;
        for (size_t k = 0; k < cc.points.size(); ++k)
          if (edge[k]) entry += cv::Point2d(cc.points[k]), ++ne;
        if (ne == 0) {
          i = find_fingertip(cc.codes, crit, scratch_, &edge, &norm);
        } else {
          entry *= 1.0 / ne;
          direction_cancellation_all(cc.codes, crit.s, scratch_);
          double best = -1;
          for (size_t k = 0; k < scratch_.size(); ++k) {
            if (edge[k]) continue;
            const Dcv& d = scratch_[k];
            const int a0 = std::abs(d[0]), a1 = std::abs(d[1]), a2 = std::abs(d[2]), a3 = std::abs(d[3]);
            if (std::max({a0, a1, a2, a3}) > crit.max_component || a0 + a1 + a2 + a3 > crit.max_norm) continue;
            const double far = cv::norm(cv::Point2d(cc.points[k]) - entry);
            if (far > best) best = far, i = static_cast<int>(k), norm = a0 + a1 + a2 + a3;
          }
        }
      }
      if (i < 0) continue;
      DeskTip t;
      // Sub-pixel: the mean of the contour points around the tip.
      const auto n = static_cast<int>(cc.points.size());
      cv::Point2d m(0, 0);
      for (int k = -opt_.refine_codes; k <= opt_.refine_codes; ++k)
        m += cv::Point2d(cc.points[static_cast<size_t>(((i + k) % n + n) % n)]);
      t.image = t.end = m * (1.0 / (2 * opt_.refine_codes + 1));
      if (opt_.end_fit) fit_end(cc, i, t);
      t.contour = static_cast<int>(c);
      t.norm = norm;
      out.views[v].push_back(t);
    }
  }
}

// ----------------------------------------------------------------------------- 3-D

std::vector<cv::Point3d> StereoStage::predictions(double t) const {
  std::vector<cv::Point3d> p;
  for (const auto& l : live_) {
    const cv::Vec3d v = l.filter.velocity();
    const double dt = t - l.t;
    p.push_back(l.filter.position() + cv::Point3d(v[0] * dt, v[1] * dt, v[2] * dt));
  }
  return p;
}

cv::Point3d StereoStage::cap_apex(const cv::Point3d& X, const DeskTip& left) const {
  if (left.half_width_px <= 0 || X.z <= 0) return X;
  // Left camera frame. r0: the line of sight to X; u: the direction across it in which the
  // finger runs in the left image (towards its tip), from the ray through a point 3 px back.
  const cv::Vec3d x(X.x, X.y, X.z), r0 = cv::normalize(x);
  const cv::Vec3d back = rig_.left.ray(left.image - 3 * left.axis);
  const double along = back.dot(r0);
  if (along <= 1e-9) return X;
  const cv::Vec3d u = cv::normalize(x - back * (x.dot(r0) / along));
  // The end's radius from its half width in the image. X is the silhouette point: the centre
  // is r behind it across the line of sight, the apex r from the centre along the axis
  // a = cos(p) u + sin(p) r0, with p chosen so that the axis is cap_pitch_deg down the screen.
  const double r = left.half_width_px * X.z / rig_.left.K(0, 0);
  const cv::Vec3d n = plane_.normal;
  const double al = u.dot(n), be = r0.dot(n), len = std::hypot(al, be);
  if (len < 1e-9) return X;
  const double p0 = std::atan2(be, al),
               dp = std::acos(std::clamp(-std::sin(opt_.cap_pitch_deg * CV_PI / 180) / len, -1.0, 1.0));
  double phi = 0, best = 1e9;  // of the two axes at that pitch, the one nearest the image's direction
  for (const double p : {std::remainder(p0 + dp, 2 * CV_PI), std::remainder(p0 - dp, 2 * CV_PI)})
    if (std::cos(p) > 0 && std::abs(p) < best) best = std::abs(p), phi = p;
  if (best > 1e8) return X;
  const cv::Vec3d apex = x + (std::cos(phi) * u + std::sin(phi) * r0 - u) * r;
  return {apex[0], apex[1], apex[2]};
}

void StereoStage::process(const Tips& in, Tracks& out) {
  // Pairs of left/right tips by the gap between their rays, smallest first.
  struct Pair {
    int l, r;
    double gap;
    cv::Point3d X;
    cv::Point3d apex;  ///< from the outline ends
  };
  std::vector<Pair> pairs;
  for (size_t i = 0; i < in.views[0].size(); ++i)
    for (size_t j = 0; j < in.views[1].size(); ++j) {
      double gap = 0;
      const cv::Point3d X = tri_.midpoint(in.views[0][i].image, in.views[1][j].image, &gap);
      const double h = plane_.signed_distance(X);
      if (gap <= opt_.max_ray_gap_mm && X.z > 0 && h >= opt_.min_height_mm && h <= opt_.max_height_mm)
        pairs.push_back({int(i), int(j), gap, X, X});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.gap < b.gap; });
  std::vector<Pair> meas;
  std::vector<bool> used_l(in.views[0].size()), used_r(in.views[1].size());
  for (const auto& p : pairs) {
    if (used_l[static_cast<size_t>(p.l)] || used_r[static_cast<size_t>(p.r)]) continue;
    used_l[static_cast<size_t>(p.l)] = used_r[static_cast<size_t>(p.r)] = true;
    meas.push_back(p);
    const DeskTip &l = in.views[0][static_cast<size_t>(p.l)], &r = in.views[1][static_cast<size_t>(p.r)];
    const cv::Point3d ends = tri_.midpoint(l.end, r.end);
    meas.back().apex = opt_.cap_model ? cap_apex(ends, l) : ends;
  }
  // Predict every fingertip to this frame, then give each measurement to the nearest prediction.
  for (auto& l : live_) {
    l.filter.predict(std::max(0.0, t_ - l.t));
    l.apex_filter.predict(std::max(0.0, t_ - l.t));
    l.t = t_;
    l.track.measured = false;
  }
  struct Cand {
    size_t live, m;
    double d;
  };
  std::vector<Cand> cands;
  for (size_t a = 0; a < live_.size(); ++a)
    for (size_t m = 0; m < meas.size(); ++m) {
      const double d = cv::norm(live_[a].filter.position() - meas[m].X);
      if (d <= opt_.match_radius_mm) cands.push_back({a, m, d});
    }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.d < b.d; });
  std::vector<bool> live_done(live_.size()), meas_done(meas.size());
  auto take = [&](Live& l, const Pair& p) {
    l.track.measured = true;
    ++l.track.hits;
    l.track.unseen = 0;
    l.track.left = in.views[0][static_cast<size_t>(p.l)].image;
    l.track.right = in.views[1][static_cast<size_t>(p.r)].image;
    l.track.measured_world = p.X;
    l.track.measured_apex = p.apex;
  };
  for (const auto& c : cands) {
    if (live_done[c.live] || meas_done[c.m]) continue;
    live_done[c.live] = meas_done[c.m] = true;
    live_[c.live].filter.correct(meas[c.m].X);
    live_[c.live].apex_filter.correct(meas[c.m].apex);
    take(live_[c.live], meas[c.m]);
  }
  for (auto& l : live_)
    if (!l.track.measured) ++l.track.unseen;
  live_.erase(std::remove_if(live_.begin(), live_.end(),
                             [&](const Live& l) { return l.track.unseen > opt_.lost_frames; }),
              live_.end());
  for (size_t m = 0; m < meas.size(); ++m) {
    if (meas_done[m]) continue;
    Live l{DeskTrack{}, track::ConstantVelocityKalman(opt_.kalman()), track::ConstantVelocityKalman(opt_.kalman()), t_};
    l.track.id = next_id_++;
    l.filter.reset(meas[m].X);
    l.apex_filter.reset(meas[m].apex);
    take(l, meas[m]);
    live_.push_back(l);
  }
  out.t = t_;
  out.tracks.clear();
  for (auto& l : live_) {
    l.track.world = l.filter.position();
    l.track.apex = l.apex_filter.position();
    out.tracks.push_back(l.track);
  }
}

// ----------------------------------------------------------------------------- touch

namespace {
// The element of `list` whose screen point is nearest `p`, at most `radius` away (end() if none).
template <typename List, typename ScreenOf>
typename List::iterator nearest_within(List& list, const cv::Point2d& p, double radius, ScreenOf screen_of) {
  auto best = list.end();
  double best_d = radius;
  for (auto it = list.begin(); it != list.end(); ++it) {
    const double d = cv::norm(screen_of(*it) - p);
    if (d <= best_d) best_d = d, best = it;
  }
  return best;
}
}  // namespace

void TouchStage::process(const Tracks& in, Pointers& out) {
  out.pointers.clear();
  out.steps.clear();
  // Fingertips that ended while touching: their touch is held (below) for a new track to continue.
  // Fingertips that ended not touching: a new track near one carries on its descent (below).
  for (auto e = ended_.begin(); e != ended_.end();)
    e = ++e->frames > opt_.descent_carry_frames ? ended_.erase(e) : e + 1;
  for (const auto& s : states_) {
    if (std::any_of(in.tracks.begin(), in.tracks.end(), [&](const DeskTrack& t) { return t.id == s.track; })) continue;
    if (s.touch.touching())
      held_.push_back(s);  // a live state's lost_frames is 0
    else
      ended_.push_back({s.decided, s.peak_mm, 0});
  }
  std::vector<State> next;
  for (const auto& t : in.tracks) {
    auto it = std::find_if(states_.begin(), states_.end(), [&](const State& s) { return s.track == t.id; });
    State s = it != states_.end() ? *it : State{t.id, TouchHysteresis(opt_), -1, -1e9, {}, {}, 0};
    DeskPointer p;
    p.track = t.id;
    p.world = t.apex;
    p.plane_distance_mm = screen_.plane.signed_distance(t.apex);
    // Seed 003 §5: the fingertip's projection on the screen, mapped to screen pixels.
    p.screen = screen_.map.map(screen_.plane.project(t.apex));
    // Presses, releases and the tracks a touch or a descent carries on to are decided on the
    // contour tips' point (see DeskTrack::apex).
    const double decide_mm = screen_.plane.signed_distance(t.world);
    const cv::Point2d decided = screen_.map.map(screen_.plane.project(t.world));
    if (it == states_.end()) {
      // A new track near a held touch continues it: same touch id, still down, no new press.
      const auto held = nearest_within(held_, decided, opt_.rejoin_px, [](const State& h) { return h.decided; });
      if (held != held_.end()) {
        s.touch = held->touch, s.touch_id = held->touch_id;
        held_.erase(held);
      } else {
        const auto near =
            nearest_within(ended_, decided, opt_.descent_carry_px, [](const Ended& e) { return e.screen; });
        if (near != ended_.end()) s.peak_mm = near->peak_mm, ended_.erase(near);
      }
    }
    p.image = t.apex.z > 0 ? rig_.left.project(t.apex) : t.left;
    // Seed 003 §5 thresholds, on measured frames of a confirmed fingertip only.
    if (t.measured) s.peak_mm = std::max(s.peak_mm, decide_mm);
    const bool descended = s.peak_mm - decide_mm >= opt_.descent_mm;
    const bool may = t.measured && t.hits >= opt_.min_hits && (t.picture_known || s.touch.touching()) &&
                     (descended || !opt_.require_hover || s.touch.touching());
    const auto step = may ? s.touch.update(decide_mm, p.screen) : TouchHysteresis::Step::None;
    if (step == TouchHysteresis::Step::Down) s.touch_id = next_touch_++;
    p.touching = s.touch.touching();
    p.touch_id = p.touching || step == TouchHysteresis::Step::Up ? s.touch_id : -1;
    if (step != TouchHysteresis::Step::None) out.steps.emplace_back(static_cast<int>(out.pointers.size()), step);
    out.pointers.push_back(p);
    s.last = p;
    s.decided = decided;
    next.push_back(s);
  }
  // A held touch stays down at its last point (sinks keep it alive: a TUIO cursor does not
  // vanish and come back) for grace_frames, then ends (touch_up there, marked lost).
  for (auto h = held_.begin(); h != held_.end();) {
    DeskPointer p = h->last;
    p.touch_id = h->touch_id;
    if (h->lost_frames++ < opt_.grace_frames) {
      out.pointers.push_back(p);
      ++h;
      continue;
    }
    h->touch.lost();
    p.touching = false;
    p.lost = true;
    out.steps.emplace_back(static_cast<int>(out.pointers.size()), TouchHysteresis::Step::Up);
    out.pointers.push_back(p);
    h = held_.erase(h);
  }
  states_ = std::move(next);
}

}  // namespace handsight::desk
