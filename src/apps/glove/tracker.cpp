// The glove tracker: the composition of the glove's stages (stages.hpp), and how it is built
// from a palette, a pose library and options.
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
  GloveTrackerOptions opt;
  // The stages, in processing order; the optional ones are null when off.
  std::unique_ptr<ClothStage> cloth;
  GloveMask cloth_mask;
  std::unique_ptr<DetectStage> detect;
  std::unique_ptr<BackgroundStage> background;
  GloveMatcher matcher;
  MatchStage match;
  RefineStage refine;
  HoldStage hold;

  Impl(Palette p, PoseLibrary l, GloveTrackerOptions o)
      : palette(std::move(p)),
        library(std::move(l)),
        opt(o),
        cloth_mask(GloveMaskConfig{4, opt.mask_min_value, opt.mask_max_saturation}),
        matcher((check(), library), opt),
        match(matcher, opt, palette.colors.size()),
        refine(matcher, library, opt),
        hold(library, opt) {
    detect = std::make_unique<DetectStage>(palette, library, opt);
    if (opt.glove_mask && opt.select != GloveSelect::Largest) cloth = std::make_unique<ClothStage>();
    if (opt.background_frames > 0) background = std::make_unique<BackgroundStage>(detect->lut(), opt);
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
GloveTracker::~GloveTracker() = default;
GloveTracker::GloveTracker(GloveTracker&&) noexcept = default;
GloveTracker& GloveTracker::operator=(GloveTracker&&) noexcept = default;

const Palette& GloveTracker::palette() const { return impl_->palette; }
const PoseLibrary& GloveTracker::library() const { return impl_->library; }
const GloveTrackerOptions& GloveTracker::options() const { return impl_->opt; }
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
  return s;
}

void GloveTracker::observations(const std::vector<ColorBlob>& blobs, std::vector<ColorObservation>& obs) {
  obs.resize(blobs.size());
  for (size_t i = 0; i < blobs.size(); ++i) obs[i] = {blobs[i].centroid, blobs[i].area};
}

void GloveTracker::match_identifier(const PoseIdentifier& id, GloveResult& r) { impl_->matcher.match(id, r); }

void GloveTracker::process(const cv::Mat& bgr, GloveResult& r) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("glove: needs 8-bit colour frames");
  Impl& m = *impl_;
  r.learning = false;
  const GloveMask* cloth = nullptr;
  if (m.cloth) m.cloth->run(bgr, m.cloth_mask), cloth = &m.cloth_mask;
  if (m.background) m.background->run({&bgr, cloth}, r.learning);
  m.detect->run({&bgr, cloth, m.background.get()}, r.blobs);
  m.match.run(r.blobs, r);
  if (r.visible && m.opt.layout_refine && m.opt.select == GloveSelect::Glove) m.refine.run(*m.detect, r);
  m.hold.run(m.matcher, r);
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

// ----------------------------------------------------------------------------- two small stages

BackgroundStage::BackgroundStage(const ColorLut& lut, const GloveTrackerOptions& opt)
    : StageOf("background"), opt_(opt), model_(lut, [&] {
        BackgroundConfig bc;
        bc.learn_frames = opt.background_frames;
        bc.cell = std::max(1, bc.cell / opt.background_scale);  // the same 8-px cells at full resolution
        bc.validate();
        return bc;
      }()) {}

const cv::Mat& BackgroundStage::mask_full() const { return opt_.background_scale > 1 ? mask_full_ : model_.mask(); }

void BackgroundStage::process(const BackgroundInput& in, bool& learning) {
  const cv::Mat& bgr = *in.bgr;
  if (opt_.background_scale > 1) {
    const cv::Size small(bgr.cols / opt_.background_scale, bgr.rows / opt_.background_scale);
    if (in.cloth && in.cloth->small().size() == small) {
      model_.update(in.cloth->small());  // the same 1/4-size frame, resized once
    } else {
      box_downsample(bgr, opt_.background_scale, small_);
      model_.update(small_);
    }
    if (opt_.select != GloveSelect::Glove || bgr.cols % opt_.background_scale || bgr.rows % opt_.background_scale)
      cv::resize(model_.mask(), mask_full_, bgr.size(), 0, 0, cv::INTER_NEAREST);
  } else {
    model_.update(bgr);
  }
  learning = model_.learning();
}

void BackgroundStage::draw_debug(const cv::Mat& frame, cv::Mat& out) const {
  if (model_.mask().empty()) return out.release();
  cv::Mat mask;
  cv::resize(model_.mask(), mask, frame.size(), 0, 0, cv::INTER_NEAREST);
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
