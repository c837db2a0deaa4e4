// The glove tracker: the composition of the glove's stages (stages.hpp), and how it is built
// from a palette, a pose library and options.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "handsight/core/downsample.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "stages.hpp"

namespace fs = std::filesystem;

namespace handsight {

using namespace glove;

std::string glove_resolve_path(const std::string& path) { return resolve_data_path(path); }

Palette load_glove_palette(const std::string& path) { return Palette::load(glove_resolve_path(path)); }

struct GloveTracker::Impl {
  Palette palette;
  PoseLibrary library;
  GloveTrackerOptions opt;  ///< as configured (tuned at 640 px width)
  GloveTrackerOptions eff;  ///< at the current frame size: what the stages read
  FrameScale scale;
  cv::Size frame_size;
  // The stages, in processing order; the optional ones are null when off.
  std::unique_ptr<BalanceStage> balance;
  std::unique_ptr<ClothStage> cloth;
  GloveMask cloth_mask;
  std::unique_ptr<DetectStage> detect;
  std::unique_ptr<BackgroundStage> background;
  GloveMatcher matcher;
  MatchStage match;
  RefineStage refine;
  HoldStage hold;

  /// The gains the colour tests read their pixels through (null when white_balance is off).
  const WhiteBalance* white_balance() const { return balance ? &balance->balance() : nullptr; }

  Impl(Palette p, PoseLibrary l, GloveTrackerOptions o)
      : palette(std::move(p)),
        library(std::move(l)),
        opt(o),
        eff(o),
        cloth_mask(GloveMaskConfig{4, opt.mask_min_value, opt.mask_max_saturation}),
        matcher((check(), library), eff),
        match(matcher, eff),
        refine(matcher, library, eff, scale),
        hold(library, eff) {
    detect = std::make_unique<DetectStage>(palette, library, eff, scale, matcher.proportions());
    const bool with_cloth = opt.glove_mask && opt.select != GloveSelect::Largest;
    if (with_cloth && opt.white_balance) balance = std::make_unique<BalanceStage>(eff, scale);
    if (with_cloth) cloth = std::make_unique<ClothStage>(white_balance());
    if (opt.background_frames > 0) background = std::make_unique<BackgroundStage>(detect->lut(), eff, scale);
  }

  /// A frame of a new size: every pixel length and area of the rules follows the frame width
  /// (FrameScale), the 1/4-resolution look keeps about 160 px of width (factor round(W / 160)),
  /// and the background model starts learning again.
  void rescale(cv::Size size) {
    frame_size = size;
    matcher.set_frame_size(size);
    const double s = size.width / 640.0;
    scale.s = s;
    scale.ring_grow = std::max(1, static_cast<int>(std::lround(3 * s)));
    scale.ring_step = std::max(1, static_cast<int>(std::lround(2 * s)));
    scale.compact_floor = 40.0 * s;
    scale.layout_floor = 4.0 * s;
    eff = opt;
    // A blob loses a rim of about constant width (the optics' blur) around its patch: min_area
    // blob px stand for the seed's kSeedMinArea patch px at 640 px width, i.e. a rim of
    // sqrt(50) - sqrt(35) = 1.2 px; at scale s the same patch has sqrt(50) s px of side and keeps
    // (sqrt(50) s - rim)^2 px (s^2 alone drops small patches at 320x240).
    const double side = std::sqrt(static_cast<double>(kSeedMinArea)) * s;
    const double rim = std::sqrt(static_cast<double>(kSeedMinArea)) - std::sqrt(static_cast<double>(opt.min_area));
    eff.min_area = std::max(4, static_cast<int>(std::lround(side > rim ? (side - rim) * (side - rim) : 0.0)));
    eff.roi_margin = static_cast<int>(std::lround(opt.roi_margin * s));
    eff.track_radius = opt.track_radius * s;
    const int factor = std::clamp(static_cast<int>(std::lround(size.width / 160.0)), 1, 16);
    eff.background_scale = std::clamp(static_cast<int>(std::lround(opt.background_scale * s)), 1, 16);
    cloth_mask = GloveMask(GloveMaskConfig{factor, opt.mask_min_value, opt.mask_max_saturation});
    detect->rescale();
    if (background) background = std::make_unique<BackgroundStage>(detect->lut(), eff, scale);
  }

  /// Where the glove may be on the next frame (the background model learns no late clutter
  /// there): the reported blobs' box grown by half its larger side and 16 px at 640 width, for
  /// the hand moving between frames and its patches the frame did not show. Kept while the
  /// glove is unseen for up to background_late_frames frames, so a glove lost for a moment is
  /// not learned as backdrop.
  cv::Rect keep_out;
  int keep_out_age = 0;
  void remember_glove(const GloveResult& r) {
    cv::Rect box;
    if (r.visible)
      for (const auto& b : r.blobs)
        if (b.area > 0) box = box.empty() ? b.bbox : (box | b.bbox);
    if (box.empty()) {
      if (++keep_out_age > opt.background_late_frames) keep_out = {};
      return;
    }
    const int g = std::max(box.width, box.height) / 2 + static_cast<int>(std::lround(16 * scale.s));
    keep_out = cv::Rect(box.x - g, box.y - g, box.width + 2 * g, box.height + 2 * g) &
               cv::Rect(0, 0, frame_size.width, frame_size.height);
    keep_out_age = 0;
  }

  /// The palette and library must describe the same glove.
  void check() {
    palette.validate("glove palette");
    std::vector<std::string> names;
    for (const auto& c : palette.colors) names.push_back(c.name);
    if (library.color_names != names) {
      std::string a, b;
      for (const auto& n : names) a += (a.empty() ? "" : ",") + n;
      for (const auto& n : library.color_names) b += (b.empty() ? "" : ",") + n;
      throw InputError("glove: the library's colours (" + b + ") are not the palette's (" + a +
                       "); rebuild the library with this palette");
    }
    if (library.entries.empty()) throw InputError("glove: the pose library has no entries");
  }
};

GloveTracker::GloveTracker(Palette palette, PoseLibrary library, GloveTrackerOptions opt)
    : impl_(std::make_unique<Impl>(std::move(palette), std::move(library), opt)) {}
const GloveTrackerOptions& GloveTracker::effective_options() const { return impl_->eff; }
GloveTracker::~GloveTracker() = default;
GloveTracker::GloveTracker(GloveTracker&&) noexcept = default;
GloveTracker& GloveTracker::operator=(GloveTracker&&) noexcept = default;

const Palette& GloveTracker::palette() const { return impl_->palette; }
const PoseLibrary& GloveTracker::library() const { return impl_->library; }
const GloveTrackerOptions& GloveTracker::options() const { return impl_->opt; }
void GloveTracker::set_live_options(const GloveTrackerOptions& o) {
  // Read by the stages every frame and not scaled with the frame size: the configured and the
  // effective options take them alike.
  for (GloveTrackerOptions* t : {&impl_->opt, &impl_->eff}) {
    t->min_colors = o.min_colors;
    t->hold_frames = o.hold_frames;
    t->hold_margin = o.hold_margin;
  }
}
cv::Rect GloveTracker::searched_box() const { return impl_->detect->searched_box(); }
int64_t GloveTracker::layout_rematches() const { return impl_->refine.rematches(); }
int64_t GloveTracker::layout_refinements() const { return impl_->refine.refinements(); }

std::vector<const Stage*> GloveTracker::stages() const {
  std::vector<const Stage*> s;
  if (impl_->cloth) s.push_back(impl_->cloth.get());
  if (impl_->background) s.push_back(impl_->background.get());
  s.push_back(impl_->detect.get());
  s.push_back(&impl_->match);
  s.push_back(&impl_->refine);
  s.push_back(&impl_->hold);
  if (impl_->balance) s.push_back(impl_->balance.get());
  return s;
}

void GloveTracker::observations(const std::vector<ColorBlob>& blobs, std::vector<ColorObservation>& obs) {
  obs.resize(blobs.size());
  for (size_t i = 0; i < blobs.size(); ++i) obs[i] = {blobs[i].centroid, blobs[i].area, blobs[i].covariance};
}

void GloveTracker::match_identifier(const PoseIdentifier& id, GloveResult& r) {
  impl_->matcher.match(id, r);
  impl_->matcher.estimate_rotation(r);
}

void GloveTracker::process(const cv::Mat& bgr, GloveResult& r) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("glove: needs 8-bit colour frames");
  Impl& m = *impl_;
  if (bgr.size() != m.frame_size) m.rescale(bgr.size());
  r.learning = false;
  const WhiteBalance* balance = m.white_balance();
  const GloveMask* cloth = nullptr;
  if (m.cloth) m.cloth->run(bgr, m.cloth_mask), cloth = &m.cloth_mask;
  if (m.background) m.background->run({&bgr, cloth, balance, m.keep_out}, r.learning);
  m.detect->run({&bgr, cloth, m.background.get(), balance}, r.blobs);
  m.match.run(r.blobs, r);
  if (r.visible && m.opt.layout_refine && m.opt.select == GloveSelect::Glove) m.refine.run(*m.detect, r);
  m.hold.run(m.matcher, r);
  m.matcher.estimate_rotation(r);
  m.remember_glove(r);
  bool updated = false;
  if (m.balance) m.balance->run({&m.cloth_mask, m.detect->glove_label(), &r.blobs, r.visible}, updated);
}

GloveTracker make_glove_tracker(const GloveAppOptions& o) {
  Palette palette = load_glove_palette(o.palette);
  const std::string lib_path = glove_resolve_path(o.library);
  if (!fs::exists(lib_path))
    throw InputError("glove: pose library '" + lib_path +
                     "' does not exist (make one with `handsight glove library build --library " + lib_path + "`)");
  return GloveTracker(std::move(palette), PoseLibrary::load(lib_path), o.tracker);
}

GloveTracker make_glove_tracker(const Config& c) { return make_glove_tracker(glove_app_schema().read(c)); }

// ----------------------------------------------------------------------------- small stages

namespace {
WhiteBalanceConfig balance_config(const GloveTrackerOptions& opt) {
  WhiteBalanceConfig c;
  c.rate = opt.white_balance_rate;
  c.dead_band = opt.white_balance_dead_band;
  return c;
}
}  // namespace

BalanceStage::BalanceStage(const GloveTrackerOptions& opt, const FrameScale& scale)
    : StageOf("balance"), opt_(opt), scale_(scale), wb_(balance_config(opt)) {}

void BalanceStage::process(const BalanceInput& in, bool& updated) {
  updated = false;
  if (!in.visible || in.glove_label <= 0 || !in.cloth) {
    if (++unseen_ >= opt_.white_balance_reset_frames) wb_.reset(), unseen_ = 0;
    return;
  }
  unseen_ = 0;
  // The glove's cloth beside its patches: the chosen white region's low-resolution pixels within
  // 12 px (at 640 width) of a reported blob's box. The whole region is not used: a white wall
  // touching the glove joins it, and its colour is not the cloth's.
  const cv::Mat& small = in.cloth->small();
  const cv::Mat& labels = in.cloth->labels();
  const int f = in.cloth->config().factor;
  const int grow = static_cast<int>(std::lround(12.0 * scale_.s));
  const cv::Rect all(0, 0, small.cols, small.rows);
  white_.clear();
  for (const auto& b : *in.blobs) {
    if (b.area <= 0) continue;
    const cv::Rect box = cv::Rect((b.bbox.x - grow) / f, (b.bbox.y - grow) / f, (b.bbox.width + 2 * grow) / f + 1,
                                  (b.bbox.height + 2 * grow) / f + 1) &
                         all;
    for (int y = box.y; y < box.y + box.height; ++y) {
      const int* l = labels.ptr<int>(y);
      const cv::Vec3b* px = small.ptr<cv::Vec3b>(y);
      for (int x = box.x; x < box.x + box.width; ++x)
        if (l[x] == in.glove_label) white_.push_back(px[x]);
    }
  }
  updated = wb_.observe(white_);
}

BackgroundStage::BackgroundStage(const ColorLut& lut, const GloveTrackerOptions& opt, const FrameScale& scale)
    : StageOf("background"), opt_(opt), model_(lut, [&] {
        // 8-px cells at 640 px width, i.e. the same cells of the scene at any size, counted at the
        // model's own resolution (at least the 2 px the model needs).
        BackgroundConfig bc;
        bc.learn_frames = opt.background_frames;
        bc.late_frames = opt.background_late_frames;
        bc.cell = std::max(2, static_cast<int>(std::lround(bc.cell * scale.s / opt.background_scale)));
        bc.validate();
        return bc;
      }()) {}

const cv::Mat& BackgroundStage::mask_full() const {
  const cv::Mat& small = mask_small();
  if (small.size() == frame_size_) return small;
  if (!full_fresh_) cv::resize(small, mask_full_, frame_size_, 0, 0, cv::INTER_NEAREST), full_fresh_ = true;
  return mask_full_;
}

bool BackgroundStage::learned_clutter_at(cv::Point p) const {
  if (model_.learning() || frame_size_.width <= 0) return false;
  const cv::Mat& cells = model_.clutter_cells();
  const cv::Size model = model_.mask().size();
  if (cells.empty() || model.width <= 0) return false;
  // frame -> model pixels (the model runs on the frame shrunk by a whole factor), then the pan.
  const int f = std::max(1, frame_size_.width / model.width);
  const cv::Point m = cv::Point(p.x / f, p.y / f) + (pan_ ? shift_ : cv::Point(0, 0));
  const int c = model_.config().cell;
  if (m.x < 0 || m.y < 0 || m.x >= model.width || m.y >= model.height) return false;
  // The cell and its 4 neighbours: the clutter set is grown by a cell around what was seen, so
  // a cell on its rim may hold backdrop the model never saw.
  const int cx = std::min(m.x / c, cells.cols - 1), cy = std::min(m.y / c, cells.rows - 1);
  for (const cv::Point d : {cv::Point(0, 0), cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
    const int x = std::clamp(cx + d.x, 0, cells.cols - 1), y = std::clamp(cy + d.y, 0, cells.rows - 1);
    if (!cells.at<uint8_t>(y, x)) return false;
  }
  return true;
}

void BackgroundStage::process(const BackgroundInput& in, bool& learning) {
  const cv::Mat& bgr = *in.bgr;
  frame_size_ = bgr.size();
  full_fresh_ = false;
  // The model runs at reduced resolution; a frame smaller than one block of it runs at full.
  const int f = opt_.background_scale;
  if (f > 1 && bgr.cols >= f && bgr.rows >= f) {
    const cv::Size small(bgr.cols / f, bgr.rows / f);
    const cv::Rect& k = in.keep_out;
    const cv::Rect keep = k.empty() ? cv::Rect()
                                    : cv::Rect(k.x / f, k.y / f, (k.x + k.width + f - 1) / f - k.x / f,
                                               (k.y + k.height + f - 1) / f - k.y / f);
    if (in.cloth && in.cloth->small().size() == small) {
      feed(in.cloth->small(), keep);  // the same 1/4-size frame, resized once
    } else {
      box_downsample(bgr, f, small_);
      if (in.balance) in.balance->apply_in_place(small_);
      feed(small_, keep);
    }
  } else {
    feed(in.balance ? in.balance->apply(bgr, small_) : bgr, in.keep_out);
  }
  learning = model_.learning();
}

namespace {

/// dst(p) = src(p + d), pixels from outside src = `fill` (a copy of the overlapping block).
void shift_into(const cv::Mat& src, cv::Point d, cv::Mat& dst, const cv::Scalar& fill) {
  dst.create(src.size(), src.type());
  const cv::Rect all(0, 0, src.cols, src.rows);
  const cv::Rect from = cv::Rect(d.x, d.y, src.cols, src.rows) & all;
  if (from.size() != all.size()) dst.setTo(fill);
  if (from.empty()) return;
  src(from).copyTo(dst(from - d));
}

}  // namespace

void BackgroundStage::track_pan(const cv::Mat& small_bgr) {
  cv::cvtColor(small_bgr, gray_, cv::COLOR_BGR2GRAY);
  if (ref_gray_.size() != gray_.size()) return;
  // Truncated absolute differences (the glove and other movers cost at most 24 each), gain
  // normalised (auto exposure: the median ratio of learned to current grey at the last shift,
  // which a large white glove coming into view does not move), every 2nd pixel, for the
  // shifts within 1 px of the last one.
  // Pans up to 1/16 of the width (at least 10 model px; the sim pans by up to 1/20).
  const int W = gray_.cols, H = gray_.rows, m = std::max(10, W / 16);
  // gain = lround(256 clamp(median ratio, 1/4, 4)): the rounding and clamp are monotone, so it is
  // the median of the per-sample gains, counted in a histogram (no sort) from a table of every
  // (learned, current) grey pair.
  static const std::vector<uint16_t> gain_of = [] {
    std::vector<uint16_t> t(256 * 256);
    for (int r = 0; r < 256; ++r)
      for (int c = 1; c < 256; ++c)
        t[static_cast<size_t>(r * 256 + c)] = static_cast<uint16_t>(
            std::lround(256.0 * std::clamp(static_cast<float>(r) / static_cast<float>(c), 0.25f, 4.0f)));
    return t;
  }();
  gain_counts_.assign(1025, 0);
  int samples = 0;
  for (int y = m; y < H - m; y += 2) {
    const uint8_t* c = gray_.ptr<uint8_t>(y);
    const uint8_t* r = ref_gray_.ptr<uint8_t>(y + shift_.y) + shift_.x;
    for (int x = m; x < W - m; x += 2)
      if (c[x] > 8) ++gain_counts_[gain_of[static_cast<size_t>(r[x]) * 256 + c[x]]], ++samples;
  }
  int gain = 256;
  if (samples > 0) {
    // The sample of rank samples / 2 (what nth_element at the middle picks).
    for (int g = 0, below = 0; g <= 1024; ++g)
      if ((below += gain_counts_[static_cast<size_t>(g)]) > samples / 2) {
        gain = g;
        break;
      }
  }
  // The grid y = m + 2i, x = m + 2j, gain-scaled once (up to 4 x 255: 16 bits).
  const int ni = (H - 2 * m + 1) / 2, nj = (W - 2 * m + 1) / 2;
  if (ni <= 0 || nj <= 0) return;
  scaled_.create(ni, nj, CV_16S);
  for (int i = 0; i < ni; ++i) {
    const uint8_t* c = gray_.ptr<uint8_t>(m + 2 * i) + m;
    int16_t* o = scaled_.ptr<int16_t>(i);
    for (int j = 0; j < nj; ++j) o[j] = static_cast<int16_t>((c[2 * j] * gain) >> 8);
  }
  cv::Point best = shift_;
  int64_t best_cost = -1;
  for (int dy = shift_.y - 1; dy <= shift_.y + 1; ++dy)
    for (int dx = shift_.x - 1; dx <= shift_.x + 1; ++dx) {
      if (std::abs(dx) > m || std::abs(dy) > m) continue;
      // Reference pixel (m + dy + 2i, m + dx + 2j) = phase ((m+dy)&1, (m+dx)&1) at
      // (((m+dy)>>1) + i, ((m+dx)>>1) + j); m >= |d|, so both are >= 0.
      const cv::Mat& ph = ref_phase_[static_cast<size_t>(((m + dy) & 1) * 2 + ((m + dx) & 1))];
      const int r0 = (m + dy) >> 1, c0 = (m + dx) >> 1;
      int64_t cost = 0;
      for (int i = 0; i < ni; ++i) {
        const int16_t* __restrict c = scaled_.ptr<int16_t>(i);
        const uint8_t* __restrict r = ph.ptr<uint8_t>(r0 + i) + c0;
        int row = 0;  // at most 24 x nj: fits
        for (int j = 0; j < nj; ++j) row += std::min(24, std::abs(c[j] - static_cast<int>(r[j])));
        cost += row;
      }
      // Ties keep the last shift (a blank wall does not drift the estimate).
      if (best_cost < 0 || cost < best_cost || (cost == best_cost && dx == shift_.x && dy == shift_.y))
        best_cost = cost, best = {dx, dy};
    }
  shift_ = best;
}

void BackgroundStage::split_reference() {
  for (int py = 0; py < 2; ++py)
    for (int px = 0; px < 2; ++px) {
      cv::Mat& ph = ref_phase_[static_cast<size_t>(py * 2 + px)];
      ph.create((ref_gray_.rows - py + 1) / 2, (ref_gray_.cols - px + 1) / 2, CV_8U);
      for (int i = 0; i < ph.rows; ++i) {
        const uint8_t* r = ref_gray_.ptr<uint8_t>(py + 2 * i) + px;
        uint8_t* o = ph.ptr<uint8_t>(i);
        for (int j = 0; j < ph.cols; ++j) o[j] = r[2 * j];
      }
    }
}

void BackgroundStage::feed(const cv::Mat& small_bgr, const cv::Rect& keep_out) {
  pan_ = opt_.background_pan && !model_.learning() && small_bgr.size() == model_.mask().size();
  if (!pan_) {
    const bool was_learning = model_.learning();
    model_.update(small_bgr, keep_out);
    if (opt_.background_pan && was_learning && !model_.learning()) {
      cv::cvtColor(small_bgr, ref_gray_, cv::COLOR_BGR2GRAY);  // the learned place
      split_reference();
      shift_ = {0, 0};
    }
    return;
  }
  // The frame shows the backdrop at p + shift of the learned one: move it back, learn / mask
  // there, move the mask out again (what comes into view unlearned is open).
  track_pan(small_bgr);
  if (shift_ == cv::Point(0, 0)) {
    model_.update(small_bgr, keep_out);
    model_.mask().copyTo(shifted_mask_);
    return;
  }
  // aligned(p) = frame(p - shift): the keep-out box moves by +shift.
  shift_into(small_bgr, -shift_, aligned_, cv::Scalar(0, 0, 0));
  model_.update(aligned_, keep_out.empty() ? keep_out : keep_out + shift_);
  shift_into(model_.mask(), shift_, shifted_mask_, cv::Scalar(255));
}

void BackgroundStage::draw_debug(const cv::Mat& frame, cv::Mat& out) const {
  if (mask_small().empty()) return out.release();
  cv::Mat mask;
  cv::resize(mask_small(), mask, frame.size(), 0, 0, cv::INTER_NEAREST);
  out = frame * 0.35;
  frame.copyTo(out, mask);  // open cells bright, suppressed clutter dimmed
}

void ClothStage::draw_debug(const cv::Mat& frame, cv::Mat& out) const {
  if (!last || last->white().empty()) return out.release();
  cv::Mat white;
  cv::resize(last->white(), white, frame.size(), 0, 0, cv::INTER_NEAREST);
  out = frame * 0.35;
  out.setTo(cv::Scalar(255, 255, 255), white);
}

}  // namespace handsight
