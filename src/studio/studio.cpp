// `handsight studio`: the protocol between the pages and the running app (studio.hpp).
#include "handsight/studio/studio.hpp"

#include <optional>

#include <opencv2/imgcodecs.hpp>
#include <spdlog/spdlog.h>

#include "handsight/geometry/chessboard.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/apps/registry.hpp"
#include "handsight/core/error.hpp"
#include "handsight/eval/desk.hpp"
#include "tools.hpp"

namespace handsight::studio {
namespace {
nlohmann::json error_reply(const std::string& why) { return {{"type", "reply"}, {"ok", false}, {"error", why}}; }

std::string str(const nlohmann::json& c, const char* key, const std::string& fallback = "") {
  if (!c.contains(key)) return fallback;
  if (!c[key].is_string()) throw InputError(std::string("'") + key + "' must be a string");
  return c[key].get<std::string>();
}

/// A JSON value as the text --set takes (strings as they are, numbers and bools printed).
std::string option_text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
  if (v.is_number()) return fmt::format("{}", v.get<double>());
  throw InputError("an option's value must be a string, number or true/false");
}

nlohmann::json control_json(const SourceControl& c) {
  return {{"name", c.name}, {"label", c.label}, {"kind", c.kind_name()}, {"min", c.min},   {"max", c.max},
          {"step", c.step}, {"value", c.value}, {"default", c.default_value},      {"unit", c.unit}};
}
}  // namespace

Studio::Studio(StudioOptions options) : opt_(std::move(options)) {
  tools_ = std::make_unique<StudioTools>(opt_.out_dir);
  add_commands();
  PipelineHost::Observer obs;
  obs.on_events = [this](const FrameEvents& f) {
    tools_->observe(f);
    if (f.events.empty() || !server_) return;
    nlohmann::json events = nlohmann::json::array();
    for (const auto& e : f.events) events.push_back(to_json(e));
    server_->broadcast_text(nlohmann::json{{"type", "events"}, {"frame", f.frame}, {"events", events}}.dump());
  };
  obs.on_stats = [this](const nlohmann::json& s) {
    if (server_) server_->broadcast_text(s.dump());
  };
  obs.on_status = [this](const nlohmann::json& s) {
    {
      std::lock_guard<std::mutex> lock(status_m_);
      status_ = s;
    }
    publish({{"type", "status"}, {"status", s}});
  };
  obs.prepare = [this](RunChoice& c) { tools_->prepare(c); };
  host_ = std::make_unique<PipelineHost>(std::move(obs));
  // The server first, so the pipeline's first status and frames find it.
  server_ = std::make_unique<Server>(opt_.server, *this);
  try {
    host_->start(opt_.run);
  } catch (...) {
    server_->stop();
    throw;
  }
  encoder_ = std::thread(&Studio::encode_loop, this);
  worker_ = std::thread(&Studio::command_loop, this);
}

Studio::~Studio() { stop(); }

void Studio::stop() {
  if (stopping_.exchange(true)) return;
  queue_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (encoder_.joinable()) encoder_.join();
  if (server_) server_->stop();
  host_->stop();
}

void Studio::publish(const nlohmann::json& message) {
  if (server_) server_->broadcast_text(message.dump());
}

void Studio::encode_loop() {
  // The latest-frame slot decouples the pipeline from the browsers: this thread encodes the
  // newest frame when there is someone to send it to, and skips the frames it had no time for.
  uint64_t seen = 0;
  std::vector<uint8_t> jpeg;
  while (!stopping_) {
    StudioFrame f;
    if (!host_->frames().wait_newer(seen, f, stopping_)) continue;
    seen = f.seq;
    if (!server_ || server_->clients() == 0 || f.shown.empty()) continue;
    cv::imencode(".jpg", f.shown, jpeg, {cv::IMWRITE_JPEG_QUALITY, opt_.jpeg_quality});
    server_->broadcast_frame(std::make_shared<const std::string>(jpeg.begin(), jpeg.end()));
  }
}

void Studio::command_loop() {
  while (true) {
    std::function<void()> job;
    {
      std::unique_lock<std::mutex> lock(queue_m_);
      queue_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    job();
  }
}

void Studio::on_open(const std::shared_ptr<Peer>& peer) { peer->send_text(hello().dump()); }

void Studio::on_text(const std::shared_ptr<Peer>& peer, const std::string& text) {
  // Cancelling only sets a flag the running calibration (a queued command) checks: at once.
  const nlohmann::json quick = nlohmann::json::parse(text, nullptr, false);
  if (quick.is_object() && quick.contains("cmd") && quick["cmd"] == "cancel_calibration") {
    peer->send_text(execute(text).dump());
    return;
  }
  std::lock_guard<std::mutex> lock(queue_m_);
  if (queue_.size() >= opt_.max_queued_commands) {
    peer->send_text(error_reply("busy: too many commands waiting; try again").dump());
    return;
  }
  queue_.push_back([this, peer, text] { peer->send_text(execute(text).dump()); });
  queue_cv_.notify_one();
}

nlohmann::json Studio::execute(const std::string& text) {
  nlohmann::json cmd;
  try {
    cmd = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return error_reply("not JSON: send one JSON object {\"cmd\": NAME, ...}");
  }
  if (!cmd.is_object()) return error_reply("a command is a JSON object {\"cmd\": NAME, ...}");
  nlohmann::json reply;
  const nlohmann::json id = cmd.contains("id") ? cmd["id"] : nlohmann::json(nullptr);
  const auto name_it = cmd.find("cmd");
  if (name_it == cmd.end() || !name_it->is_string()) {
    reply = error_reply("no \"cmd\" (a string) in the command");
  } else {
    const std::string name = name_it->get<std::string>();
    const auto c = commands_.find(name);
    if (c == commands_.end()) {
      std::string known;
      for (const auto& [k, v] : commands_) known += (known.empty() ? "" : ", ") + k;
      reply = error_reply("unknown command '" + name + "' (commands: " + known + ")");
    } else {
      try {
        reply = c->second(cmd);
        reply["type"] = "reply";
        if (!reply.contains("ok")) reply["ok"] = true;
      } catch (const std::exception& e) {
        reply = error_reply(e.what());
      }
    }
    reply["cmd"] = name;
  }
  reply["id"] = id;
  return reply;
}

nlohmann::json Studio::options_json() const {
  const AppSpec* spec = host_->spec();
  const RunChoice run = host_->choice();
  nlohmann::json rows = nlohmann::json::array();
  if (spec && spec->options)
    for (const auto& r : spec->options()) {
      nlohmann::json j = r.to_json();
      const auto it = run.overrides.find(r.key);
      j["current"] = it != run.overrides.end() ? it->second : r.value;
      j["changed"] = it != run.overrides.end();
      rows.push_back(std::move(j));
    }
  return {{"app", run.app}, {"options", rows}};
}

nlohmann::json Studio::hello() const {
  nlohmann::json apps = nlohmann::json::array();
  for (const auto& a : app_specs())
    apps.push_back(
        {{"name", a.name}, {"summary", a.summary}, {"default_source", a.default_source}, {"built", bool(a.create)}});
  const RunChoice run = host_->choice();
  nlohmann::json status;
  {
    std::lock_guard<std::mutex> lock(status_m_);
    status = status_;
  }
  return {{"type", "hello"},
          {"app", run.app},
          {"source", run.source},
          {"status", status},
          {"apps", apps},
          {"stages", host_->stage_names()},
          {"stage", host_->shown_stage()},
          {"commands", [&] {
             nlohmann::json c = nlohmann::json::array();
             for (const auto& [k, v] : commands_) c.push_back(k);
             return c;
           }()},
          {"out_dir", opt_.out_dir.string()}};
}

void Studio::add_commands() {
  auto restart = [this](RunChoice next) {
    host_->start(next);
    const nlohmann::json h = hello();
    publish(h);  // every page learns the new app, source and stages
    return nlohmann::json{{"app", next.app}, {"source", next.source}};
  };
  commands_["hello"] = [this](const nlohmann::json&) { return hello(); };
  commands_["options"] = [this](const nlohmann::json&) { return options_json(); };
  commands_["set"] = [this, restart](const nlohmann::json& c) {
    // Options are read when an app is made (typed, range-checked): a change of keys the table
    // marks live goes to the running app (it takes them before its next frame); any other key
    // makes the app anew on the same source. A refused value leaves the running app as it was.
    if (!c.contains("values") || !c["values"].is_object() || c["values"].empty())
      throw InputError("set needs \"values\": {KEY: VALUE, ...} (null = back to the default)");
    std::map<std::string, std::optional<std::string>> changes;
    for (auto it = c["values"].begin(); it != c["values"].end(); ++it)
      changes[it.key()] = it.value().is_null() ? std::nullopt : std::optional<std::string>(option_text(it.value()));
    const AppSpec* spec = host_->spec();
    const std::vector<OptionInfo> rows = spec && spec->options ? spec->options() : std::vector<OptionInfo>{};
    const bool all_live = spec && std::all_of(changes.begin(), changes.end(), [&](const auto& ch) {
      return std::any_of(rows.begin(), rows.end(), [&](const OptionInfo& r) { return r.key == ch.first && r.live; });
    });
    nlohmann::json keys = nlohmann::json::array();
    for (const auto& [k, v] : changes) keys.push_back(k);
    nlohmann::json r;
    if (all_live) {
      host_->apply_live(changes);
      r = {{"app", host_->choice().app}, {"source", host_->choice().source}, {"applied", "live"}};
    } else {
      RunChoice next = host_->choice();
      for (const auto& [k, v] : changes) {
        if (v)
          next.overrides[k] = *v;
        else
          next.overrides.erase(k);
      }
      r = restart(next);
      r["applied"] = "restarted";
    }
    r["keys"] = keys;
    r["options"] = options_json()["options"];
    return r;
  };
  commands_["camera_controls"] = [this](const nlohmann::json&) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& ctl : host_->camera_controls()) list.push_back(control_json(ctl));
    return nlohmann::json{{"source", host_->choice().source}, {"controls", list}, {"set", host_->camera_settings()}};
  };
  commands_["set_camera_control"] = [this](const nlohmann::json& c) {
    // Taken by the running source from its next frame (no restart); remembered for the source.
    const std::string name = str(c, "name");
    if (name.empty()) throw InputError("set_camera_control needs \"name\" (a control camera_controls lists)");
    if (!c.contains("value") || !(c["value"].is_number() || c["value"].is_boolean()))
      throw InputError("set_camera_control needs \"value\": a number (a toggle: true/false or 1/0)");
    const double value = c["value"].is_boolean() ? (c["value"].get<bool>() ? 1.0 : 0.0) : c["value"].get<double>();
    const double held = host_->set_camera_control(name, value);
    nlohmann::json list = nlohmann::json::array();
    for (const auto& ctl : host_->camera_controls()) list.push_back(control_json(ctl));
    return nlohmann::json{{"name", name}, {"value", held}, {"controls", list}};
  };
  commands_["save_settings"] = [this](const nlohmann::json& c) {
    const AppSpec* spec = host_->spec();
    const RunChoice run = host_->choice();
    return tools_->save_settings(str(c, "name", run.app + "-settings"), run,
                                 spec && spec->options ? spec->options() : std::vector<OptionInfo>{},
                                 host_->camera_settings());
  };
  commands_["switch"] = [this, restart](const nlohmann::json& c) {
    // Another app starts with its own defaults; the same app keeps its options.
    RunChoice next = host_->choice();
    const std::string app = str(c, "app", next.app);
    if (app != next.app) {
      next = RunChoice{};
      next.app = app;
    }
    if (c.contains("source")) next.source = str(c, "source");
    return restart(next);
  };
  commands_["stage"] = [this](const nlohmann::json& c) {
    host_->show_stage(str(c, "name"));
    return nlohmann::json{{"stage", host_->shown_stage()}, {"stages", host_->stage_names()}};
  };
  commands_["control"] = [this](const nlohmann::json& c) {
    // The app's own commands (the glove's haptics, the board's switches): its control channel.
    if (!c.contains("line") || !c["line"].is_object()) throw InputError("control needs \"line\": {...}");
    return nlohmann::json{{"reply", nlohmann::json::parse(host_->control(c["line"].dump()))}};
  };
  commands_["capture"] = [this](const nlohmann::json&) {
    return tools_->capture(host_->frames().latest(), host_->choice().app);
  };
  commands_["freeze"] = [this](const nlohmann::json&) { return tools_->freeze(host_->frames().latest()); };
  commands_["palette_sample"] = [this](const nlohmann::json& c) {
    const auto& b = c.value("box", nlohmann::json());
    if (!b.is_array() || b.size() != 4 || !std::all_of(b.begin(), b.end(), [](auto& v) { return v.is_number(); }))
      throw InputError("palette_sample needs \"box\": [x, y, w, h] (pixels of the frozen frame)");
    const cv::Rect box(b[0].get<int>(), b[1].get<int>(), b[2].get<int>(), b[3].get<int>());
    return tools_->palette_sample(box, str(c, "name"));
  };
  commands_["palette_load"] = [this](const nlohmann::json& c) {
    // "current": the running glove's palette file; "": start empty.
    std::string which = str(c, "from", "");
    if (which == "current") {
      const RunChoice run = host_->choice();
      const auto it = run.overrides.find("palette");
      which = glove_resolve_path(it != run.overrides.end() ? it->second : kDefaultGlovePalette);
    } else if (!which.empty()) {
      which = (tools_->out_dir() / (safe_file_name(which) + ".yaml")).string();
    }
    return tools_->palette_load(which);
  };
  commands_["palette_remove"] = [this](const nlohmann::json& c) { return tools_->palette_remove(str(c, "name")); };
  commands_["palette_save"] = [this, restart](const nlohmann::json& c) {
    nlohmann::json r = tools_->palette_save(str(c, "name", "palette"));
    if (c.value("apply", false)) {
      RunChoice next = host_->choice();
      if (next.app != "glove") throw InputError("the palette is the glove's: switch to the glove app to apply it");
      next.overrides["palette"] = r["path"].get<std::string>();
      restart(next);
      r["applied"] = true;
    }
    return r;
  };
  commands_["record"] = [this, restart](const nlohmann::json& c) {
    // A take is one run with the app's `record` option set: stopping makes the app anew without
    // it, and the take's run ends as at the source's end (the app writes the file in finish()).
    RunChoice next = host_->choice();
    const AppSpec* spec = host_->spec();
    bool records = false;
    if (spec && spec->options)
      for (const auto& row : spec->options()) records = records || row.key == "record";
    if (!records) throw InputError("app '" + next.app + "' does not record (no `record` option)");
    nlohmann::json r;
    if (c.value("stop", false)) {
      r["stopped"] = next.overrides.count("record") ? next.overrides["record"] : "";
      next.overrides.erase("record");
    } else {
      const std::string path = (tools_->out_dir() / (safe_file_name(str(c, "name", "take")) + ".bvh")).string();
      next.overrides["record"] = path;
      r["path"] = path;
    }
    restart(next);
    return r;
  };
  commands_["stereo_reset"] = [this](const nlohmann::json& c) {
    return tools_->stereo_reset(
        geometry::BoardSpec::parse(str(c, "board", "9x6"), c.contains("square_mm") ? c["square_mm"].get<double>() : 25.0));
  };
  commands_["stereo_capture"] = [this](const nlohmann::json&) { return tools_->stereo_capture(host_->frames().latest()); };
  commands_["stereo_calibrate"] = [this](const nlohmann::json&) { return tools_->stereo_calibrate(); };
  commands_["disparity"] = [this](const nlohmann::json& c) {
    std::map<std::string, std::string> params;
    if (c.contains("params")) {
      if (!c["params"].is_object()) throw InputError("disparity \"params\" is {KEY: VALUE} (DisparityParams keys)");
      for (auto it = c["params"].begin(); it != c["params"].end(); ++it) params[it.key()] = option_text(it.value());
    }
    return tools_->disparity(host_->frames().latest(), host_->source_calibration(), params);
  };
  commands_["disparity_save"] = [this](const nlohmann::json& c) {
    std::map<std::string, std::string> params;
    if (!c.contains("params") || !c["params"].is_object())
      throw InputError("disparity_save needs \"params\": {KEY: VALUE} (DisparityParams keys)");
    for (auto it = c["params"].begin(); it != c["params"].end(); ++it) params[it.key()] = option_text(it.value());
    return tools_->disparity_save(host_->source_calibration(), params, str(c, "name", "stereo"));
  };
  // The screen and corner calibrations run on a source of their own; a camera the running app
  // holds is freed for the run (the app starts again after it, as it was).
  auto calibrate = [this, restart](const nlohmann::json& c, const std::function<nlohmann::json(const std::string&)>& run) {
    const RunChoice prev = host_->choice();
    const std::string source = str(c, "source", prev.source);
    if (source.empty()) throw InputError("give \"source\" (e.g. sim:desk?circles=1)");
    const SourceSpec spec = SourceSpec::parse(source);
    const bool frees = source == prev.source && spec.scheme != "sim" && spec.scheme != "file";
    if (!frees) return run(source);
    host_->stop();
    nlohmann::json r;
    try {
      r = run(source);
    } catch (...) {
      restart(prev);
      throw;
    }
    restart(prev);
    return r;
  };
  auto progress = [this](const nlohmann::json& p) {
    nlohmann::json m = p;
    m["type"] = "calibration";
    publish(m);
  };
  // A run ends early when cancel_calibration sets the flag (checked before every frame): the
  // reply then says "cancelled" and nothing is written.
  auto cancellable = [this](const char* kind, const std::function<nlohmann::json()>& run) {
    calibration_cancel_ = false;
    {
      std::lock_guard<std::mutex> lock(calibration_m_);
      calibrating_ = kind;
    }
    nlohmann::json r;
    try {
      r = run();
      r["status"] = "done";
    } catch (const Cancelled& e) {
      r = {{"status", "cancelled"}, {"cancelled", true}, {"written", false}, {"message", e.what()}};
    } catch (...) {
      std::lock_guard<std::mutex> lock(calibration_m_);
      calibrating_.clear();
      throw;
    }
    std::lock_guard<std::mutex> lock(calibration_m_);
    calibrating_.clear();
    return r;
  };
  commands_["calibrate_screen"] = [this, calibrate, progress, cancellable](const nlohmann::json& c) {
    const std::string name = str(c, "name", "screen");
    return cancellable("screen", [&] {
      return calibrate(c, [&](const std::string& source) {
        return tools_->calibrate_screen(source, name, progress, &calibration_cancel_);
      });
    });
  };
  commands_["calibrate_corners"] = [this, calibrate, progress, cancellable](const nlohmann::json& c) {
    const std::string name = str(c, "name", "corners"), mode = str(c, "mode", "mono");
    return cancellable("corners", [&] {
      return calibrate(c, [&](const std::string& source) {
        return tools_->calibrate_corners(source, name, mode, progress, &calibration_cancel_);
      });
    });
  };
  commands_["cancel_calibration"] = [this](const nlohmann::json&) {
    // Answered at once, beside the queue (on_text): the running calibration is the command
    // the queue is waiting for.
    std::lock_guard<std::mutex> lock(calibration_m_);
    if (calibrating_.empty()) throw InputError("no calibration is running");
    calibration_cancel_ = true;
    return nlohmann::json{{"cancelling", calibrating_}};
  };
  commands_["poses"] = [](const nlohmann::json&) { return StudioTools::poses(); };
  commands_["library_capture"] = [this](const nlohmann::json& c) {
    const RunChoice run = host_->choice();
    if (run.app != "glove") throw InputError("Capture needs the glove app running (switch app to glove)");
    cv::Vec3d rot(0, 0, 0);
    if (c.contains("rotation")) {
      const auto& r = c["rotation"];
      if (!r.is_array() || r.size() != 3) throw InputError("rotation is [rx, ry, rz] in degrees");
      for (int i = 0; i < 3; ++i) rot[i] = r[i].get<double>();
    }
    const auto it = run.overrides.find("palette");
    const Palette pal = load_glove_palette(it != run.overrides.end() ? it->second : kDefaultGlovePalette);
    std::vector<std::string> names;
    for (const auto& col : pal.colors) names.push_back(col.name);
    return tools_->library_capture(str(c, "library", "library"), str(c, "pose"), rot, names);
  };
  commands_["graph_demo"] = [this, restart](const nlohmann::json&) {
    // The demo's scene: the simulated hand taps the graph's first node and drags it.
    const DeskGraphDemo d = prepare_desk_graph_demo("sim:desk", (tools_->out_dir() / "graph").string());
    RunChoice next;
    next.app = "desk";
    next.source = d.source;
    next.calibration = d.screen_file;
    next.overrides = {{"graph", d.graph_file},
                      {"graph_out", (tools_->out_dir() / "graph" / "layout.json").string()},
                      {"graph_events", "true"}};
    nlohmann::json r = restart(next);
    r["drag"] = {{"node", d.node}, {"from", {d.from.x, d.from.y}}, {"to", {d.to.x, d.to.y}}};
    return r;
  };
}

}  // namespace handsight::studio
