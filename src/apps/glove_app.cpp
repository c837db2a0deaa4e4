// `handsight run glove` (seed 000): the coloured-glove pose controller as an app.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <atomic>
#include <mutex>

#include <opencv2/imgproc.hpp>

#include "handsight/apps/glove.hpp"
#include "handsight/core/downsample.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/log.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/haptics/effects.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/io/tcp_control.hpp"
#include "handsight/io/tcp_server.hpp"
#include "handsight/segment/background.hpp"
#include "handsight/sim/glove.hpp"

namespace fs = std::filesystem;

namespace handsight {

// ----------------------------------------------------------------------------- helpers

std::string glove_resolve_path(const std::string& path) { return resolve_data_path(path); }

Palette palette_from_sim_glove() {
  Palette p;
  for (const auto& g : sim::default_glove_palette()) {
    double h, s, v;
    bgr_to_hsv(g.bgr[0], g.bgr[1], g.bgr[2], h, s, v);
    PaletteColor c;
    c.name = g.name;
    c.hue_mean = h;
    c.hue_std = 6.0;
    c.sat_min = std::max(0.2, 0.45 * s);
    c.sat_max = 1.0;
    c.val_min = std::max(0.12, 0.3 * v);
    c.val_max = 1.0;
    p.colors.push_back(c);
  }
  p.hue_sigmas = 2.5;
  return p;
}

Palette load_glove_palette(const std::string& path) {
  const std::string resolved = glove_resolve_path(path);
  if (!fs::exists(resolved) && path == kDefaultGlovePalette) {
    spdlog::warn("glove: {} not found, using the simulator's glove colours", path);
    return palette_from_sim_glove();
  }
  return Palette::load(resolved);
}

// ----------------------------------------------------------------------------- tracker

struct GloveTracker::Background {
  BackgroundModel model;
  Background(const ColorLut& lut, const BackgroundConfig& c) : model(lut, c) {}
};

GloveTracker::GloveTracker(Palette palette, PoseLibrary library, GloveTrackerOptions opt)
    : palette_(std::move(palette)), library_(std::move(library)), opt_(opt) {
  palette_.validate("glove palette");
  std::vector<std::string> names;
  for (const auto& c : palette_.colors) names.push_back(c.name);
  if (library_.color_names != names) {
    std::string a, b;
    for (const auto& n : names) a += (a.empty() ? "" : ",") + n;
    for (const auto& n : library_.color_names) b += (b.empty() ? "" : ",") + n;
    throw InputError("glove: the library's colours (" + b + ") are not the palette's (" + a +
                     "); rebuild the library with this palette");
  }
  if (library_.entries.empty()) throw InputError("glove: the pose library has no entries");
  lut_ = std::make_unique<ColorLut>(palette_, opt_.lut_bits);
  // The 1/4-resolution look (glove region, candidate blocks) is only a hint: a 6-bit table
  // (256 KiB, stays in cache; the block averages are as many distinct colours as pixels) does.
  small_lut_ = std::make_unique<ColorLut>(palette_, 6);
  extractor_ = std::make_unique<ColorBlobExtractor>(*lut_, ColorBlobsConfig{opt_.min_area});
  index_.build(library_);
  compact_reach_ = opt_.compact_reach_quantile > 0 ? compact_reach_for(library_, opt_.compact_reach_quantile)
                                                   : std::vector<double>(palette_.colors.size(), 2.0);
  library_color_.assign(palette_.colors.size(), opt_.library_colors_only ? 0 : 1);
  for (const auto& e : library_.entries)
    for (size_t c = 0; c < e.color_present.size() && c < library_color_.size(); ++c) library_color_[c] |= e.color_present[c];
  if (opt_.glove_mask)
    glove_mask_ = std::make_unique<GloveMask>(GloveMaskConfig{4, opt_.mask_min_value, opt_.mask_max_saturation});
  if (opt_.background_frames > 0) {
    BackgroundConfig bc;
    bc.learn_frames = opt_.background_frames;
    bc.cell = std::max(1, bc.cell / opt_.background_scale);  // the same 8-px cells at full resolution
    bc.validate();
    background_ = std::make_unique<Background>(*lut_, bc);
  }
}

GloveTracker::~GloveTracker() = default;
GloveTracker::GloveTracker(GloveTracker&&) noexcept = default;

const cv::Mat& GloveTracker::background_mask() const {
  return opt_.background_scale > 1 ? background_mask_ : background_->model.mask();
}

const cv::Mat* GloveTracker::background_mask_small() const {
  return background_ ? &background_->model.mask() : nullptr;
}

void GloveTracker::observations(const std::vector<ColorBlob>& blobs, std::vector<ColorObservation>& obs) {
  obs.resize(blobs.size());
  for (size_t i = 0; i < blobs.size(); ++i) obs[i] = {blobs[i].centroid, blobs[i].area};
}

void GloveTracker::process(const cv::Mat& bgr, GloveResult& r) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("glove: needs 8-bit colour frames");
  ++frames_;
  r.learning = false;
  if (glove_mask_ && opt_.select != GloveSelect::Largest) glove_mask_->compute(bgr);
  if (background_) {
    // Seed §4.2's first remedy: static glove-coloured clutter learned at start is masked out
    // (the model re-opens cells the glove moves over). While learning the mask is all open.
    if (opt_.background_scale > 1) {
      const cv::Size small(bgr.cols / opt_.background_scale, bgr.rows / opt_.background_scale);
      if (glove_mask_ && glove_mask_->small().size() == small) {
        background_->model.update(glove_mask_->small());  // the same 1/4-size frame, resized once
      } else {
        box_downsample(bgr, opt_.background_scale, background_small_);
        background_->model.update(background_small_);
      }
      if (opt_.select != GloveSelect::Glove || bgr.cols % opt_.background_scale || bgr.rows % opt_.background_scale)
        cv::resize(background_->model.mask(), background_mask_, bgr.size(), 0, 0, cv::INTER_NEAREST);
    } else {
      background_->model.update(bgr);
    }
    r.learning = background_->model.learning();
  }
  if (opt_.select == GloveSelect::Glove) {
    detect_on_glove(bgr, r.blobs);
  } else if (background_) {
    roi_ = cv::Rect(0, 0, bgr.cols, bgr.rows);
    extractor_->process(bgr, r.blobs, background_mask());
  } else {
    roi_ = cv::Rect(0, 0, bgr.cols, bgr.rows);
    extractor_->process(bgr, r.blobs);
  }
  r.blobs.resize(palette_.colors.size());
  observations(r.blobs, obs_);
  compute_identifier(obs_, opt_.min_area, r.identifier);
  r.at_edge = false;
  for (size_t c = 0; c < r.blobs.size(); ++c)
    if (r.identifier.color_present[c] && r.blobs[c].touches_edge) r.at_edge = true;
  r.visible = r.identifier.colors_present() >= opt_.min_colors;
  r.match = {};
  r.runner_up = {};
  r.placement = {};
  if (!r.visible) {
    if (++unseen_frames_ > opt_.hold_frames) held_entry_ = -1, challenger_pose_.clear(), challenger_run_ = 0;
    return;
  }
  unseen_frames_ = 0;
  match_identifier(r.identifier, r);
  if (opt_.layout_refine && opt_.select == GloveSelect::Glove) refine_by_layout(r);
  if (opt_.hold_frames > 0) apply_hysteresis(r);
}

namespace {

/// One numeric config key of GloveTrackerOptions with its accepted range (config docs:
/// docs/glove.md "Config keys").
template <class T>
struct RangedKey {
  const char* name;
  T GloveTrackerOptions::*field;
  T lo, hi;
  const char* meaning;  ///< appended to the error ("" = nothing)
};

template <class T>
void read_keys(const Config& c, GloveTrackerOptions& o, std::initializer_list<RangedKey<T>> keys) {
  for (const auto& k : keys) {
    const T v = c.get(k.name, o.*k.field);
    if (!(v >= k.lo && v <= k.hi))  // NaN fails too
      throw InputError(std::string("glove: ") + k.name + " must be in [" + fmt::format("{}", k.lo) + ", " +
                       fmt::format("{}", k.hi) + "]" + (*k.meaning ? std::string(" (") + k.meaning + ")" : "") +
                       ", got " + fmt::format("{}", v));
    o.*k.field = v;
  }
}

}  // namespace

GloveTracker make_glove_tracker(const Config& c) {
  Palette palette = load_glove_palette(c.get("palette", kDefaultGlovePalette));
  const std::string lib_path = glove_resolve_path(c.get("library", kDefaultGloveLibrary));
  if (!fs::exists(lib_path))
    throw InputError("glove: pose library '" + lib_path +
                     "' does not exist (make one with `handsight glove library build --library " + lib_path + "`)");
  PoseLibrary library = PoseLibrary::load(lib_path);
  using O = GloveTrackerOptions;
  constexpr int kBig = 1 << 30;
  constexpr double kHuge = 1e9;
  O o;
  read_keys<int>(c, o, {{"min_area", &O::min_area, 1, kBig, "blob pixels"},
                        {"min_colors", &O::min_colors, 2, kBig, "angles need two colours"},
                        {"background_frames", &O::background_frames, 0, kBig, "0 = off"},
                        {"background_scale", &O::background_scale, 1, 8, ""},
                        {"roi_margin", &O::roi_margin, 0, kBig, "pixels; the glove's box is grown by it"},
                        {"lut_bits", &O::lut_bits, 6, 8, "bits per channel"},
                        {"rerank", &O::rerank, 0, kBig, "0 or 1 = off"},
                        {"hold_frames", &O::hold_frames, 0, kBig, "0 = off"},
                        {"layout_hypotheses", &O::layout_hypotheses, 1, kBig, "library entries tried"},
                        {"mask_min_value", &O::mask_min_value, 0, 255, ""}});
  read_keys<double>(c, o, {{"rerank_weight", &O::rerank_weight, 0.0, kHuge, ""},
                           {"rerank_angle_weight", &O::rerank_angle_weight, 0.0, kHuge, ""},
                           {"rerank_missing", &O::rerank_missing, 0.0, kHuge, ""},
                           {"rerank_drop", &O::rerank_drop, -kHuge, kHuge, "< 0 = off"},
                           {"hold_margin", &O::hold_margin, 0.0, kHuge, ""},
                           {"outlier_penalty", &O::outlier_penalty, -kHuge, kHuge, "< 0 = off"},
                           {"mask_max_saturation", &O::mask_max_saturation, 1e-6, 1.0, ""},
                           {"track_weight", &O::track_weight, 0.0, kHuge, "0 = off"},
                           {"track_radius", &O::track_radius, 1e-3, kHuge, "pixels"},
                           {"compact_reach_quantile", &O::compact_reach_quantile, 0.0, 1.0, "0 = off"},
                           {"layout_sigma", &O::layout_sigma, 1e-3, kHuge, "times the hand's radius"},
                           {"layout_margin", &O::layout_margin, 0.0, kHuge, "score"}});
  for (const auto& [name, field] : {std::pair{"robust_placement", &O::robust_placement}, std::pair{"compact", &O::compact},
                                    std::pair{"glove_mask", &O::glove_mask},
                                    std::pair{"library_colors_only", &O::library_colors_only},
                                    std::pair{"layout_refine", &O::layout_refine}})
    o.*field = c.get(name, o.*field);
  const std::string select = c.get("select", std::string("glove"));
  if (select != "glove" && select != "largest")
    throw InputError("glove: select must be 'glove' or 'largest', got '" + select + "'");
  o.select = select == "glove" ? GloveSelect::Glove : GloveSelect::Largest;
  return GloveTracker(std::move(palette), std::move(library), o);
}

// ----------------------------------------------------------------------------- drawing

void draw_glove_annotation(const cv::Mat& bgr, const GloveResult& r, const GloveTracker& t, cv::Mat& out) {
  bgr.copyTo(out);
  const auto& pal = t.palette();
  auto paint = [&](int c) {
    // A saturated BGR for the colour's hue.
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(pal.colors[c].hue_mean / 2, 255, 230)), rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2BGR);
    const auto v = rgb.at<cv::Vec3b>(0, 0);
    return cv::Scalar(v[0], v[1], v[2]);
  };
  for (size_t c = 0; c < r.blobs.size(); ++c) {
    if (!r.identifier.color_present[c]) continue;
    const cv::Point p(cvRound(r.blobs[c].centroid.x), cvRound(r.blobs[c].centroid.y));
    cv::circle(out, p, 6, {0, 0, 0}, 3, cv::LINE_AA);
    cv::circle(out, p, 6, paint(static_cast<int>(c)), 2, cv::LINE_AA);
    cv::putText(out, pal.colors[c].name, p + cv::Point(8, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 2, cv::LINE_AA);
    cv::putText(out, pal.colors[c].name, p + cv::Point(8, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255}, 1,
                cv::LINE_AA);
  }
  std::string text = r.learning ? "learning background" : (r.visible ? "" : "no glove");
  if (r.match.valid()) {
    const auto& e = t.library().entries[r.match.entry];
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s  rot %.0f,%.0f,%.0f  d=%.3f  scale %.2f  angle %.1f", e.pose.c_str(),
                  e.rotation[0], e.rotation[1], e.rotation[2], r.match.distance, r.placement.scale,
                  r.placement.angle_deg);
    text = buf;
    if (r.placement.valid) {
      const cv::Point c(cvRound(r.placement.center.x), cvRound(r.placement.center.y));
      cv::drawMarker(out, c, {0, 0, 0}, cv::MARKER_CROSS, 22, 4);
      cv::drawMarker(out, c, {0, 255, 255}, cv::MARKER_CROSS, 20, 2);
    }
    // The matched entry's centroid layout, in a 120x120 box in the top-right corner.
    const int box = 120, x0 = out.cols - box - 8, y0 = 8;
    if (x0 > 0 && out.rows > box + 16) {
      cv::Rect roi(x0, y0, box, box);
      cv::Mat sub = out(roi);
      sub = sub * 0.35;
      cv::rectangle(out, roi, {255, 255, 255}, 1);
      double minx = 1e9, miny = 1e9, maxx = -1e9, maxy = -1e9;
      for (size_t c = 0; c < e.centroids.size(); ++c)
        if (e.color_present[c])
          minx = std::min(minx, e.centroids[c].x), maxx = std::max(maxx, e.centroids[c].x),
          miny = std::min(miny, e.centroids[c].y), maxy = std::max(maxy, e.centroids[c].y);
      const double span = std::max({maxx - minx, maxy - miny, 1.0});
      const double s = (box - 24) / span;
      for (size_t c = 0; c < e.centroids.size(); ++c) {
        if (!e.color_present[c]) continue;
        const cv::Point p(x0 + 12 + cvRound((e.centroids[c].x - minx) * s), y0 + 12 + cvRound((e.centroids[c].y - miny) * s));
        cv::circle(out, p, 5, paint(static_cast<int>(c)), cv::FILLED, cv::LINE_AA);
      }
      cv::putText(out, "library", {x0 + 4, y0 + box - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.35, {255, 255, 255}, 1,
                  cv::LINE_AA);
    }
  }
  if (r.at_edge) text += "  [at edge]";
  cv::putText(out, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 3, cv::LINE_AA);
  cv::putText(out, text, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, {255, 255, 255}, 1, cv::LINE_AA);
}

// ----------------------------------------------------------------------------- the app

namespace {

nlohmann::json identifier_json(const PoseIdentifier& id) {
  nlohmann::json a = nlohmann::json::array();
  for (size_t p = 0; p < id.angles.size(); ++p)
    a.push_back(id.has_pair(static_cast<int>(p)) ? nlohmann::json(std::round(id.angles[p] * 1e5) / 1e5)
                                                 : nlohmann::json(nullptr));
  return a;
}

/// A state that must hold for `frames` consecutive frames before it is reported.
struct Debounced {
  int frames = 3;
  bool state = false;
  int run = 0;
  /// Returns true when the reported state flips to true this frame.
  bool update(bool now) {
    if (now == state) {
      run = 0;
      return false;
    }
    if (++run < frames) return false;
    state = now;
    run = 0;
    return state;
  }
};

class GloveApp final : public App {
 public:
  explicit GloveApp(const Config& c) : tracker_(make_glove_tracker(c)) {
    const int debounce = c.get("warning_frames", 3);
    if (debounce < 1) throw InputError("glove: warning_frames must be >= 1");
    left_.frames = edge_.frames = debounce;
    annotate_ = c.get("annotate", true);
    // Seed §3.6: "a dedicated haptic control channel should be used to drive the haptics".
    // A game sends {"haptic":"heartbeat",...} back on the events connection (tcp sinks opened
    // after this app) or on haptic_port; each command gets a one-line JSON ack.
    player_ = haptics::open_haptic_player(c.get("haptics", "none"));
    set_tcp_control_handler([this](const std::string& line) { return handle_control(line); });
    const int port = c.get("haptic_port", 0);
    if (port < 0 || port > 65535) throw InputError("glove: haptic_port must be 0 (off) or 1-65535");
    if (port > 0)
      control_server_ = std::make_unique<TcpServer>(
          TcpServer::Options{"127.0.0.1", static_cast<unsigned short>(port)},
          [this](int client, const std::string& line) {
            const std::string reply = handle_control(line);
            if (!reply.empty() && control_server_) control_server_->send_to(client, reply);
          });
  }
  ~GloveApp() override {
    set_tcp_control_handler({});
    if (control_server_) control_server_->stop();
  }

  /// One control-channel line -> its ack (thread: the TCP server's).
  std::string handle_control(const std::string& line) {
    nlohmann::json ack = {{"ack", "haptic"}};
    try {
      const haptics::Effect e = haptics::parse_haptic_command(line);
      std::lock_guard<std::mutex> lock(haptic_mutex_);
      player_->play(e);
      ++haptic_played_;
      ack["ok"] = true;
      ack["effect"] = haptics::kind_name(e.kind);
      ack["duration"] = e.duration;
      ack["player"] = player_->describe();
    } catch (const Error& ex) {
      ack["ok"] = false;
      ack["error"] = ex.what();
    }
    return ack.dump();
  }

  void process(const Frame& f, AppOutput& out) override {
    if (f.color.empty()) throw InputError("glove: needs colour frames (got a frame without a colour image)");
    tracker_.process(f.color, r_);
    ++frames_;
    identifier_text_lines(r_.identifier, out.text_lines);
    if (r_.match.valid()) {
      const auto& e = tracker_.library().entries[r_.match.entry];
      Event ev = Event::make(EventType::Pose, "glove", f.index, f.timestamp);
      ev.label = e.pose;
      ev.score = r_.match.distance;
      if (r_.placement.valid) ev.image = r_.placement.center;
      ev.data = {{"rotation", {e.rotation[0], e.rotation[1], e.rotation[2]}},
                 {"scale", r_.placement.scale},
                 {"angle", r_.placement.angle_deg},
                 {"entry", r_.match.entry},
                 {"colors", r_.identifier.colors_present()},
                 {"margin", r_.runner_up.valid() ? r_.runner_up.distance - r_.match.distance : 0.0},
                 {"identifier", identifier_json(r_.identifier)}};
      if (r_.at_edge) ev.data["at_edge"] = true;
      out.events.push_back(std::move(ev));
    }
    // Seed §4.2: tell the user when the hand leaves the field of view or reaches its edge.
    const bool seen_before = seen_;
    seen_ = seen_ || r_.visible;
    if (seen_before && left_.update(!r_.visible)) warn(f, "glove_left_frame", out);
    if (edge_.update(r_.at_edge && r_.visible)) warn(f, "glove_at_edge", out);
    if (annotate_) draw_glove_annotation(f.color, r_, tracker_, out.annotated);
    score_against_truth(f);
  }

  nlohmann::json summary() const override {
    nlohmann::json j = {{"frames", frames_}, {"warnings", warnings_}, {"haptic_effects", haptic_played_.load()}};
    if (scored_ > 0) {
      j["frames_scored"] = scored_;
      j["top1_accuracy"] = static_cast<double>(correct_) / scored_;
      j["rotation_accuracy"] = static_cast<double>(correct_rotation_) / scored_;
      j["position_error_px"] = median(position_errors_);
    }
    return j;
  }

  GloveTracker& tracker() { return tracker_; }

 private:
  void warn(const Frame& f, const char* label, AppOutput& out) {
    Event w = Event::make(EventType::Warning, "glove", f.index, f.timestamp);
    w.label = label;
    if (r_.placement.valid) w.image = r_.placement.center;
    out.events.push_back(std::move(w));
    ++warnings_;
  }
  void score_against_truth(const Frame& f) {
    const auto& t = f.truth;
    if (!t.is_object() || !t.contains("pose")) return;
    if (t.value("transition", false) || !t.value("in_frame", true)) return;
    ++scored_;
    if (!r_.match.valid()) return;
    const auto& e = tracker_.library().entries[r_.match.entry];
    if (e.pose == t.value("pose", std::string())) {
      ++correct_;
      if (t.contains("rotation") && t["rotation"].is_array() && t["rotation"].size() == 3) {
        bool same = true;
        for (int k = 0; k < 3; ++k) same = same && std::abs(t["rotation"][k].get<double>() - e.rotation[k]) < 1e-6;
        correct_rotation_ += same;
      }
    }
    if (r_.placement.valid && t.contains("hand") && t["hand"].contains("center")) {
      const auto& c = t["hand"]["center"];
      position_errors_.push_back(std::hypot(r_.placement.center.x - c[0].get<double>(),
                                            r_.placement.center.y - c[1].get<double>()));
    }
  }

  GloveTracker tracker_;
  GloveResult r_;
  Debounced left_, edge_;
  bool seen_ = false, annotate_ = true;
  int64_t frames_ = 0, warnings_ = 0, scored_ = 0, correct_ = 0, correct_rotation_ = 0;
  std::vector<double> position_errors_;
  std::unique_ptr<haptics::HapticPlayer> player_;
  std::mutex haptic_mutex_;
  std::atomic<int64_t> haptic_played_{0};
  std::unique_ptr<TcpServer> control_server_;
};

}  // namespace

AppSpec glove_app_spec() {
  return {"glove", "coloured-glove hand pose controller (seed 000)", "sim:glove", 300,
          [](const Config& c) -> std::unique_ptr<App> { return std::make_unique<GloveApp>(c); }};
}

}  // namespace handsight
