// `handsight run glove` (seed 000): the coloured-glove pose controller as an app — the
// tracker's stages, then events, warnings, the annotated picture, the haptic commands on the
// control channel, and the seed's "i j angle" wire format.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/error.hpp"
#include "handsight/output/haptics.hpp"

namespace handsight {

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
    cv::putText(out, pal.colors[c].name, p + cv::Point(8, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, {0, 0, 0}, 2,
                cv::LINE_AA);
    cv::putText(out, pal.colors[c].name, p + cv::Point(8, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255}, 1,
                cv::LINE_AA);
  }
  std::string text = r.learning ? "learning background" : (r.visible ? "" : "no glove");
  if (r.match.valid()) {
    const auto& e = t.library().entries[r.match.entry];
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s  rot %.0f,%.0f,%.0f  d=%.3f  scale %.2f  angle %.1f", e.pose.c_str(),
                  r.rotation[0], r.rotation[1], r.rotation[2], r.match.distance, r.placement.scale,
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
        const cv::Point p(x0 + 12 + cvRound((e.centroids[c].x - minx) * s),
                          y0 + 12 + cvRound((e.centroids[c].y - miny) * s));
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

/// Per pair of colours the angle (radians), null when the pair is missing.
nlohmann::json identifier_json(const PoseIdentifier& id) {
  nlohmann::json a = nlohmann::json::array();
  for (size_t p = 0; p < id.angles.size(); ++p)
    a.push_back(id.has_pair(static_cast<int>(p)) ? nlohmann::json(id.angles[p]) : nlohmann::json(nullptr));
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
  GloveApp(const GloveAppOptions& o, const AppContext& ctx)
      : opt_(o), tracker_(make_glove_tracker(o)), player_(haptics::open_haptic_player(o.haptics)) {
    left_.frames = edge_.frames = o.warning_frames;
    // Seed §3.6: "a dedicated haptic control channel should be used to drive the haptics". A
    // game sends {"haptic":"heartbeat",...} back on the events connection (or on haptic_port);
    // each command gets a one-line JSON ack.
    if (ctx.control)
      ctx.control->add_handler("haptic", [this](const nlohmann::json&, const std::string& line) { return play(line); });
    if (o.haptic_port > 0) {
      if (!ctx.serve_control)
        throw InputError("glove: haptic_port needs a runner that serves commands (handsight run)");
      ctx.serve_control(o.haptic_port);
    }
  }

  void process(const Frame& f, AppOutput& out) override {
    if (f.color.empty()) throw InputError("glove: needs colour frames (got a frame without a colour image)");
    // A thumbnail-sized frame runs, but no glove can be found in it: say so once.
    if ((f.color.cols < kMinUsefulWidth || f.color.rows < kMinUsefulHeight) && !warned_small_) {
      Event w = Event::make(EventType::Warning, "glove", f.index, f.timestamp);
      w.label = "frame_too_small";
      w.data = {{"width", f.color.cols},
                {"height", f.color.rows},
                {"min_width", kMinUsefulWidth},
                {"min_height", kMinUsefulHeight},
                {"message", "frames of " + std::to_string(f.color.cols) + "x" + std::to_string(f.color.rows) +
                                " px are too small to find a glove in"}};
      out.events.push_back(std::move(w));
      ++warnings_;
      warned_small_ = true;
    }
    tracker_.process(f.color, r_);
    ++frames_;
    if (r_.match.valid()) {
      const auto& e = tracker_.library().entries[r_.match.entry];
      Event ev = Event::make(EventType::Pose, "glove", f.index, f.timestamp);
      ev.label = e.pose;
      ev.score = r_.match.distance;
      if (r_.placement.valid) ev.image = r_.placement.center;
      nlohmann::json seen = nlohmann::json::array(), centroids = nlohmann::json::array();
      for (int c = 0; c < r_.identifier.num_colors; ++c) {
        if (r_.identifier.areas[c] > 0) seen.push_back(c);
        // Per colour, null where absent: with the angles, what a library entry needs (the studio's Capture).
        centroids.push_back(r_.identifier.color_present[c]
                                ? nlohmann::json{r_.identifier.centroids[c].x, r_.identifier.centroids[c].y}
                                : nlohmann::json(nullptr));
      }
      ev.data = {{"rotation", {r_.rotation[0], r_.rotation[1], r_.rotation[2]}},
                 {"rotation_estimate", {r_.rotation_estimate[0], r_.rotation_estimate[1], r_.rotation_estimate[2]}},
                 {"scale", r_.placement.scale},
                 {"angle", r_.placement.angle_deg},
                 {"entry", r_.match.entry},
                 {"colors", r_.identifier.colors_present()},
                 {"margin", r_.runner_up.valid() ? r_.runner_up.distance - r_.match.distance : 0.0},
                 {"identifier", identifier_json(r_.identifier)},
                 {"seen", std::move(seen)},
                 {"centroids", std::move(centroids)}};
      if (r_.at_edge) ev.data["at_edge"] = true;
      out.events.push_back(std::move(ev));
    }
    // Seed §4.2: tell the user when the hand leaves the field of view or reaches its edge.
    const bool seen_before = seen_;
    seen_ = seen_ || r_.visible;
    if (seen_before && left_.update(!r_.visible)) warn(f, "glove_left_frame", out);
    if (edge_.update(r_.at_edge && r_.visible)) warn(f, "glove_at_edge", out);
  }

  void annotate(const Frame& f, AppOutput& out) override {
    if (opt_.annotate && !f.color.empty()) draw_glove_annotation(f.color, r_, tracker_, out.annotated);
  }

  nlohmann::json summary() const override {
    return {{"frames", frames_}, {"warnings", warnings_}, {"haptic_effects", haptic_played_.load()}};
  }
  std::vector<const Stage*> stages() const override { return tracker_.stages(); }

  void apply_live_options(const Config& config) override {
    const GloveAppOptions o = glove_app_schema().read(config);  // checks every key first
    tracker_.set_live_options(o.tracker);
    opt_.tracker.min_colors = o.tracker.min_colors;
    opt_.tracker.hold_frames = o.tracker.hold_frames;
    opt_.tracker.hold_margin = o.tracker.hold_margin;
    opt_.warning_frames = o.warning_frames;
    opt_.annotate = o.annotate;
    left_.frames = edge_.frames = o.warning_frames;
  }

 private:
  /// One haptic command -> its ack (thread: the control channel's caller, serialised by it).
  nlohmann::json play(const std::string& line) {
    nlohmann::json ack = {{"ack", "haptic"}};
    try {
      const haptics::Effect e = haptics::parse_haptic_command(line);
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
    return ack;
  }
  void warn(const Frame& f, const char* label, AppOutput& out) {
    Event w = Event::make(EventType::Warning, "glove", f.index, f.timestamp);
    w.label = label;
    if (r_.placement.valid) w.image = r_.placement.center;
    out.events.push_back(std::move(w));
    ++warnings_;
  }

  GloveAppOptions opt_;
  GloveTracker tracker_;
  GloveResult r_;
  static constexpr int kMinUsefulWidth = 64, kMinUsefulHeight = 48;
  Debounced left_, edge_;
  bool seen_ = false, warned_small_ = false;
  int64_t frames_ = 0, warnings_ = 0;
  std::unique_ptr<haptics::HapticPlayer> player_;
  std::atomic<int64_t> haptic_played_{0};
};

}  // namespace

void GloveBlockProtocol::encode(const FrameEvents& f, std::vector<std::string>& lines) {
  char buf[64];
  for (const auto& e : f.events) {
    if (e.type != EventType::Pose || !e.data.contains("identifier") || !e.data.contains("seen")) continue;
    const auto& angles = e.data["identifier"];
    // n colours have n(n-1)/2 pairs, in the order (0,1), (0,2), ..., (1,2), ...
    int n = 0;
    while (static_cast<size_t>(n) * (n - 1) / 2 < angles.size()) ++n;
    std::vector<uint8_t> seen(n, 0);
    for (const auto& c : e.data["seen"])
      if (c.is_number_integer() && c.get<int>() >= 0 && c.get<int>() < n) seen[c.get<int>()] = 1;
    size_t p = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j, ++p) {
        if (!seen[i] || !seen[j] || p >= angles.size()) continue;  // never seen: no line (as the seed)
        if (angles[p].is_number())
          std::snprintf(buf, sizeof buf, "%d %d %.6f", i, j, angles[p].get<double>());
        else
          std::snprintf(buf, sizeof buf, "%d %d %.1f", i, j, kSeedMissingAngle);
        lines.emplace_back(buf);
      }
  }
  lines.emplace_back();  // block terminator, one per frame
}

AppSpec glove_app_spec() {
  AppSpec s;
  s.name = "glove";
  s.summary = "coloured-glove hand pose controller (seed 000)";
  s.default_source = "sim:glove";
  s.create = [](const AppContext& ctx) -> std::unique_ptr<App> {
    return std::make_unique<GloveApp>(glove_app_schema().read(ctx.config), ctx);
  };
  s.options = [] { return glove_app_schema().rows(); };
  s.line_protocol = [] { return std::make_unique<GloveBlockProtocol>(); };
  return s;
}

}  // namespace handsight
