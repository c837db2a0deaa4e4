// The mocap stages: skin regions, labels, 3-D tracking, skeleton (seed 001 §4.6, §4.4; §2.3).
#include "stages.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/geometry/triangulation.hpp"

namespace handsight {

const char* mocap_effector_name(int e) {
  switch (e) {
    case kMocapHead: return "head";
    case kMocapLeft: return "left";
    case kMocapRight: return "right";
    default: return "?";
  }
}

std::string mocap_cascade_path(const std::string& path) {
  const std::string p = path.empty() ? "/usr/share/opencv4/haarcascades/haarcascade_frontalface_alt2.xml" : path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    throw InputError("mocap: face cascade '" + p + "': does not exist" +
                     (path.empty() ? " (install the Debian package opencv-data, or --set cascade=FILE)" : ""));
  return p;
}

}  // namespace handsight

namespace handsight::mocap {

// ----------------------------------------------------------------------------- skin

SkinStage::SkinStage(const MocapSkinOptions& o, const char* name) : StageOf(name), opt_(o) {
  if (opt_.median > 1 && opt_.median % 2 == 0)
    throw InputError(fmt::format("mocap: skin.median must be odd (an aperture), got {}", opt_.median));
}

void SkinStage::reset() { ref_.release(), bg_.release(), has_bg_.release(), steady_.release(); }

void SkinStage::suppress_background(const cv::Mat& img, cv::Mat& skin, const std::vector<cv::Rect>* protect,
                                    int ds) {
  if (ref_.size() != img.size()) {
    img.copyTo(ref_);
    img.copyTo(bg_);
    has_bg_.create(img.size(), CV_8UC1);
    has_bg_.setTo(0);
    steady_.create(img.size(), CV_8UC1);
    steady_.setTo(0);
    guard_.create(img.size(), CV_8UC1);
  }
  guard_.setTo(0);
  if (protect)
    for (const cv::Rect& r : *protect) {
      const cv::Rect s(r.x / ds, r.y / ds, (r.width + ds - 1) / ds + 1, (r.height + ds - 1) / ds + 1);
      guard_(s & cv::Rect(0, 0, img.cols, img.rows)).setTo(255);
    }
  const int steady_tol = opt_.bg_steady, diff_tol = opt_.bg_diff;
  const int need = std::min(opt_.bg_frames, 255);
  for (int y = 0; y < img.rows; ++y) {
    const uchar* p = img.ptr<uchar>(y);
    uchar* ref = ref_.ptr<uchar>(y);
    uchar* bg = bg_.ptr<uchar>(y);
    uchar* known = has_bg_.ptr<uchar>(y);
    uchar* cnt = steady_.ptr<uchar>(y);
    const uchar* guard = guard_.ptr<uchar>(y);
    uchar* m = skin.ptr<uchar>(y);
    for (int x = 0; x < img.cols; ++x, p += 3, ref += 3, bg += 3) {
      // Steadiness: the colour stays near a reference that follows slow drift (exposure).
      const int dr = std::max({std::abs(p[0] - ref[0]), std::abs(p[1] - ref[1]), std::abs(p[2] - ref[2])});
      if (dr > steady_tol) {
        ref[0] = p[0], ref[1] = p[1], ref[2] = p[2];
        cnt[x] = 0;
      } else {
        for (int c = 0; c < 3; ++c) ref[c] = static_cast<uchar>(ref[c] + (p[c] - ref[c]) / 8);
        if (cnt[x] < 255) ++cnt[x];
      }
      if (cnt[x] >= need && !guard[x]) {
        bg[0] = ref[0], bg[1] = ref[1], bg[2] = ref[2];
        known[x] = 255;
      }
      if (known[x] && m[x]) {
        const int db = std::max({std::abs(p[0] - bg[0]), std::abs(p[1] - bg[1]), std::abs(p[2] - bg[2])});
        if (db <= diff_tol) m[x] = 0;
      }
    }
  }
}

void RegionBuilder::build(const cv::Mat& mask, cv::Point offset, const MocapSkinOptions& opt,
                          std::vector<MocapRegion>& out) {
  out.clear();
  const int ds = std::max(1, opt.downscale);
  cv::findContours(mask, contours_, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE, offset);
  // The largest regions (cvContourArea), at least min_area at full resolution.
  order_.clear();
  const double min_area = static_cast<double>(opt.min_area) / (ds * ds);
  for (size_t i = 0; i < contours_.size(); ++i) {
    const double a = cv::contourArea(contours_[i]);
    if (a >= min_area) order_.emplace_back(a, static_cast<int>(i));
  }
  const size_t keep = std::min(order_.size(), static_cast<size_t>(std::max(0, opt.regions)));
  std::partial_sort(order_.begin(), order_.begin() + static_cast<long>(keep), order_.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  const double half = (ds - 1) / 2.0;  // a small pixel's centre in full-resolution pixels
  for (size_t k = 0; k < keep; ++k) {
    const auto& c = contours_[static_cast<size_t>(order_[k].second)];
    cv::Point2d p;
    const cv::Rect box = cv::boundingRect(c);
    // The region's moments: centroid and principal axis (the second central moments' larger
    // eigenvector) with the spreads along and across it.
    const cv::Moments m = cv::moments(c);
    const cv::Point2d centroid = m.m00 > 0 ? cv::Point2d(m.m10 / m.m00, m.m01 / m.m00)
                                           : cv::Point2d(box.x + box.width / 2.0, box.y + box.height / 2.0);
    cv::Point2d axis(1, 0);
    double along = 0, across = 0;
    if (m.m00 > 0) {
      const double a = m.mu20 / m.m00, b = m.mu11 / m.m00, d = m.mu02 / m.m00;
      const double tr = (a + d) / 2, disc = std::sqrt(std::max(0.0, (a - d) * (a - d) / 4 + b * b));
      const double l1 = tr + disc, l2 = std::max(0.0, tr - disc);
      const double theta = 0.5 * std::atan2(2 * b, a - d);
      axis = {std::cos(theta), std::sin(theta)};
      along = std::sqrt(std::max(0.0, l1)), across = std::sqrt(l2);
    }
    double radius = 0;
    switch (opt.centre) {
      case MocapCentre::Seed: p = cv::minAreaRect(c).center; break;  // cvMinAreaRect2's centre
      case MocapCentre::Centroid: p = centroid; break;
      case MocapCentre::Palm: {
        // The deepest point of the filled region: the palm, not the fingers' side of the blob.
        region_.create(box.height + 2, box.width + 2, CV_8UC1);
        region_.setTo(0);
        cv::drawContours(region_, contours_, order_[k].second, 255, cv::FILLED, cv::LINE_8, cv::noArray(), 0,
                         cv::Point(1 - box.x, 1 - box.y));
        cv::distanceTransform(region_, dist_, cv::DIST_L2, cv::DIST_MASK_PRECISE);
        double mx = 0;
        cv::Point at;
        cv::minMaxLoc(dist_, nullptr, &mx, nullptr, &at);
        p = {at.x - 1.0 + box.x, at.y - 1.0 + box.y};
        // The core's distance-weighted centre: the single deepest pixel wanders along the
        // palm's flat top with the fingers' spread.
        if (opt.palm_core > 0) {
          const float floor = static_cast<float>(opt.palm_core * mx);
          double sx = 0, sy = 0, sw = 0;
          for (int y = 0; y < dist_.rows; ++y) {
            const float* row = dist_.ptr<float>(y);
            for (int x = 0; x < dist_.cols; ++x)
              if (row[x] >= floor) sx += row[x] * x, sy += row[x] * y, sw += row[x];
          }
          if (sw > 0) p = {sx / sw - 1.0 + box.x, sy / sw - 1.0 + box.y};
        }
        const cv::Point2d to_c = centroid - p;
        const double n = cv::norm(to_c);
        if (n > 1e-9) p += to_c * std::min(1.0, opt.palm_shift + opt.palm_shift_radii * mx / n);
        radius = mx * ds;
        break;
      }
    }
    out.push_back({.centre = {p.x * ds + half, p.y * ds + half},
                           .box = cv::Rect(box.x * ds, box.y * ds, box.width * ds, box.height * ds),
                           .area = order_[k].first * ds * ds,
                           .centroid = {centroid.x * ds + half, centroid.y * ds + half},
                           .axis = axis,
                           .radius = radius,
                           .spread_along = along * ds,
                           .spread_across = across * ds});
  }
}

void SkinStage::process(const View& in, Regions& out) {
  out.regions.clear();
  if (in.image.empty()) return;
  if (in.image.type() != CV_8UC3) throw InputError("mocap: skin needs BGR frames (CV_8UC3)");
  const int ds = std::max(1, opt_.downscale);
  const cv::Mat* src = &in.image;
  if (ds > 1) {
    cv::resize(in.image, small_, cv::Size(in.image.cols / ds, in.image.rows / ds), 0, 0, cv::INTER_AREA);
    src = &small_;
  }
  segmented_ = *src;
  // Seed §4.6: cvCvtColor to HSV, cvInRangeS, a median filter, external contours. (A 6-bit
  // BGR table instead of the conversion moved the range's edges: seed 3's labels 0.929 -> 0.875.)
  cv::cvtColor(*src, hsv_, cv::COLOR_BGR2HSV);
  if (opt_.h_min <= opt_.h_max) {
    cv::inRange(hsv_, cv::Scalar(opt_.h_min, opt_.s_min, opt_.v_min), cv::Scalar(opt_.h_max, opt_.s_max, opt_.v_max),
                raw_);
  } else {  // the range wraps through red (H = 180 = 0)
    cv::inRange(hsv_, cv::Scalar(opt_.h_min, opt_.s_min, opt_.v_min), cv::Scalar(180, opt_.s_max, opt_.v_max), raw_);
    cv::inRange(hsv_, cv::Scalar(0, opt_.s_min, opt_.v_min), cv::Scalar(opt_.h_max, opt_.s_max, opt_.v_max), raw2_);
    cv::bitwise_or(raw_, raw2_, raw_);
  }
  if (opt_.background) suppress_background(*src, raw_, in.protect, ds);
  if (opt_.median > 1) {
    // The median of a 0/255 mask is the majority of its window: a box mean >= 128 (at least
    // (k*k+1)/2 of k*k set; the mean of (k*k+1)/2 is above 127.5, of one fewer below). A box
    // filter is a fraction of medianBlur's time; the result is the same mask.
    cv::blur(raw_, mask_, cv::Size(opt_.median, opt_.median), cv::Point(-1, -1), cv::BORDER_REPLICATE);
    cv::threshold(mask_, mask_, 127, 255, cv::THRESH_BINARY);
  }
  else
    raw_.copyTo(mask_);
  builder_.build(mask_, {0, 0}, opt_, out.regions);
}

// ----------------------------------------------------------------------------- labels

LabelStage::LabelStage(const MocapLabelOptions& o)
    : StageOf("labels"), opt_(o), rules_{.max_face_areas = o.hand_max_face_areas, .piece_gap = o.arm_piece_gap} {
  hand_cand_.reserve(16);
  const std::string path = mocap_cascade_path(o.cascade);
  if (!cascade_.load(path) || cascade_.empty())
    throw InputError("mocap: face cascade '" + path + "': not a Haar cascade OpenCV can read");
  found_.reserve(16);
}

void LabelStage::reset() {
  known_ = {false, false, false};
  vel_ = {};
}

bool LabelStage::detect_in(const cv::Mat& image, const cv::Rect& roi, cv::Rect& face) {
  const cv::Rect r = roi & cv::Rect(0, 0, image.cols, image.rows);
  if (r.width < opt_.min_face_px || r.height < opt_.min_face_px) return false;
  const int side = std::min(r.width, r.height);
  // Inside a region the face fills a good part of it: skip the small scales. (Shrinking the
  // patch so the smallest face is the cascade's window instead loses the 40-60 px faces of
  // sim:mocap at 1.6 m: measured, dropped.)
  const int min_side = std::max(opt_.min_face_px, opt_.full_frame ? 0 : side / 3);
  cv::cvtColor(image(r), gray_, cv::COLOR_BGR2GRAY);
  cv::equalizeHist(gray_, patch_);
  found_.clear();
  cascade_.detectMultiScale(patch_, found_, opt_.scale_factor, opt_.min_neighbors, 0, cv::Size(min_side, min_side),
                            cv::Size(side, side));
  if (found_.empty()) return false;
  face = *std::max_element(found_.begin(), found_.end(),
                           [](const cv::Rect& a, const cv::Rect& b) { return a.area() < b.area(); });
  face.x += r.x, face.y += r.y;
  return true;
}

double LabelStage::skin_share(const LabelInput& in, const cv::Rect& face) {
  if (in.skin.empty()) return 1.0;
  const int ds = std::max(1, in.skin_scale);
  const cv::Rect r = cv::Rect(face.x / ds, face.y / ds, std::max(1, face.width / ds), std::max(1, face.height / ds)) &
                     cv::Rect(0, 0, in.skin.cols, in.skin.rows);
  return r.area() > 0 ? static_cast<double>(cv::countNonZero(in.skin(r))) / r.area() : 0.0;
}

bool LabelStage::redetect(const cv::Mat& image, cv::Rect& face) {
  const cv::Rect& f = last_face_;
  const int gx = f.width * 6 / 10, gy = f.height * 6 / 10;
  const cv::Rect r = cv::Rect(f.x - gx, f.y - gy, f.width + 2 * gx, f.height + 2 * gy) & cv::Rect(0, 0, image.cols, image.rows);
  const int lo = std::max(opt_.min_face_px, f.width * 7 / 10), hi = f.width * 3 / 2;
  if (r.width < lo || r.height < lo) return false;
  // The smallest face looked for becomes 28 px (the cascade's window is 20): fewer pixels, fewer scales.
  const double scale = std::min(1.0, 28.0 / lo);
  cv::cvtColor(image(r), gray_, cv::COLOR_BGR2GRAY);
  if (scale < 1.0) {
    cv::resize(gray_, small_, cv::Size(), scale, scale, cv::INTER_AREA);
  } else {
    gray_.copyTo(small_);
  }
  cv::equalizeHist(small_, patch_);
  found_.clear();
  const int slo = std::max(20, cvRound(lo * scale)), shi = std::max(slo, cvRound(hi * scale));
  // (Coarser steps, 1.15, lost Megamind frames: 0.988 -> 0.968.)
  cascade_.detectMultiScale(patch_, found_, opt_.scale_factor, opt_.min_neighbors, 0, cv::Size(slo, slo),
                            cv::Size(shi, shi));
  if (found_.empty()) return false;
  // The one nearest the last face's centre.
  const cv::Point2d c0(f.x + f.width / 2.0, f.y + f.height / 2.0);
  double bd = 1e300;
  for (const cv::Rect& q : found_) {
    const cv::Rect g(r.x + cvRound(q.x / scale), r.y + cvRound(q.y / scale), cvRound(q.width / scale),
                     cvRound(q.height / scale));
    const double d = cv::norm(cv::Point2d(g.x + g.width / 2.0, g.y + g.height / 2.0) - c0);
    if (d < bd) bd = d, face = g;
  }
  return true;
}

bool LabelStage::follow(const cv::Mat& image, cv::Rect& face, bool& tracked) {
  tracked = false;
  // Right after a detection, the template (a fraction of the cascade's time); else, or when
  // it does not match, the detector.
  if (opt_.face_track_frames > 0 && tracked_frames_ < opt_.face_track_frames && face_templ_.ready() &&
      face_templ_.track(image, face)) {
    ++tracked_frames_;
    tracked = true;
    return true;
  }
  return redetect(image, face);
}

int LabelStage::merge_head(std::vector<MocapRegion>& regions, const cv::Rect& face) {
  // The head's pieces: centres across the face's width, from its top to half a face below it.
  const cv::Rect zone(face.x - face.width / 5, face.y, face.width + 2 * (face.width / 5), face.height * 3 / 2);
  int head = -1;
  MocapRegion merged{.centre = {face.x + face.width / 2.0, face.y + face.height / 2.0}, .box = face, .area = 0};
  for (int i = 0; i < static_cast<int>(regions.size()); ++i) {
    const MocapRegion& r = regions[static_cast<size_t>(i)];
    if (!zone.contains(cv::Point(cvRound(r.centre.x), cvRound(r.centre.y)))) continue;
    // A hand held against the face is wider or taller than the zone: not a piece of the head.
    if ((r.box & zone).area() * 2 < r.box.area()) continue;
    merged.box |= r.box;
    merged.area += r.area;
    if (head < 0) head = i;
  }
  // Its centroid: the pieces' (area-weighted; the stereo pairing compares centroids).
  cv::Point2d sum(0, 0);
  for (const MocapRegion& r : regions)
    if (zone.contains(cv::Point(cvRound(r.centre.x), cvRound(r.centre.y))) && (r.box & zone).area() * 2 >= r.box.area())
      sum += r.area * r.centroid;
  merged.centroid = merged.area > 0 ? sum * (1.0 / merged.area) : merged.centre;
  merged.area = std::max(merged.area, 0.5 * face.area());
  if (head < 0) {  // no skin region on the face (its colours outside the range): the face box is the region
    regions.push_back(merged);
    return static_cast<int>(regions.size()) - 1;
  }
  // The merged region replaces the first piece; the others go.
  int kept = 0;
  for (int i = 0; i < static_cast<int>(regions.size()); ++i) {
    const MocapRegion& r = regions[static_cast<size_t>(i)];
    const bool piece = zone.contains(cv::Point(cvRound(r.centre.x), cvRound(r.centre.y))) &&
                       (r.box & zone).area() * 2 >= r.box.area();
    if (i == head) {
      regions[static_cast<size_t>(kept++)] = merged;
      head = kept - 1;
    } else if (!piece) {
      regions[static_cast<size_t>(kept++)] = r;
    }
  }
  regions.resize(static_cast<size_t>(kept));
  return head;
}

void LabelStage::process(const LabelInput& in, MocapLabels& out) {
  auto& regions = *in.regions;
  int n = static_cast<int>(regions.size());
  out.region = {-1, -1, -1};
  out.face_detected = out.face_tracked = false;
  out.face.reset();
  std::array<cv::Point2d, 3> pred;
  for (int e = 0; e < 3; ++e) {
    const double dt = std::clamp(in.t - seen_t_[e], 0.0, 0.5);  // coast at most half a second
    pred[e] = pos_[e] + vel_[e] * dt;
  }
  auto nearest = [&](const cv::Point2d& p, int skip) {
    int best = -1;
    double bd = 1e300;
    for (int i = 0; i < n; ++i) {
      if (i == skip) continue;
      const double d = cv::norm(regions[static_cast<size_t>(i)].centre - p);
      if (d < bd) bd = d, best = i;
    }
    return std::pair<int, double>(best, bd);
  };
  // 1. The head: a face inside a candidate region (the region nearest the last head first, so a
  //    steady head costs one detection), or on the whole frame the seed's way.
  int head = -1;
  cv::Rect face;
  if (opt_.full_frame) {
    if (detect_in(in.image, cv::Rect(0, 0, in.image.cols, in.image.rows), face)) {
      const cv::Point2d fc(face.x + face.width / 2.0, face.y + face.height / 2.0);
      head = nearest(fc, -1).first;
      out.face_detected = true, out.face = face;
    }
  } else if (known_[kMocapHead] && in.t - face_t_ < 1.0 && follow(in.image, face, out.face_tracked)) {
    // Followed: the face again near where it was (a face region may have split or shrunk).
    out.face_detected = true, out.face = face;
  } else if (n > 0) {
    std::array<int, 8> order{};
    const int m = std::min(n, 8);
    for (int i = 0; i < m; ++i) order[static_cast<size_t>(i)] = i;
    if (known_[kMocapHead])
      std::sort(order.begin(), order.begin() + m, [&](int a, int b) {
        return cv::norm(regions[static_cast<size_t>(a)].centre - pred[kMocapHead]) <
               cv::norm(regions[static_cast<size_t>(b)].centre - pred[kMocapHead]);
      });
    // While the head is followed, the other regions are searched only every few frames (a face
    // does not jump into a hand; the persistence rule covers the frames between).
    ++calls_;
    const bool following = known_[kMocapHead] && in.t - face_t_ < 1.0;
    const int tries = following && calls_ % opt_.search_every != 0 ? 1 : m;
    for (int k = 0; k < tries && head < 0; ++k) {
      const MocapRegion& r = regions[static_cast<size_t>(order[static_cast<size_t>(k)])];
      // The region grown by the margin, and to a square of its longer side: a face's skin region
      // may be a piece of the face (its shaded half, the chin and neck).
      const bool piece = std::max(r.box.width, r.box.height) < 4 * opt_.min_face_px;
      const int side = piece ? std::max(r.box.width, r.box.height) : 0;
      const int gx = static_cast<int>(r.box.width * opt_.margin) + std::max(0, side - r.box.width) / 2;
      const int gy = static_cast<int>(r.box.height * opt_.margin) + std::max(0, side - r.box.height) / 2;
      const cv::Rect roi(r.box.x - gx, r.box.y - gy, r.box.width + 2 * gx, r.box.height + 2 * gy);
      // While a face is followed, one of another size is a false detection (a hand's folds).
      // Nor is one far from it: a head does not jump across the picture within a second.
      const auto near_last = [&](const cv::Rect& q) {
        const cv::Point2d a(q.x + q.width / 2.0, q.y + q.height / 2.0);
        const cv::Point2d b(last_face_.x + last_face_.width / 2.0, last_face_.y + last_face_.height / 2.0);
        return q.width * 10 >= last_face_.width * 6 && q.width * 10 <= last_face_.width * 16 &&
               cv::norm(a - b) <= 2.0 * last_face_.width;
      };
      if (detect_in(in.image, roi, face) && (!following || near_last(face)) &&
          skin_share(in, face) >= opt_.face_skin_min) {
        head = order[static_cast<size_t>(k)];
        out.face_detected = true, out.face = face;
      }
    }
  }
  // A detection starts the template the next frame follows.
  if (out.face_detected && !out.face_tracked) {
    if (opt_.face_track_frames > 0) face_templ_.start(in.image, *out.face);
    tracked_frames_ = 0;
  }
  if (out.face_detected && !opt_.full_frame) {
    head = merge_head(regions, *out.face);
    n = static_cast<int>(regions.size());
  }
  // 2. Persistence (§4.6): no face this frame, the head stays on the region nearest the last head.
  //    "Nearest" first means the region holding most of the last face box (a head region's
  //    centre wanders as its outline changes; the face does not), then the nearest centre.
  if (head < 0 && known_[kMocapHead]) {
    int most = -1, most_area = 0;
    if (in.t - face_t_ < 1.0)
      for (int i = 0; i < n; ++i) {
        const int a = (regions[static_cast<size_t>(i)].box & last_face_).area();
        if (a > most_area) most_area = a, most = i;
      }
    if (most >= 0 && most_area * 4 >= last_face_.area()) {
      head = most;
    } else {
      const auto [i, d] = nearest(pos_[kMocapHead], -1);
      if (i >= 0 && d <= opt_.head_jump_px) head = i;
    }
  }
  // The hand rules measure regions against the face: this frame's, or the one followed within
  // a second. The pieces of one arm become one region first.
  cv::Rect face_ref;
  if (out.face_detected)
    face_ref = *out.face;
  else if (known_[kMocapHead] && in.t - face_t_ < 1.0)
    face_ref = last_face_;
  const std::array<cv::Point2d, 2> hand_pred{pred[kMocapLeft], pred[kMocapRight]};
  const std::array<bool, 2> hand_known{known_[kMocapLeft], known_[kMocapRight]};
  head = merge_arm_pieces(regions, head, face_ref, rules_, hand_pred, hand_known);
  n = static_cast<int>(regions.size());
  if (out.face_detected) face_t_ = in.t, last_face_ = *out.face;
  now_ = in.t;
  if (head >= 0) {
    out.region[kMocapHead] = head;
    const cv::Rect& b = regions[static_cast<size_t>(head)].box;
    const cv::Point2d top(b.x + b.width / 2.0, b.y);
    if (out.face_detected) {
      const cv::Point2d fc(out.face->x + out.face->width / 2.0, out.face->y + out.face->height * opt_.face_y);
      face_offset_ = fc - top, have_offset_ = true;
      out.point[kMocapHead] = fc;
    } else {
      out.point[kMocapHead] = have_offset_ ? top + face_offset_ : regions[static_cast<size_t>(head)].centre;
    }
  }
  // 3. The hands: the other regions, only once there is a head to tell them from.
  if (head >= 0 || known_[kMocapHead]) {
    std::array<int, 2> cand{-1, -1};
    int nc = 0;
    hand_candidates(regions, head, face_ref, rules_, hand_pred, hand_known, hand_cand_);
    for (int i : hand_cand_)
      if (nc < 2) cand[static_cast<size_t>(nc++)] = i;
    const cv::Point2d head_px = head >= 0 ? regions[static_cast<size_t>(head)].centre : pred[kMocapHead];
    // By image side: facing the cameras, the person's right hand is on the image's left.
    auto side_of = [&](int i) {
      const bool image_left = regions[static_cast<size_t>(i)].centre.x < head_px.x;
      return (image_left != opt_.mirror) ? kMocapRight : kMocapLeft;
    };
    auto dist = [&](int i, int e) { return cv::norm(regions[static_cast<size_t>(i)].centre - pred[e]); };
    const bool both_known = known_[kMocapLeft] && known_[kMocapRight];
    if (nc == 2) {
      if (both_known) {
        // Identities over time: the assignment of least total distance to the predictions.
        const double keep = dist(cand[0], kMocapLeft) + dist(cand[1], kMocapRight);
        const double swap = dist(cand[0], kMocapRight) + dist(cand[1], kMocapLeft);
        const bool s = swap < keep;
        const int l = s ? cand[1] : cand[0], r = s ? cand[0] : cand[1];
        if (std::min(dist(l, kMocapLeft), dist(r, kMocapRight)) <= opt_.hand_gate_px) {
          out.region[kMocapLeft] = l, out.region[kMocapRight] = r;
        } else {  // both far from where the hands were: start again by side
          const bool first_right =
              regions[static_cast<size_t>(cand[0])].centre.x < regions[static_cast<size_t>(cand[1])].centre.x;
          const bool right0 = first_right != opt_.mirror;
          out.region[kMocapRight] = right0 ? cand[0] : cand[1];
          out.region[kMocapLeft] = right0 ? cand[1] : cand[0];
        }
      } else {
        const bool first_image_left =
            regions[static_cast<size_t>(cand[0])].centre.x < regions[static_cast<size_t>(cand[1])].centre.x;
        const bool right0 = first_image_left != opt_.mirror;
        out.region[kMocapRight] = right0 ? cand[0] : cand[1];
        out.region[kMocapLeft] = right0 ? cand[1] : cand[0];
      }
    } else if (nc == 1) {
      // One hand region (the other hidden or merged with it): the track it is nearest, else by side.
      int e = side_of(cand[0]);
      if (known_[kMocapLeft] || known_[kMocapRight]) {
        const double dl = known_[kMocapLeft] ? dist(cand[0], kMocapLeft) : 1e300;
        const double dr = known_[kMocapRight] ? dist(cand[0], kMocapRight) : 1e300;
        if (std::min(dl, dr) <= opt_.hand_gate_px) e = dl <= dr ? kMocapLeft : kMocapRight;
      }
      out.region[e] = cand[0];
    }
  }
  // Identities against the sides: both hands clearly beyond the head on the wrong sides for a
  // while is a wrong start (a track begun on background), not crossed arms (those stay near
  // the body's middle, or uncross): swap. A short crossing keeps its identities.
  if (head >= 0 && out.region[kMocapLeft] >= 0 && out.region[kMocapRight] >= 0) {
    const cv::Rect& hb = regions[static_cast<size_t>(head)].box;
    const double xl = regions[static_cast<size_t>(out.region[kMocapLeft])].centre.x;
    const double xr = regions[static_cast<size_t>(out.region[kMocapRight])].centre.x;
    // Not mirrored: the person's right hand is on the image's left.
    const bool wrong = opt_.mirror ? xl > hb.x + hb.width && xr < hb.x : xl < hb.x && xr > hb.x + hb.width;
    side_count_ = wrong ? side_count_ + 1 : 0;
    if (side_count_ >= opt_.side_frames) {
      std::swap(out.region[kMocapLeft], out.region[kMocapRight]);
      side_count_ = 0;
    }
  } else {
    side_count_ = 0;
  }
  for (int e : {kMocapLeft, kMocapRight})
    if (out.region[static_cast<size_t>(e)] >= 0)
      out.point[static_cast<size_t>(e)] = regions[static_cast<size_t>(out.region[static_cast<size_t>(e)])].centre;
  // 4. Update the image tracks (position, velocity) of what was labelled.
  for (int e = 0; e < 3; ++e) {
    const int i = out.region[e];
    if (i < 0) {
      if (in.t - seen_t_[e] > 0.5) vel_[e] = {0, 0};
      continue;
    }
    const cv::Point2d p = regions[static_cast<size_t>(i)].centre;
    const double dt = in.t - seen_t_[e];
    if (known_[e] && dt > 1e-6 && dt < 0.5)
      vel_[e] = 0.5 * vel_[e] + 0.5 * (p - pos_[e]) * (1.0 / dt);
    else
      vel_[e] = {0, 0};
    pos_[e] = p, seen_t_[e] = in.t, known_[e] = true;
  }
  out.image = pos_;
  out.known = known_;
}

void protect_face(const LabelStage& labels, const cv::Point2d& shift, std::vector<cv::Rect>& out) {
  out.clear();
  if (const auto f = labels.recent_face(2.0)) {
    const int gx = f->width / 2, gy = f->height / 2;
    out.emplace_back(f->x - gx + cvRound(shift.x), f->y - gy + cvRound(shift.y), f->width + 2 * gx,
                     f->height + 2 * gy + f->height / 2);
  }
}

void guard_hands(const MocapLabels& labels, const std::vector<MocapRegion>& regions,
                 const std::array<MocapEffectorState, 3>& effectors, const MocapSkinOptions& o, HandGuard& state,
                 std::vector<cv::Rect>& left, std::vector<cv::Rect>& right) {
  const MocapEffectorState& head = effectors[kMocapHead];
  for (int h = 0; h < 2; ++h) {
    const size_t e = static_cast<size_t>(kMocapLeft + h), k = static_cast<size_t>(h);
    const int r = labels.region[e];
    if (r < 0 || r >= static_cast<int>(regions.size())) {
      state.still[k] = 0;
      continue;
    }
    const double radius = regions[static_cast<size_t>(r)].radius;
    const cv::Point2d p = labels.point[e];
    // Still: the point moved less than a tenth of the palm's radius (at least a pixel).
    state.still[k] = cv::norm(p - state.last[k]) < std::max(1.0, 0.1 * radius) ? state.still[k] + 1 : 0;
    state.last[k] = p;
    const MocapEffectorState& s = effectors[e];
    if (o.bg_guard_still_frames <= 0 || state.still[k] >= o.bg_guard_still_frames || !s.measured || !head.valid ||
        cv::norm(s.world - head.world) > o.bg_guard_reach_mm)
      continue;
    const double g = o.bg_guard_radii * radius;
    const cv::Rect box(cvRound(p.x - g), cvRound(p.y - g), cvRound(2 * g) + 1, cvRound(2 * g) + 1);
    left.push_back(box);
    // The right view's box: shifted by the hand's disparity (the pair its 3-D point used).
    const cv::Point2d d = s.right - s.left;
    right.push_back(box + cv::Point(cvRound(d.x), cvRound(d.y)));
  }
}

// ----------------------------------------------------------------------------- 3-D

StereoStage::StereoStage(const MocapTrackOptions& o, const StereoRig& rig)
    : StageOf("3d"), opt_(o), rig_(rig), rect_(geometry::rectify(rig, 0)) {
  const track::KalmanOptions ko{.process_noise = o.q, .measurement_noise = o.r, .initial_velocity_var = 1e6};
  for (auto& f : filter_) f = track::ConstantVelocityKalman(ko);
  const track::OneEuroOptions eo{.min_cutoff_hz = o.euro_min_cutoff_hz, .beta = o.euro_beta, .d_cutoff_hz = 1.0};
  for (auto& f : euro_) f = track::OneEuroFilter(eo);
  in_pts_.reserve(8), out_pts_.reserve(8), rect_right_.reserve(8), pairs_.reserve(8);
  // Once: refine() runs per pairing. Radius 0: the skin pixels alone.
  if (o.refine_grow_px > 0)
    grow_ = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * o.refine_grow_px + 1, 2 * o.refine_grow_px + 1));
}

cv::Point2d StereoStage::rectify_point(int view, const cv::Point2d& raw) const {
  const CameraModel& cam = view == 0 ? rig_.left : rig_.right;
  std::vector<cv::Point2d> a{raw}, b;
  cv::undistortPoints(a, b, cv::Mat(cam.K), cv::Mat(cam.dist), cv::Mat(view == 0 ? rect_.R1 : rect_.R2),
                      cv::Mat(view == 0 ? rect_.P1 : rect_.P2));
  return b[0];
}

cv::Point3d StereoStage::triangulate(const cv::Point2d& rect_left, double disparity) const {
  const cv::Point3d X = geometry::triangulate_rectified(rect_.Q, rect_left, disparity);
  const cv::Vec3d v = rect_.R1.t() * cv::Vec3d(X.x, X.y, X.z);  // rectified left frame -> left camera
  return {v[0], v[1], v[2]};
}

bool StereoStage::refine(const StereoInput& in, const cv::Point2d& pl, double d0, int radius, double patch_side,
                         bool skin_only, cv::Point2d& pl_used, double& d, double& score) {
  score = 0;
  const int h = std::clamp(static_cast<int>(patch_side / 4), 7, 20);  // half side of the patch
  const int s = radius;
  const cv::Rect img(0, 0, rect_.size.width, rect_.size.height);
  const cv::Rect lroi(cvRound(pl.x) - h, cvRound(pl.y) - h, 2 * h + 1, 2 * h + 1);
  const cv::Rect rroi(cvRound(pl.x - d0) - h - s, lroi.y, 2 * (h + s) + 1, 2 * h + 1);
  if ((lroi & img) != lroi || (rroi & img) != rroi || in.left_image.empty() || in.right_image.empty()) return false;
  // Only the patch and the strip are rectified: the look-up tables' sub-rectangles.
  cv::remap(in.left_image, patch_, rect_.map1x(lroi), rect_.map1y(lroi), cv::INTER_LINEAR);
  cv::remap(in.right_image, strip_, rect_.map2x(rroi), rect_.map2y(rroi), cv::INTER_LINEAR);
  // A hand's patch holds the backdrop beside it, 1-2 m farther (another disparity, often more
  // texture than skin): only the patch's skin pixels are compared.
  bool masked = false;
  if (skin_only && opt_.refine_skin_only && !in.left_mask.empty()) {
    const int ds = std::max(1, in.mask_scale);
    const double half = (ds - 1) / 2.0;  // a raw pixel's centre in mask pixels: (x - half) / ds
    rect_.map1x(lroi).convertTo(mask_map_x_, CV_32F, 1.0 / ds, -half / ds);
    rect_.map1y(lroi).convertTo(mask_map_y_, CV_32F, 1.0 / ds, -half / ds);
    cv::remap(in.left_mask, patch_mask_, mask_map_x_, mask_map_y_, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    if (!grow_.empty()) cv::dilate(patch_mask_, patch_mask_, grow_);
    const int n = cv::countNonZero(patch_mask_);
    const int all = static_cast<int>(patch_mask_.total());
    masked = n >= all / 4 && n < all;
  }
  if (masked)
    masked_match_.match(strip_, patch_, patch_mask_, score_);  // TM_CCOEFF_NORMED with the mask
  else
    cv::matchTemplate(strip_, patch_, score_, cv::TM_CCOEFF_NORMED);
  double best = 0;
  cv::Point at;
  cv::minMaxLoc(score_, nullptr, &best, nullptr, &at);
  score = best;
  if (best < 0.6 || at.x == 0 || at.x == score_.cols - 1) return false;  // no clear peak inside the window
  const float a = score_.at<float>(0, at.x - 1), b = score_.at<float>(0, at.x), c = score_.at<float>(0, at.x + 1);
  const double den = a - 2 * b + c;
  const double off = std::abs(den) > 1e-9 ? std::clamp(0.5 * (a - c) / den, -0.5, 0.5) : 0.0;
  pl_used = {static_cast<double>(lroi.x + h), pl.y};
  d = (lroi.x + h) - (rroi.x + at.x + off + h);
  return d > 0;
}

void StereoStage::process(const StereoInput& in, std::array<MocapEffectorState, 3>& out) {
  const auto& L = *in.left;
  const auto& R = *in.right;
  // Rectify every region centre once (undistortPoints with R1 P1 / R2 P2).
  in_pts_.clear();
  for (const auto& r : R) in_pts_.emplace_back(static_cast<float>(r.centroid.x), static_cast<float>(r.centroid.y));
  rect_right_.clear();
  if (!in_pts_.empty()) {
    cv::undistortPoints(in_pts_, out_pts_, cv::Mat(rig_.right.K), cv::Mat(rig_.right.dist), cv::Mat(rect_.R2),
                        cv::Mat(rect_.P2));
    for (const auto& p : out_pts_) rect_right_.emplace_back(p.x, p.y);
  }
  for (int e = 0; e < 3; ++e) {
    MocapEffectorState& s = state_[static_cast<size_t>(e)];
    auto& kf = filter_[static_cast<size_t>(e)];
    const double dt = kf.initialised() ? std::max(1e-3, in.t - filter_t_[static_cast<size_t>(e)]) : 0;
    const cv::Point3d pred = kf.initialised() ? kf.position() + cv::Point3d(kf.velocity() * dt) : cv::Point3d();
    s.measured = s.rejected = false;
    const int li = in.labels->region[static_cast<size_t>(e)];
    // Every candidate pairing (Boulic et al., §2.3): each right region on the same rectified row.
    bool have = false, by_face = false;
    cv::Point3d best;
    double best_cost = 1e300, face_d = 0;
    int best_j = -1;
    cv::Point2d pl, pc;
    if (li >= 0) {
      // The pairing is region to region (both views' region centroids: the right view computes
      // no palm point); the point triangulated is the effector's own (the face centre for the
      // head) at the pairing's disparity, refined.
      const cv::Point2d lp = in.labels->point[static_cast<size_t>(e)];
      const cv::Point2d lc = L[static_cast<size_t>(li)].centroid;
      in_pts_.assign({cv::Point2f(static_cast<float>(lc.x), static_cast<float>(lc.y)),
                      cv::Point2f(static_cast<float>(lp.x), static_cast<float>(lp.y))});
      cv::undistortPoints(in_pts_, out_pts_, cv::Mat(rig_.left.K), cv::Mat(rig_.left.dist), cv::Mat(rect_.R1),
                          cv::Mat(rect_.P1));
      pc = {out_pts_[0].x, out_pts_[0].y};
      pl = {out_pts_[1].x, out_pts_[1].y};
    }
    // The head with a face found: its patch searched along the whole row (every disparity of
    // the depth range), independent of the right view's regions — a face is distinctive, and a
    // head region may have merged with a skin-coloured background. Found, the region pairings
    // are not needed.
    if (e == kMocapHead && li >= 0 && in.labels->face_detected && opt_.refine) {
      const double fb = -rect_.P2(0, 3);  // f * baseline (px mm)
      double dmax = fb / std::max(opt_.min_depth_mm, 400.0), dmin = fb / opt_.max_depth_mm;
      // A head measured last frame: only the depths it can reach by now (a body's speed).
      if (kf.initialised() && s.unseen == 0) {
        const double gap = std::max(in.t - filter_t_[static_cast<size_t>(e)], 1.0 / 30);
        const double reach = opt_.max_speed_mm_s * gap + opt_.jump_margin_mm;
        const double z = s.raw.z;
        if (z - reach > 1.0) dmax = std::min(dmax, fb / (z - reach));
        dmin = std::max(dmin, fb / (z + reach));
      }
      cv::Point2d used;
      double dr = 0, ncc = 0;
      const int side = in.labels->face ? in.labels->face->width : 40;
      if (refine(in, pl, (dmin + dmax) / 2, static_cast<int>((dmax - dmin) / 2) + 1, side * 2.0, false, used, dr,
                 ncc)) {
        const cv::Point3d X = triangulate(used, dr);
        if (!kf.initialised() || s.unseen > opt_.lost_frames ||
            cv::norm(X - pred) <= opt_.max_speed_mm_s * dt + opt_.jump_margin_mm) {
          best = X, have = by_face = true, face_d = dr;
        }
      }
    }
    // A piece the depth split cut from a region merged with the backdrop: its right-view
    // partner may still hold untextured backdrop, so their centroids give a wrong disparity.
    // It starts no track; with a prediction (a track begun on a clean region) it is measured.
    const bool unsure_start = li >= 0 && e != kMocapHead && L[static_cast<size_t>(li)].split && !kf.initialised();
    if (li >= 0 && !by_face && !unsure_start) {
      const MocapRegion& lr = L[static_cast<size_t>(li)];
      // A near hand looks different from the two cameras: its region points may sit a few
      // rows apart, so the allowance grows with the region's height.
      const double tol = std::max(opt_.epipolar_px, 0.25 * lr.box.height);
      pairs_.clear();
      for (size_t j = 0; j < rect_right_.size(); ++j) {
        const double dy = std::abs(pc.y - rect_right_[j].y), d = pc.x - rect_right_[j].x;
        if (dy > tol || d <= 0) continue;
        pairs_.push_back({static_cast<int>(j), d, dy, triangulate(pl, d)});
      }
      // With a prediction, only the pairings nearest it are refined (each refinement remaps a
      // patch and a strip of both views).
      if (kf.initialised() && opt_.refine_best > 0 && pairs_.size() > static_cast<size_t>(opt_.refine_best)) {
        std::partial_sort(pairs_.begin(), pairs_.begin() + opt_.refine_best, pairs_.end(),
                          [&](const Pairing& a, const Pairing& b) { return cv::norm(a.X - pred) < cv::norm(b.X - pred); });
        pairs_.resize(static_cast<size_t>(opt_.refine_best));
      }
      for (const Pairing& c : pairs_) {
        const size_t j = static_cast<size_t>(c.j);
        cv::Point3d X = c.X;
        // Refined at the effector's point: the disparity of the best-correlating patch.
        double ncc = 0;
        if (opt_.refine) {
          cv::Point2d used;
          double dr = 0;
          if (refine(in, pl, c.d, opt_.refine_px, std::min(lr.box.width, lr.box.height), e != kMocapHead, used, dr,
                     ncc))
            X = triangulate(used, dr);
        }
        if (X.z < opt_.min_depth_mm || X.z > opt_.max_depth_mm) continue;
        // Nearest the prediction; before the filter starts, the pairing whose patches agree
        // best (then the best row agreement and size match).
        const double area_ratio = std::abs(std::log(std::max(1.0, lr.area) / std::max(1.0, R[j].area)));
        const double cost = kf.initialised() ? cv::norm(X - pred) : -10 * ncc + 0.1 * c.dy + area_ratio;
        if (cost < best_cost) best_cost = cost, best = X, best_j = c.j, have = true;
      }
    }
    // A hand's point is inside it (the palm centre), not on the surface the cameras see (the
    // palm, or the curled fingers in front of it): pushed back along the viewing ray.
    if (have && e != kMocapHead && opt_.hand_depth_mm != 0) {
      const double r = cv::norm(best);
      if (r > 1) best *= (r + opt_.hand_depth_mm) / r;
    }
    // Out of an arm's reach of the head: not the person's hand (the head is done first).
    const MocapEffectorState& head_state = state_[kMocapHead];
    if (have && e != kMocapHead && opt_.hand_reach_mm > 0 && head_state.measured &&
        cv::norm(best - head_state.raw) > opt_.hand_reach_mm) {
      have = false;
      s.rejected = true;
    }
    // The jump is judged against the last accepted measurement over the time since it (not
    // against a prediction, which a wrong velocity can carry away while measurements are missing).
    const double since = in.t - filter_t_[static_cast<size_t>(e)];
    if (have && kf.initialised() && s.unseen <= opt_.lost_frames &&
        cv::norm(best - s.raw) > opt_.max_speed_mm_s * since + opt_.jump_margin_mm) {
      have = false;  // faster than a body moves: a mismatch
      s.rejected = true;
    }
    if (have) {
      s.raw = best;
      s.left = in.labels->point[static_cast<size_t>(e)];
      // The right view's point: the face's, shifted by its disparity, or the paired region's.
      s.right = by_face ? s.left - cv::Point2d(face_d, 0)
                : best_j >= 0 && best_j < static_cast<int>(R.size()) ? R[static_cast<size_t>(best_j)].centre
                                                                      : s.left;
      auto& euro = euro_[static_cast<size_t>(e)];
      // After a gap (missing or rejected frames) the velocity is stale: start again at the point.
      if (!kf.initialised() || s.unseen > 2) {
        kf.reset(best);
        euro.reset(best);
      } else {
        kf.predict(dt);
        kf.correct(best);
        euro.filter(best, in.t - euro_t_[static_cast<size_t>(e)]);
      }
      filter_t_[static_cast<size_t>(e)] = euro_t_[static_cast<size_t>(e)] = in.t;
      s.measured = s.valid = true;
      s.unseen = 0;
      s.world = opt_.filter == MocapFilter::Kalman    ? kf.position()
                : opt_.filter == MocapFilter::OneEuro ? euro.position()
                                                      : best;
    } else if (kf.initialised()) {
      ++s.unseen;
      if (s.unseen <= opt_.lost_frames) {
        // Coasting holds the last estimate (an extrapolated velocity runs away within frames).
      } else {
        s.valid = false;
      }
    }
  }
  out = state_;
}

// ----------------------------------------------------------------------------- skeleton

SkeletonStage::SkeletonStage(const MocapSkeletonOptions& o, int warmup_frames)
    : StageOf("skeleton"), opt_(o), warmup_(warmup_frames) {
  for (auto& s : samples_) s.reserve(static_cast<size_t>(std::max(0, o.calibration_frames)));
}

namespace {
cv::Point3d median_point(std::vector<cv::Point3d> v) {
  auto med = [&](auto get) {
    std::vector<double> a;
    a.reserve(v.size());
    for (const auto& p : v) a.push_back(get(p));
    std::nth_element(a.begin(), a.begin() + static_cast<long>(a.size() / 2), a.end());
    return a[a.size() / 2];
  };
  return {med([](const cv::Point3d& p) { return p.x; }), med([](const cv::Point3d& p) { return p.y; }),
          med([](const cv::Point3d& p) { return p.z; })};
}
}  // namespace

void SkeletonStage::process(const std::array<MocapEffectorState, 3>& in, SkeletonOutput& out) {
  const bool all = in[0].valid && in[1].valid && in[2].valid;
  if (!skeleton_) {
    if (!all || (opt_.calibration_frames > 0 && ++seen_ <= warmup_)) return;
    ik::SkeletonOptions so;
    so.head_cone_deg = opt_.head_cone_deg;
    so.elbow_swivel_deg = opt_.elbow_swivel_deg;
    so.arm_limits.elbow_min_deg = opt_.elbow_min_deg;
    so.arm_limits.elbow_max_deg = opt_.elbow_max_deg;
    if (opt_.calibration_frames > 0) {
      // Frames where at least two of the three were measured (the third coasting briefly).
      if (in[0].measured + in[1].measured + in[2].measured < 2) return;
      for (int e = 0; e < 3; ++e) samples_[static_cast<size_t>(e)].push_back(in[static_cast<size_t>(e)].world);
      if (static_cast<int>(samples_[0].size()) < opt_.calibration_frames) return;
      try {
        skeleton_.emplace(
            ik::calibrate_lengths(median_point(samples_[0]), median_point(samples_[1]), median_point(samples_[2])), so);
        out.calibration = "pose";
      } catch (const InputError& e) {
        skeleton_.emplace(ik::BodyLengths::from_height(opt_.height_mm), so);
        out.calibration = "default";
        out.note = std::string(e.what()) + fmt::format("; using a {:.0f} mm default body", opt_.height_mm);
      }
    } else {
      skeleton_.emplace(ik::BodyLengths::from_height(opt_.height_mm), so);
      out.calibration = "default";
      out.note = "no calibration pose asked for (calibration_frames=0)";
    }
  }
  if (!all) return;  // keep the last pose while an end effector is lost
  skeleton_->solve(in[0].world, in[1].world, in[2].world, pose_);
  out.pose = pose_;
}

}  // namespace handsight::mocap
