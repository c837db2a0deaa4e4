// The gestures pipeline (seed 004): segment, Sobel edges, LCFC clusters, 19x9 joints, profiles,
// shape descriptor and classification. Each step is a timed Stage (bench and the studio see it).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/core/error.hpp"

namespace handsight {

namespace {
class TimedStage final : public Stage {
 public:
  using Stage::Stage;
  Timed time() { return Timed(*this); }
};
constexpr int kShapeSide = 32;
}  // namespace

bool is_finger_joint(const std::string& t) {
  return t == "thumb" || t == "index" || t == "middle" || t == "ring" || t == "little";
}

grammar::PoseObservation observation_of(const GestureFrame& f) {
  grammar::PoseObservation o;
  o.hand = f.segment.found;
  o.pose = f.label;
  for (const auto& j : f.joints) {
    if (j.type.empty()) continue;
    o.joints.push_back({j.type, j.location, j.score});
    if (is_finger_joint(j.type)) ++o.fingers;
  }
  return o;
}

struct GestureRecogniser::Impl {
  GestureOptions opt;
  HandSegmenter segmenter;
  TimedStage s_segment{"segment"}, s_edges{"edges"}, s_lcfc{"lcfc"}, s_joints{"joints"}, s_classify{"classify"};
  GestureFrame f;
  cv::Mat grey, sobel, relief, square, small, small_mask, mask_sq;
  lcfc::Clusterer clusterer;
  std::vector<cv::Vec3d> inputs;
  cv::HOGDescriptor hog{cv::Size(kShapeSide, kShapeSide), cv::Size(16, 16), cv::Size(8, 8), cv::Size(8, 8), 9};
  std::vector<float> hogv;
  double scale = 1;  // px per LCFC unit

  explicit Impl(GestureOptions o) : opt(std::move(o)), segmenter(opt.segment) {}

  // The grey of the segmented hand in its box (+1 px), 0 outside the hand (seed Fig. 17's
  // input; GrayTransf = 0.30 R + 0.59 G + 0.11 B). Without colour: the depth relief.
  void make_grey(const cv::Mat& depth, const cv::Mat& color, const cv::Rect& r) {
    const HandSegment& s = f.segment;
    grey.create(r.size(), CV_8U);
    relief.create(r.size(), CV_8U);
    const bool use_color = !color.empty() && color.size() == s.mask.size();
    const bool use_depth = !depth.empty() && depth.size() == s.mask.size() && !s.from_color;
    for (int y = 0; y < r.height; ++y) {
      const uchar* m = s.mask.ptr<uchar>(y + r.y) + r.x;
      uchar* g = grey.ptr<uchar>(y);
      uchar* rl = relief.ptr<uchar>(y);
      const cv::Vec3b* c = use_color ? color.ptr<cv::Vec3b>(y + r.y) + r.x : nullptr;
      const uint16_t* d = use_depth ? depth.ptr<uint16_t>(y + r.y) + r.x : nullptr;
      for (int x = 0; x < r.width; ++x) {
        if (!m[x]) {
          g[x] = rl[x] = 0;
          continue;
        }
        int dv = 0;
        if (d) dv = std::clamp(255 - (d[x] - s.d_min) * 255 / std::max(1, 2 * s.d_thr), 40, 255);
        const int gv = c ? (c[x][2] * 77 + c[x][1] * 151 + c[x][0] * 28) >> 8 : dv;
        g[x] = static_cast<uchar>(std::max(gv, 1));
        rl[x] = static_cast<uchar>(d ? dv : std::max(gv, 1));
      }
    }
  }

  void edges_and_clusters(bool color_grey) {
    const cv::Rect& r = f.segment.box;
    // Sobel, seed Fig. 16-17: |G| = |Gx| + |Gy|, clamped to 255; edge nodes have |G| >= edge_min.
    inputs.clear();
    {
      auto t = s_edges.time();
      scale = std::max(r.width, r.height);
      for (int y = 1; y + 1 < grey.rows; ++y) {
        const uchar* a = grey.ptr<uchar>(y - 1);
        const uchar* b = grey.ptr<uchar>(y);
        const uchar* c = grey.ptr<uchar>(y + 1);
        for (int x = 1; x + 1 < grey.cols; ++x) {
          const int gx = -a[x - 1] + a[x + 1] - 2 * b[x - 1] + 2 * b[x + 1] - c[x - 1] + c[x + 1];
          const int gy = a[x - 1] + 2 * a[x] + a[x + 1] - c[x - 1] - 2 * c[x] - c[x + 1];
          const int g = std::min(255, std::abs(gx) + std::abs(gy));
          if (g >= opt.edge_min) inputs.emplace_back(x / scale, y / scale, g / 255.0);
        }
      }
      f.edge_pixels = static_cast<int>(inputs.size());
    }
    {
      auto t = s_lcfc.time();
      clusterer.set_options(color_grey ? opt.lcfc_color : opt.lcfc_depth);
      clusterer.reset();
      for (const auto& x : inputs) clusterer.add(x);
      f.clusters.clear();
      for (const auto& c : clusterer.clusters())
        f.clusters.push_back(
            {{c.center[0] * scale + r.x, c.center[1] * scale + r.y}, c.center[2], c.count, c.radius * scale});
      std::sort(f.clusters.begin(), f.clusters.end(),
                [](const GestureCluster& a, const GestureCluster& b) { return a.center.x < b.center.x; });
    }
  }

  void joints() {
    auto t = s_joints.time();
    f.joints.clear();
    // Seed §3.4: a 19x9 mask at each cluster centre; > 4 overlapping clusters (V >= 0.1) make a
    // joint candidate. Candidates are taken by overlap count; a centre inside an accepted
    // candidate's mask is the same place.
    struct Cand {
      int n;
      size_t i;
    };
    std::vector<Cand> cands;
    const double hw = opt.mask_w / 2.0, hh = opt.mask_h / 2.0;
    const auto& cl = f.clusters;
    for (size_t i = 0; i < cl.size(); ++i) {
      if (cl[i].v < opt.min_v) continue;
      int n = 0;
      for (const auto& c : cl)
        if (c.v >= opt.min_v && std::abs(c.center.x - cl[i].center.x) <= hw &&
            std::abs(c.center.y - cl[i].center.y) <= hh)
          ++n;
      if (n >= opt.min_overlap) cands.push_back({n, i});
    }
    std::stable_sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.n > b.n; });
    const cv::Rect2d box(f.segment.box);
    for (const auto& c : cands) {
      if (static_cast<int>(f.joints.size()) >= opt.max_joints) break;
      const cv::Point2d p0 = cl[c.i].center;
      bool dup = false;
      for (const auto& j : f.joints)
        if (std::abs(j.image.x - p0.x) <= hw && std::abs(j.image.y - p0.y) <= hh) dup = true;
      if (dup) continue;
      HandJoint j;
      cv::Point2d sum(0, 0);
      int n = 0;
      for (const auto& m : cl)  // already ordered by x (seed §5.1.3)
        if (m.v >= opt.min_v && std::abs(m.center.x - p0.x) <= hw && std::abs(m.center.y - p0.y) <= hh) {
          j.features.push_back({m.count / opt.profile.amplitude_norm, m.v});
          sum += m.center;
          ++n;
        }
      j.image = sum * (1.0 / n);
      j.location = grammar::location_bit(j.image, box);
      profiles::synthesize(j.features, opt.profile, j.wave);
      f.joints.push_back(std::move(j));
    }
  }

  // The default classifier's input: the hand's relief (depth) or grey (colour) in a square
  // around its box, 32x32; HOG (4 cells of 8 px per block, 9 bins) + an 8x8 occupancy grid.
  void shape() {
    const cv::Rect& b = f.segment.box;
    const int side = std::max(b.width, b.height);
    square.create(side, side, CV_8U);
    square.setTo(0);
    mask_sq.create(side, side, CV_8U);
    mask_sq.setTo(0);
    const int ox = (side - b.width) / 2, oy = (side - b.height) / 2;
    relief(cv::Rect(1, 1, b.width, b.height)).copyTo(square(cv::Rect(ox, oy, b.width, b.height)));
    f.segment.mask(b).copyTo(mask_sq(cv::Rect(ox, oy, b.width, b.height)));
    cv::resize(square, small, cv::Size(kShapeSide, kShapeSide), 0, 0, cv::INTER_AREA);
    cv::resize(mask_sq, small_mask, cv::Size(8, 8), 0, 0, cv::INTER_AREA);
    hog.compute(small, hogv);
    f.shape.assign(hogv.begin(), hogv.end());
    double n2 = 0;
    for (float v : f.shape) n2 += double(v) * v;
    const float inv = n2 > 0 ? static_cast<float>(1.0 / std::sqrt(n2)) : 0.f;
    for (float& v : f.shape) v *= inv;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) f.shape.push_back(small_mask.at<uchar>(y, x) / 255.f * 0.35f);
  }
};

GestureRecogniser::GestureRecogniser(GestureOptions o) : impl_(std::make_unique<Impl>(std::move(o))) {}
GestureRecogniser::~GestureRecogniser() = default;
GestureRecogniser::GestureRecogniser(GestureRecogniser&&) noexcept = default;
GestureRecogniser& GestureRecogniser::operator=(GestureRecogniser&&) noexcept = default;
const GestureFrame& GestureRecogniser::last() const { return impl_->f; }
const GestureOptions& GestureRecogniser::options() const { return impl_->opt; }
std::vector<const Stage*> GestureRecogniser::stages() const {
  return {&impl_->s_segment, &impl_->s_edges, &impl_->s_lcfc, &impl_->s_joints, &impl_->s_classify};
}

const GestureFrame& GestureRecogniser::process(const cv::Mat& depth, const cv::Mat& color, const GestureModel* model) {
  Impl& m = *impl_;
  GestureFrame& f = m.f;
  if (!depth.empty() && depth.type() != CV_16UC1)
    throw InputError("gestures: depth images must be 16-bit single-channel (mm)");
  if (!color.empty() && color.type() != CV_8UC3) throw InputError("gestures: colour images must be 8-bit BGR");
  if (!depth.empty() && !color.empty() && depth.size() != color.size())
    throw InputError("gestures: the colour image is not registered to the depth map (sizes differ)");
  f.label.clear();
  f.score = 0;
  f.edge_pixels = 0;
  f.clusters.clear();
  f.joints.clear();
  f.shape.clear();
  {
    auto t = m.s_segment.time();
    m.segmenter.segment(depth, color, f.segment);
  }
  if (!f.segment.found) return f;
  const cv::Rect r =
      (f.segment.box + cv::Size(2, 2) - cv::Point(1, 1)) & cv::Rect(0, 0, f.segment.mask.cols, f.segment.mask.rows);
  // make_grey works in the box grown by one pixel; pad if the box touches the border.
  cv::Rect g = f.segment.box + cv::Size(2, 2) - cv::Point(1, 1);
  const cv::Rect full(0, 0, f.segment.mask.cols, f.segment.mask.rows);
  if (g != (g & full)) {
    // Rare: the hand touches the border; shrink the box by one pixel on that side.
    f.segment.box &= cv::Rect(1, 1, full.width - 2, full.height - 2);
    if (f.segment.box.width < 4 || f.segment.box.height < 4) {
      f.segment.found = false;
      return f;
    }
    g = f.segment.box + cv::Size(2, 2) - cv::Point(1, 1);
  }
  (void)r;
  m.make_grey(depth, color, g);
  const bool color_grey = !color.empty();
  // Work in box coordinates (edges_and_clusters adds box.tl()): grey covers g = box - 1.
  const cv::Rect box = f.segment.box;
  f.segment.box = g;
  m.edges_and_clusters(color_grey);
  f.segment.box = box;
  m.joints();
  {
    auto t = m.s_classify.time();
    m.shape();
    if (model) {
      if (m.opt.model == GestureModelKind::Seed) {
        f.label = model->classify_seed(f.joints, &f.score);
      } else {
        f.label = model->classify_shape(f.shape, m.opt.knn, &f.score);
        model->label_joints(f.joints);
      }
    }
  }
  return f;
}

void GestureRecogniser::draw(const cv::Mat& depth, const cv::Mat& color, cv::Mat& out) const {
  const GestureFrame& f = impl_->f;
  if (!color.empty()) {
    color.copyTo(out);
  } else if (!depth.empty()) {
    cv::Mat d8;
    depth.convertTo(d8, CV_8U, 255.0 / 4000.0);
    cv::cvtColor(255 - d8, out, cv::COLOR_GRAY2BGR);
  } else {
    out.release();
    return;
  }
  if (f.segment.found) {
    cv::Mat tint(out.size(), CV_8UC3, cv::Scalar(60, 200, 60));
    cv::Mat blend;
    cv::addWeighted(out, 0.6, tint, 0.4, 0, blend);
    blend.copyTo(out, f.segment.mask);
    cv::rectangle(out, f.segment.box, {0, 255, 255}, 1);
    // The 4x4 grid over the hand box (the joints' locations).
    for (int k = 1; k < 4; ++k) {
      const int x = f.segment.box.x + f.segment.box.width * k / 4, y = f.segment.box.y + f.segment.box.height * k / 4;
      cv::line(out, {x, f.segment.box.y}, {x, f.segment.box.br().y}, {0, 160, 160}, 1);
      cv::line(out, {f.segment.box.x, y}, {f.segment.box.br().x, y}, {0, 160, 160}, 1);
    }
    for (const auto& c : f.clusters) {
      const int v = static_cast<int>(c.v * 255);
      cv::circle(out, c.center, std::max(1, cvRound(c.radius_px)), cv::Scalar(255 - v, 80, v), 1, cv::LINE_AA);
    }
    for (const auto& j : f.joints) cv::drawMarker(out, j.image, {0, 0, 255}, cv::MARKER_CROSS, 8, 1);
    // A magnified inset of the hand: LCFC clusters (circles, blue = dark ... red = bright
    // edges), the joints' 19x9 masks (red) and their types, the 4x4 grid.
    const cv::Mat base = out.clone();
    const cv::Rect full(0, 0, out.cols, out.rows);
    const cv::Rect hb = f.segment.box;
    const int pad = std::max(hb.width, hb.height) / 8 + 2;
    const cv::Rect crop = cv::Rect(hb.x - pad, hb.y - pad, hb.width + 2 * pad, hb.height + 2 * pad) & full;
    const double k = std::min(6.0, std::min(0.45 * out.rows, 0.45 * out.cols) / std::max(crop.width, crop.height));
    if (k > 1.2 && !crop.empty()) {
      cv::Mat inset;
      cv::Mat src = color.empty() ? base(crop) : color(crop);
      cv::resize(src, inset, cv::Size(), k, k, cv::INTER_LINEAR);
      auto T = [&](const cv::Point2d& p) { return cv::Point2d((p.x - crop.x) * k, (p.y - crop.y) * k); };
      for (int q = 1; q < 4; ++q) {
        const double x = hb.x + hb.width * q / 4.0, y = hb.y + hb.height * q / 4.0;
        cv::line(inset, T({x, double(hb.y)}), T({x, double(hb.br().y)}), {0, 160, 160}, 1);
        cv::line(inset, T({double(hb.x), y}), T({double(hb.br().x), y}), {0, 160, 160}, 1);
      }
      cv::rectangle(inset, T(hb.tl()), T(hb.br()), {0, 255, 255}, 1);
      for (const auto& c : f.clusters) {
        const int v = static_cast<int>(c.v * 255);
        cv::circle(inset, T(c.center), std::max(2, cvRound(c.radius_px * k)), cv::Scalar(255 - v, 60, v), 1,
                   cv::LINE_AA);
      }
      for (const auto& j : f.joints) {
        const cv::Point2d h(impl_->opt.mask_w / 2.0, impl_->opt.mask_h / 2.0);
        cv::rectangle(inset, T(j.image - h), T(j.image + h), {0, 0, 255}, 2);
        cv::drawMarker(inset, T(j.image), {0, 0, 255}, cv::MARKER_CROSS, 12, 2);
        if (!j.type.empty())
          cv::putText(inset, j.type, T(j.image) + cv::Point2d(8, -6), cv::FONT_HERSHEY_SIMPLEX, 0.45, {255, 255, 255},
                      1, cv::LINE_AA);
      }
      const cv::Rect at(out.cols - inset.cols - 6, 30, inset.cols, inset.rows);
      if ((at & full) == at) {
        inset.copyTo(out(at));
        cv::rectangle(out, at, {255, 255, 255}, 1);
      }
    }
    const std::string text =
        fmt::format("{} {:.2f}  D_min {} D_thr {}  clusters {} joints {}", f.label.empty() ? "?" : f.label, f.score,
                    f.segment.d_min, f.segment.d_thr, f.clusters.size(), f.joints.size());
    cv::putText(out, text, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 3, cv::LINE_AA);
    cv::putText(out, text, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {255, 255, 255}, 1, cv::LINE_AA);
  }
}

}  // namespace handsight
