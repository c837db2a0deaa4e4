// `handsight run gestures` (seed 004): the recogniser, the grammar and the events.
#include <fmt/format.h>

#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"

namespace handsight {

namespace {

class GesturesApp final : public App {
 public:
  explicit GesturesApp(const GestureOptions& o)
      : opt_(o),
        rec_(o),
        model_(GestureModel::load(resolve_data_path(o.model_path))),
        grammar_(grammar::load_grammar(resolve_data_path(o.grammar_path))) {
    if (model_.profile_options().samples != o.profile.samples || model_.profile_options().t1 != o.profile.t1)
      throw InputError(
          fmt::format("gestures: the database '{}' holds profiles of {} samples at t1 = {}; the options "
                      "ask for {} at {} (train again, or leave samples / t1 alone)",
                      o.model_path, model_.profile_options().samples, model_.profile_options().t1, o.profile.samples,
                      o.profile.t1));
  }

  void process(const Frame& fr, AppOutput& out) override {
    if (fr.depth.empty() && fr.color.empty()) throw InputError("gestures: the frame has neither depth nor colour");
    const GestureFrame& g = rec_.process(fr.depth, fr.color, &model_);
    ++frames_;
    if (g.segment.found) {
      ++hand_frames_;
      Event e = Event::make(EventType::Pose, "gestures", fr.index, fr.timestamp);
      e.label = g.label;
      e.score = g.score;
      e.image = g.segment.cog_d;
      nlohmann::json joints = nlohmann::json::array();
      for (const auto& j : g.joints)
        joints.push_back(
            {{"type", j.type}, {"location", j.location}, {"image", {j.image.x, j.image.y}}, {"score", j.score}});
      e.data["joints"] = joints;
      e.data["box"] = {g.segment.box.x, g.segment.box.y, g.segment.box.width, g.segment.box.height};
      e.data["model"] = opt_.model == GestureModelKind::Seed ? "seed" : "shape";
      e.data["clusters"] = g.clusters.size();
      if (!g.segment.from_color) e.data["d_min_mm"] = g.segment.d_min, e.data["d_thr_mm"] = g.segment.d_thr;
      out.events.push_back(std::move(e));
    } else {
      Event e = Event::make(EventType::Warning, "gestures", fr.index, fr.timestamp);
      e.label = "no_hand";
      e.data["d_min_mm"] = g.segment.d_min;
      e.data["largest_blob_px"] = g.segment.largest_pixels;
      out.events.push_back(std::move(e));
    }
    for (const auto& h : grammar_.update(observation_of(g), fr.index, fr.timestamp)) out.events.push_back(event(h));
    last_frame_ = fr.index, last_t_ = fr.timestamp;
    if (opt_.annotate) rec_.draw(fr.depth, fr.color, out.annotated);
  }

  void finish(AppOutput& out) override {
    for (const auto& h : grammar_.finish()) out.events.push_back(event(h));
  }

  nlohmann::json summary() const override {
    return {{"frames", frames_},
            {"hand_frames", hand_frames_},
            {"gestures", gestures_},
            {"dynamic_gestures", dynamic_},
            {"profiles", model_.profiles()}};
  }
  std::vector<const Stage*> stages() const override { return rec_.stages(); }

 private:
  Event event(const grammar::GestureHit& h) {
    Event e = Event::make(EventType::Gesture, "gestures", h.end_frame, h.end_t);
    e.label = h.name;
    e.data["begin_t"] = h.begin_t;
    e.data["end_t"] = h.end_t;
    e.data["begin_frame"] = h.begin_frame;
    e.data["end_frame"] = h.end_frame;
    e.data["dynamic"] = h.dynamic;
    ++gestures_;
    dynamic_ += h.dynamic;
    return e;
  }

  GestureOptions opt_;
  GestureRecogniser rec_;
  GestureModel model_;
  grammar::GrammarRunner grammar_;
  int64_t frames_ = 0, hand_frames_ = 0, gestures_ = 0, dynamic_ = 0, last_frame_ = 0;
  double last_t_ = 0;
};

}  // namespace

AppSpec gestures_app_spec() {
  AppSpec s;
  s.name = "gestures";
  s.summary = "depth + colour gesture recognition by signal cross-correlation (seed 004)";
  s.default_source = "sim:depth?motion=1";
  s.demo_frames = 240;
  s.create = [](const AppContext& ctx) -> std::unique_ptr<App> {
    return std::make_unique<GesturesApp>(read_gesture_options(ctx.config));
  };
  s.options = [] { return gestures_schema().rows(); };
  return s;
}

}  // namespace handsight
