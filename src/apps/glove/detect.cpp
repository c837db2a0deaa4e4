// The glove's detect stage: which colour component stands for each glove colour (the glove's
// box at 1/4 resolution, the white-glove ring test, the glove region, optional compactness).
#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "handsight/core/downsample.hpp"
#include "stages.hpp"

namespace handsight {

namespace {

/// The white region (1..regions) whose colour evidence sum_c min(1, evidence[l][c] / full)
/// is largest, 0 when that sum is below min_colors. `evidence` is (regions + 1) x n, row-major.
/// With `larger_wins_ties`, an equal sum goes to the region with more pixels.
int best_evidence_region(const std::vector<double>& evidence, int regions, int n, double full, int min_colors,
                         const GloveMask* larger_wins_ties) {
  int best = 0;
  double best_sum = 0;
  for (int l = 1; l <= regions; ++l) {
    double e = 0;
    for (int c = 0; c < n; ++c) e += std::min(1.0, evidence[static_cast<size_t>(l) * n + c] / full);
    if (e > best_sum ||
        (larger_wins_ties && e == best_sum && best > 0 && larger_wins_ties->area(l) > larger_wins_ties->area(best)))
      best_sum = e, best = l;
  }
  return best_sum >= min_colors ? best : 0;
}

}  // namespace

PatchCluster median_cluster(const std::vector<cv::Point2d>& points, std::vector<double>& scratch) {
  auto upper_median = [&scratch] {
    std::nth_element(scratch.begin(), scratch.begin() + scratch.size() / 2, scratch.end());
    return scratch[scratch.size() / 2];
  };
  PatchCluster out;
  if (points.empty()) return out;
  scratch.clear();
  for (const auto& p : points) scratch.push_back(p.x);
  out.centre.x = upper_median();
  scratch.clear();
  for (const auto& p : points) scratch.push_back(p.y);
  out.centre.y = upper_median();
  scratch.clear();
  for (const auto& p : points) scratch.push_back(cv::norm(p - out.centre));
  out.spread = upper_median();
  return out;
}

namespace glove {

DetectStage::DetectStage(const Palette& palette, const PoseLibrary& library, const GloveTrackerOptions& opt,
                         const FrameScale& scale, const HandProportions& proportions)
    : StageOf("detect"), palette_(palette), opt_(opt), scale_(scale), proportions_(proportions) {
  lut_ = std::make_unique<ColorLut>(palette_, opt_.lut_bits);
  // The 1/4-resolution look (glove region, candidate blocks) is only a hint: a 6-bit table
  // (256 KiB, stays in cache; the block averages are as many distinct colours as pixels) does.
  small_lut_ = std::make_unique<ColorLut>(palette_, 6);
  extractor_ = std::make_unique<ColorBlobExtractor>(*lut_, ColorBlobsConfig{opt_.min_area});
  compact_reach_ = opt_.compact_reach_quantile > 0 ? compact_reach_for(library, opt_.compact_reach_quantile)
                                                   : std::vector<double>(palette_.colors.size(), 2.0);
  library_color_.assign(palette_.colors.size(), opt_.library_colors_only ? 0 : 1);
  for (const auto& e : library.entries)
    for (size_t c = 0; c < e.color_present.size() && c < library_color_.size(); ++c)
      library_color_[c] |= e.color_present[c];
}

void DetectStage::rescale() {
  extractor_->set_config(ColorBlobsConfig{opt_.min_area});
  previous_.clear();  // last frame's blobs are at another scale
}

void DetectStage::process(const DetectInput& in, std::vector<ColorBlob>& blobs) {
  const cv::Mat& bgr = *in.bgr;
  last_frame_ = in.bgr;
  if (opt_.select == GloveSelect::Glove) {
    detect_on_glove(in, blobs);
  } else if (in.background) {
    roi_ = cv::Rect(0, 0, bgr.cols, bgr.rows);
    extractor_->process(bgr, blobs, in.background->mask_full());
  } else {
    roi_ = cv::Rect(0, 0, bgr.cols, bgr.rows);
    extractor_->process(bgr, blobs);
  }
  blobs.resize(palette_.colors.size());
}

void DetectStage::draw_debug(const cv::Mat& frame, cv::Mat& out) const {
  frame.copyTo(out);
  cv::rectangle(out, roi_, {0, 255, 255}, 1);
  for (size_t i = 0; i < components_.size(); ++i) {
    const bool candidate = i < ring_score_.size() && ring_score_[i] >= 0;
    cv::rectangle(out, components_[i].bbox, candidate ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 1);
  }
}

cv::Rect DetectStage::glove_roi(const DetectInput& in) {
  const cv::Rect full(0, 0, in.bgr->cols, in.bgr->rows);
  small_classes_fresh_ = false;
  const int glove = in.cloth ? find_glove_region(*in.cloth, in.background) : 0;
  glove_label_ = glove;
  if (glove == 0) return roi_ = full;
  const int f = in.cloth->config().factor, m = (opt_.roi_margin + f - 1) / f * f;  // keep it on the 1/4 grid
  const cv::Rect b = in.cloth->bbox(glove);
  return roi_ = cv::Rect(b.x - m, b.y - m, b.width + 2 * m, b.height + 2 * m) & full;
}

void DetectStage::detect_on_glove(const DetectInput& in, std::vector<ColorBlob>& out) {
  // Classify and label only around the glove (found at 1/4 resolution), the whole frame when
  // no white region rings enough colours.
  const cv::Mat& bgr = *in.bgr;
  const GloveMask* glove_mask = in.cloth;
  const cv::Rect roi = glove_roi(in);
  // Only pixels near a 1/4-resolution block of a glove colour (not masked as static clutter)
  // are looked up at full resolution: the 1/4 classification, grown by one block, upsampled.
  const int f = glove_mask ? glove_mask->config().factor : 1;
  // The mask is a view into a frame-size buffer, so a box that changes size every frame
  // allocates nothing.
  roi_mask_storage_.create(bgr.size(), CV_8U);
  cv::Mat mask = roi_mask_storage_(roi);
  if (glove_mask && !candidates_.empty() && candidates_.size() == glove_mask->small().size()) {
    // The blocks cover the frame but for a partial block at the right and bottom (a size that
    // is not a multiple of f): those pixels are looked at.
    const cv::Rect covered = roi & cv::Rect(0, 0, candidates_.cols * f, candidates_.rows * f);  // on the grid
    if (covered != roi) mask.setTo(255);
    if (!covered.empty()) {
      cv::Mat dst = mask(covered - roi.tl());  // a view: the upsampling writes into the mask
      nearest_upsample(candidates_(cv::Rect(covered.x / f, covered.y / f, covered.width / f, covered.height / f)), f,
                       dst);
    }
    if (in.background && in.background->mask_small().size() != candidates_.size())
      cv::bitwise_and(mask, in.background->mask_full()(roi), mask);
  } else if (in.background) {
    in.background->mask_full()(roi).copyTo(mask);
  } else {
    mask.setTo(255);
  }
  // White balance: the pixels the labeller classifies and the cloth ring samples are read
  // through the gains' tables; no corrected copy of the box is made.
  const ChannelTables* tables = in.balance && in.balance->active() ? &in.balance->tables() : nullptr;
  extractor_->components(bgr, roi, mask, components_, tables);
  select_glove_components(bgr, tables, glove_mask, in.background, out);
  previous_ = out;
}

bool DetectStage::speckled(size_t ci, const cv::Rect& grown) const {
  const auto& comp = components_[ci];
  int64_t others = 0;
  for (size_t k = 0; k < components_.size(); ++k) {
    const auto& o = components_[k];
    if (k == ci || o.color != comp.color) continue;
    if (grown.contains(
            cv::Point(static_cast<int>(std::lround(o.centroid.x)), static_cast<int>(std::lround(o.centroid.y)))))
      others += o.area;
  }
  return static_cast<double>(others) > opt_.speckle_ratio * static_cast<double>(comp.area);
}

void DetectStage::select_glove_components(const cv::Mat& bgr, const ChannelTables* tables, const GloveMask* glove_mask,
                                          const BackgroundStage* background, std::vector<ColorBlob>& out) {
  const int n = static_cast<int>(palette_.colors.size());
  out.assign(n, ColorBlob{});
  ring_score_.assign(components_.size(), -1.0);

  ring_labels_.assign(components_.size(), RingLabels{});
  const int W = bgr.cols, H = bgr.rows;
  // The background's mask at its own resolution (cf frame pixels a model pixel), when the
  // clutter-ring rule is on and the model has learned.
  const cv::Mat* clutter_mask = nullptr;
  int cf = 1;
  // Read at that resolution with the 1/4-size classes (find_glove_region's): a block average
  // keeps the colour of a solid object and loses that of sensor noise on a dark backdrop.
  if (opt_.clutter_ring > 0 && background && small_classes_fresh_ && !background->mask_small().empty() &&
      background->mask_small().size() == small_classes_.size()) {
    clutter_mask = &background->mask_small();
    cf = std::max(1, W / clutter_mask->cols);
  }
  for (size_t ci = 0; ci < components_.size(); ++ci) {
    const auto& comp = components_[ci];
    if (comp.area < opt_.min_area || comp.color < 0 || comp.color >= n || !library_color_[comp.color]) continue;
    // White-glove ring: sample the border of the bbox grown by 3 px, every 2 px (at 640 px width).
    const int grow = scale_.ring_grow, step = scale_.ring_step;
    const cv::Rect g =
        cv::Rect(comp.bbox.x - grow, comp.bbox.y - grow, comp.bbox.width + 2 * grow, comp.bbox.height + 2 * grow) &
        cv::Rect(0, 0, W, H);
    int samples = 0, white = 0, clutter = 0;
    RingLabels& rl = ring_labels_[ci];
    const uint8_t own = static_cast<uint8_t>(comp.color + 1);
    auto test = [&](int x, int y) {
      ++samples;
      if (clutter_mask) {  // masked static clutter of the component's own colour
        const int sy = std::min(y / cf, clutter_mask->rows - 1), sx = std::min(x / cf, clutter_mask->cols - 1);
        clutter += clutter_mask->at<uint8_t>(sy, sx) == 0 && small_classes_.at<uint8_t>(sy, sx) == own;
      }
      const uint8_t* p = bgr.ptr<uint8_t>(y) + 3 * x;
      uint8_t balanced[3];
      if (tables) {
        for (int c = 0; c < 3; ++c) balanced[c] = (*tables)[c][p[c]];
        p = balanced;
      }
      if (!GloveMask::is_white(p, 110, 0.25)) return;  // bright, saturation < 0.25
      ++white;
      if (!glove_mask) return;
      const int label = glove_mask->label_at(x, y);
      if (label <= 0) return;
      for (auto& [l, count] : rl.hits) {
        if (l == label) return void(++count);
        if (l == 0) return void((l = label, count = 1));
      }
    };
    for (int x = g.x; x < g.x + g.width; x += step) test(x, g.y), test(x, g.y + g.height - 1);
    for (int y = g.y; y < g.y + g.height; y += step) test(g.x, y), test(g.x + g.width - 1, y);
    const double frac = samples ? static_cast<double>(white) / samples : 0.0;
    rl.samples = samples;
    if (opt_.speckle_ratio > 0 && speckled(ci, g)) continue;
    // clutter_ring: a component whose ring runs on into masked clutter of its own colour is a
    // piece of that clutter the model could not mask (the glove hid it while the model learned,
    // so the cells beside the glove were never learned) - unless the component itself lies on
    // learned clutter: then the glove is in front of it (a fingertip patch against a sky of its
    // colour) and the colour around it is the clutter's.
    if (clutter_mask && samples > 0 && clutter > opt_.clutter_ring * samples &&
        !background->learned_clutter_at(
            {static_cast<int>(std::lround(comp.centroid.x)), static_cast<int>(std::lround(comp.centroid.y))}))
      continue;
    ring_score_[ci] = area_weight(comp.area) * (0.02 + frac) * (0.02 + frac);
  }
  int glove_label = 0;
  if (glove_mask && glove_mask->regions() > 0) {
    // The glove is the white region ringing the most distinct palette colours: per region and
    // colour the best ring fraction of a component of that colour, summed over colours.
    const int regions = glove_mask->regions();
    region_evidence_.assign(static_cast<size_t>(regions + 1) * n, 0.0);
    for (size_t ci = 0; ci < components_.size(); ++ci) {
      if (ring_score_[ci] < 0) continue;
      const auto& rl = ring_labels_[ci];
      for (const auto& [l, count] : rl.hits) {
        if (l <= 0) break;
        double& e = region_evidence_[static_cast<size_t>(l) * n + components_[ci].color];
        e = std::max(e, static_cast<double>(count) / std::max(1, rl.samples));
      }
    }
    // A colour counts fully from a ring fraction of 1/4; no convincing glove: do not gate.
    glove_label = best_evidence_region(region_evidence_, regions, n, 0.25, opt_.min_colors, nullptr);
  }
  choose_per_color(
      [&](size_t ci) {
        if (glove_label > 0) {
          bool touches = false;
          for (const auto& [l, count] : ring_labels_[ci].hits) touches = touches || (l == glove_label && count > 0);
          if (!touches) return -1.0;
        }
        return ring_score_[ci];
      },
      best_score_, out);
  if (!opt_.compact) return;
  // The patches of one glove lie within a hand's reach of each other: re-choose each colour
  // with its score damped by the distance to the median of the first choices (Gaussian radius:
  // the colour's reach, compact_reach_for, times their median distance to it, at least 40 px),
  // so a far blob of the same colour loses but the wrist band of a fist — far from the bunched
  // fingertips that dominate the median — does not. Beyond compact_max_distance radii a
  // component is not a candidate at all: the only blob of a colour is not the glove's patch
  // just because nothing else has that colour.
  // Every component competes here, also those the glove region gated out above: the gate gives
  // a robust centre, but a fingertip patch whose white ring fell into another white region (the
  // cloth split by shading or a pale backdrop) is still a patch (docs/experiments/glove.md).
  cluster_points_.clear();
  for (const auto& b : out)
    if (b.area > 0) cluster_points_.push_back(b.centroid);
  if (cluster_points_.size() < 3) return;
  double hand_limit = 0;  // compact_hand_limit in px (0 = none)
  if (opt_.compact_support > 0 && proportions_.reach > 0) {
    // The hand's size from the blobs' areas (each colour's area per hand scale², the median of
    // their estimates), and the first choice with the most others within compact_support
    // reaches of it (ties: the larger summed ring score): the centre is taken over those.
    cluster_scratch_.clear();
    for (int c = 0; c < n; ++c)
      if (out[c].area > 0 && proportions_.area_per_scale2[c] > 0)
        cluster_scratch_.push_back(std::sqrt(out[c].area / proportions_.area_per_scale2[c]));
    if (cluster_scratch_.size() >= 3) {
      std::nth_element(cluster_scratch_.begin(), cluster_scratch_.begin() + cluster_scratch_.size() / 2,
                       cluster_scratch_.end());
      const double radius = opt_.compact_support * proportions_.reach * cluster_scratch_[cluster_scratch_.size() / 2];
      hand_limit = opt_.compact_hand_limit * radius;
      auto near = [&](int i, int j) {
        return out[j].area > 0 && cv::norm(out[j].centroid - out[i].centroid) <= radius;
      };
      int best = -1, best_count = 0;
      double best_weight = -1;
      for (int i = 0; i < n; ++i) {
        if (out[i].area <= 0) continue;
        int count = 0;
        double weight = 0;
        for (int j = 0; j < n; ++j)
          if (near(i, j)) ++count, weight += best_score_[j];
        if (count > best_count || (count == best_count && weight > best_weight))
          best = i, best_count = count, best_weight = weight;
      }
      if (best_count >= 3) {
        cluster_points_.clear();
        for (int j = 0; j < n; ++j)
          if (near(best, j)) cluster_points_.push_back(out[j].centroid);
      } else {
        hand_limit = 0;
      }
    }
  }
  // Named copies, not a structured binding: lambdas may not capture those before clang 16.
  const PatchCluster cluster = median_cluster(cluster_points_, cluster_scratch_);
  const cv::Point2d centre = cluster.centre;
  const double spread = cluster.spread;
  // Temporal prior: the hand moves a few pixels a frame, so a component near last frame's blob
  // of its colour gets its score multiplied by up to 1 + track_weight (Gaussian in the distance,
  // track_radius px) — a choice that was right stays right when clutter of the colour comes
  // near (docs/experiments/glove.md).
  const double tw = opt_.track_weight, tr = opt_.track_radius, dmax = opt_.compact_max_distance;
  choose_per_color(
      [&](size_t i) {
        const auto& comp = components_[i];
        if (ring_score_[i] < 0) return -1.0;
        const double d =
            cv::norm(comp.centroid - centre) / std::max(scale_.compact_floor, compact_reach_[comp.color] * spread);
        if (dmax > 0 && d > dmax) return -1.0;
        if (hand_limit > 0 && cv::norm(comp.centroid - centre) > hand_limit) return -1.0;
        double score = ring_score_[i] * std::exp(-d * d);
        if (tw > 0 && static_cast<size_t>(comp.color) < previous_.size() && previous_[comp.color].area > 0) {
          const double dp = cv::norm(comp.centroid - previous_[comp.color].centroid) / tr;
          score *= 1.0 + tw * std::exp(-dp * dp);
        }
        return score;
      },
      best_score_, out);
  // A colour none of whose components is in reach is missing: choose_per_color keeps the first
  // choice when nothing scores, and that first choice (gated only by the white region, which a
  // pale backdrop joins) is then a blob of clutter hundreds of pixels from the glove.
  for (int c = 0; c < n; ++c)
    if (best_score_[c] < 0) out[c] = ColorBlob{};
}

}  // namespace glove

HandProportions hand_proportions(const PoseLibrary& library) {
  const size_t n = library.color_names.size();
  HandProportions out;
  std::vector<std::vector<double>> per(n);
  for (const auto& e : library.entries) {
    if (!(e.scale > 0)) continue;
    for (size_t c = 0; c < n && c < e.centroids.size() && c < e.color_present.size(); ++c) {
      if (!e.color_present[c]) continue;
      out.reach = std::max(out.reach, cv::norm(e.centroids[c] - e.center) / e.scale);
      if (c < e.areas.size() && e.areas[c] > 0) per[c].push_back(e.areas[c] / (e.scale * e.scale));
    }
  }
  out.area_per_scale2.assign(n, 0.0);
  for (size_t c = 0; c < n; ++c) {
    auto& v = per[c];
    if (v.empty()) continue;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    out.area_per_scale2[c] = v[v.size() / 2];
  }
  return out;
}

std::vector<double> compact_reach_for(const PoseLibrary& library, double quantile) {
  const size_t n = library.color_names.size();
  std::vector<std::vector<double>> ratios(n);
  std::vector<cv::Point2d> points;
  std::vector<double> scratch;
  for (const auto& e : library.entries) {
    points.clear();
    for (size_t c = 0; c < n && c < e.centroids.size(); ++c)
      if (e.color_present[c]) points.push_back(e.centroids[c]);
    if (points.size() < 3) continue;
    const auto [centre, spread] = median_cluster(points, scratch);
    if (spread <= 1e-9) continue;
    for (size_t c = 0; c < n && c < e.centroids.size(); ++c)
      if (e.color_present[c]) ratios[c].push_back(cv::norm(e.centroids[c] - centre) / spread);
  }
  std::vector<double> reach(n, 2.0);
  for (size_t c = 0; c < n; ++c) {
    auto& v = ratios[c];
    if (v.size() < 20) continue;
    const size_t k = std::min(v.size() - 1, static_cast<size_t>(quantile * static_cast<double>(v.size())));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    reach[c] = std::max(2.0, v[k]);
  }
  return reach;
}

namespace glove {

int DetectStage::find_glove_region(const GloveMask& cloth, const BackgroundStage* background) {
  // The glove is the white region with the most distinct palette colours beside it (within 2
  // low-resolution pixels = 8 px), each colour counted once it has >= 3 such pixels (about the
  // seed's 50 px at full resolution); ties go to the larger region.
  const int regions = cloth.regions();
  if (regions == 0) {
    candidates_.release();  // no glove: the full-resolution scan is not restricted
    return 0;
  }
  const int n = static_cast<int>(palette_.colors.size());
  small_lut_->classify_image(cloth.small(), small_classes_);
  small_classes_fresh_ = true;
  const cv::Mat* back = background ? &background->mask_small() : nullptr;
  if (back && back->size() != small_classes_.size()) back = nullptr;
  const cv::Mat& labels = cloth.labels();
  region_evidence_.assign(static_cast<size_t>(regions + 1) * n, 0.0);
  const int W = labels.cols, H = labels.rows, R = 2;
  candidates_.create(small_classes_.size(), CV_8U);
  for (int y = 0; y < H; ++y) {
    const uint8_t* cls = small_classes_.ptr<uint8_t>(y);
    const uint8_t* open = back ? back->ptr<uint8_t>(y) : nullptr;
    uint8_t* cand = candidates_.ptr<uint8_t>(y);
    for (int x = 0; x < W; ++x) {
      cand[x] = cls[x] != 0 && library_color_[cls[x] - 1] && (!open || open[x]) ? 255 : 0;
      if (!cand[x]) continue;
      int seen[4] = {0, 0, 0, 0}, k = 0;
      for (int yy = std::max(0, y - R); yy <= std::min(H - 1, y + R); ++yy) {
        const int* l = labels.ptr<int>(yy);
        for (int xx = std::max(0, x - R); xx <= std::min(W - 1, x + R); ++xx) {
          const int label = l[xx];
          if (label <= 0 || k == 4 || std::find(seen, seen + k, label) != seen + k) continue;
          seen[k++] = label;
        }
      }
      for (int i = 0; i < k; ++i) region_evidence_[static_cast<size_t>(seen[i]) * n + cls[x] - 1] += 1.0;
    }
  }
  cv::dilate(candidates_, candidates_, cv::Mat());  // one block around each (3x3)
  return best_evidence_region(region_evidence_, regions, n, 3.0, opt_.min_colors, &cloth);
}

}  // namespace glove
}  // namespace handsight
