// Seed 004: training, the NTU protocol on sim:depth, the labelled-folder evaluation, the bench.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <set>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/options.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/eval/gestures.hpp"
#include "handsight/eval/rendered_frames.hpp"
#include "handsight/io/sources.hpp"

namespace fs = std::filesystem;

namespace handsight {

namespace {
// Seed 004 §5.2: the four gestures of Table I.
const std::set<std::string> kFour = {"pointing", "number_two", "hi", "ok"};

bool image_ext(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".ppm" || e == ".tif" || e == ".tiff";
}

cv::Point3d p3(const nlohmann::json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }
cv::Point2d p2(const nlohmann::json& a) { return {a[0].get<double>(), a[1].get<double>()}; }

struct Sample {
  std::string label;
  int variation = 0;
  bool hand = false;
  std::vector<float> shape;
  std::vector<HandJoint> joints;
};

Sample sample_of(const GestureFrame& g, const std::string& label) {
  Sample s;
  s.label = label;
  s.hand = g.segment.found;
  s.shape = g.shape;
  s.joints = g.joints;
  return s;
}

void add_to_model(GestureModel& m, const Sample& s) {
  if (!s.hand) return;
  m.add_shape(s.label, s.shape);
  for (const auto& j : s.joints) m.add_profile(j.type.empty() ? "joint" : j.type, s.label, j.features);
}

struct Confusion {
  std::vector<std::string> labels;
  std::map<std::string, std::map<std::string, int>> m;
  int n = 0, right = 0;
  void add(const std::string& truth, const std::string& got) {
    ++m[truth][got.empty() ? "none" : got];
    ++n;
    right += truth == got;
  }
  double accuracy() const { return n ? double(right) / n : 0.0; }
  nlohmann::json json() const {
    std::vector<std::string> cols = labels;
    cols.push_back("none");
    nlohmann::json rows = nlohmann::json::array();
    for (const auto& t : labels) {
      nlohmann::json r = nlohmann::json::array();
      for (const auto& c : cols) {
        auto it = m.find(t);
        r.push_back(it == m.end() || !it->second.count(c) ? 0 : it->second.at(c));
      }
      rows.push_back(r);
    }
    return {{"labels", labels}, {"columns", cols}, {"matrix", rows}};
  }
  nlohmann::json per_label() const {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& t : labels) {
      int n_t = 0, r_t = 0;
      if (auto it = m.find(t); it != m.end())
        for (const auto& [g, c] : it->second) n_t += c, r_t += g == t ? c : 0;
      o[t] = n_t ? double(r_t) / n_t : 0.0;
    }
    return o;
  }
};

/// A simulator source string with frames=N unless it names its own length (the simulator's
/// default length is shorter than the seed's 1,000 cases).
std::string with_frames(std::string source, int64_t n) {
  if (source.rfind("sim:", 0) != 0 || source.find("frames=") != std::string::npos || n <= 0) return source;
  return source + (source.find('?') == std::string::npos ? "?" : "&") + "frames=" + std::to_string(n);
}

/// --model names either a classifier (seed | shape: `eval gestures --model seed` is the seed's
/// two-stage cross-correlation) or a database file from `gestures train`.
bool names_a_classifier(const std::string& model) { return model == "seed" || model == "shape"; }

GestureOptions options_from(const RunOptions& o) {
  Config c;
  for (const auto& [k, v] : o.set)
    if (k != "dataset" && k != "model_db" && k != "protocol") c.set_override(k, v);
  const std::string model = o.get("model_db", "");
  if (names_a_classifier(model)) c.set_override("model", model);
  check_known_keys(c, gestures_schema().rows(), "gestures");  // a misspelt key is an error, as in `run`
  return read_gesture_options(c);
}
}  // namespace

std::string joint_type_from_truth(const nlohmann::json& hand, const cv::Point2d& p, double max_px) {
  if (!hand.is_object() || !hand.contains("keypoints2d") || !hand.contains("keypoints3d")) return "joint";
  const auto& k2 = hand["keypoints2d"];
  const auto& k3 = hand["keypoints3d"];
  if (k2.size() < 21 || k3.size() < 21) return "joint";
  int best = -1;
  double bd = max_px;
  for (int i = 0; i < 21; ++i) {
    const double d = cv::norm(p2(k2[static_cast<size_t>(i)]) - p);
    if (d < bd) bd = d, best = i;
  }
  if (best < 0) return "other";
  if (best == 0) return "wrist";
  const int finger = (best - 1) / 4, k = (best - 1) % 4;  // 0 = base (CMC / MCP) ... 3 = tip
  static const char* names[5] = {"thumb", "index", "middle", "ring", "little"};
  // A finger is stretched when its tip is far from its base compared with its length.
  const int base = 1 + finger * 4;
  double len = 0;
  for (int j = base; j < base + 3; ++j)
    len += cv::norm(p3(k3[static_cast<size_t>(j + 1)]) - p3(k3[static_cast<size_t>(j)]));
  const bool stretched =
      cv::norm(p3(k3[static_cast<size_t>(base + 3)]) - p3(k3[static_cast<size_t>(base)])) > 0.8 * len;
  if (k == 0) return "palm";
  return stretched ? names[finger] : "fist";
}

std::vector<LabelledImage> list_labelled_folder(const std::string& dir) {
  require_dir(dir, "dataset folder");
  std::vector<LabelledImage> out;
  std::vector<fs::path> labels;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) labels.push_back(e.path());
  std::sort(labels.begin(), labels.end());
  for (const auto& l : labels) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(l))
      if (e.is_regular_file() && image_ext(e.path()) && e.path().stem().string().find("_depth") == std::string::npos)
        files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      LabelledImage li{l.filename().string(), f.string(), ""};
      const fs::path d = f.parent_path() / (f.stem().string() + "_depth.png");
      if (fs::exists(d)) li.depth_path = d.string();
      out.push_back(li);
    }
  }
  if (out.empty()) throw InputError("dataset folder '" + dir + "': holds no DIR/<label>/<image> files");
  return out;
}

namespace {
bool read_labelled(const LabelledImage& li, cv::Mat& color, cv::Mat& depth) {
  color = cv::imread(li.color_path, cv::IMREAD_COLOR);
  if (color.empty()) throw InputError("dataset image '" + li.color_path + "': cannot be decoded (corrupt?)");
  depth.release();
  if (!li.depth_path.empty()) {
    depth = cv::imread(li.depth_path, cv::IMREAD_UNCHANGED);
    if (depth.empty() || depth.type() != CV_16UC1)
      throw InputError("dataset depth '" + li.depth_path + "': expected a 16-bit single-channel PNG (mm)");
    if (depth.size() != color.size())
      throw InputError("dataset depth '" + li.depth_path + "': size differs from its colour image");
  }
  return true;
}

/// Every frame of a gesture source, processed without a model, with truth-labelled joints.
std::vector<Sample> process_source(const std::string& source, int64_t frames, const GestureOptions& opt,
                                   bool progress) {
  auto src = open_source(source);
  GestureRecogniser rec(opt);
  std::vector<Sample> out;
  const int64_t total = frames > 0 ? frames : src->info().frame_count;
  Progress p("gestures: frames", total, progress);
  Frame f;
  while ((frames <= 0 || static_cast<int64_t>(out.size()) < frames) && src->read(f)) {
    if (!f.truth.is_object() || !f.truth.contains("gesture_name"))
      throw InputError("gestures: source '" + source + "' has no gesture truth (use sim:depth, or --dataset DIR)");
    const GestureFrame& g = rec.process(f.depth, f.color, nullptr);
    Sample s = sample_of(g, f.truth["gesture_name"].get<std::string>());
    s.variation = f.truth.value("variation", 0);
    const double r = std::max(8.0, 0.2 * std::max(g.segment.box.width, g.segment.box.height));
    for (auto& j : s.joints) j.type = joint_type_from_truth(f.truth["hand"], j.image, r);
    out.push_back(std::move(s));
    p.tick();
    if (total > 0 && f.index + 1 >= total) break;
  }
  p.finish();
  if (out.empty()) throw InputError("gestures: source '" + source + "' gave no frames");
  return out;
}
}  // namespace

nlohmann::json train_gestures(const GestureTrainOptions& o, GestureModel& model) {
  model = GestureModel(o.options.profile);
  int images = 0, hands = 0;
  if (!o.dataset.empty()) {
    const auto list = list_labelled_folder(o.dataset);
    GestureRecogniser rec(o.options);
    Progress p("gestures train", static_cast<int64_t>(list.size()), o.progress);
    cv::Mat color, depth;
    for (const auto& li : list) {
      read_labelled(li, color, depth);
      const GestureFrame& g = rec.process(depth, color, nullptr);
      ++images;
      hands += g.segment.found;
      add_to_model(model, sample_of(g, li.label));
      p.tick();
    }
    p.finish();
  } else {
    const int64_t n = o.frames > 0 ? o.frames : 1000;
    const auto samples =
        process_source(with_frames(o.source.empty() ? "sim:depth" : o.source, n), n, o.options, o.progress);
    for (const auto& s : samples) {
      ++images, hands += s.hand;
      add_to_model(model, s);
    }
  }
  return {{"images", images},
          {"hands", hands},
          {"profiles", model.profiles()},
          {"shapes", model.shapes()},
          {"gestures", model.gestures()}};
}

nlohmann::json run_gestures_eval(const RunOptions& o) {
  GestureOptions opt = options_from(o);
  const std::string dataset = o.get("dataset", "");
  if (!dataset.empty()) {
    const std::string db = o.get("model_db", "");
    if (db.empty() || names_a_classifier(db))
      throw InputError("eval gestures --dataset: needs --model DB (a database from 'handsight gestures train'; the "
                       "classifier is --set model=seed|shape)");
    const GestureModel model = GestureModel::load(db);
    opt.profile = model.profile_options();
    GestureRecogniser rec(opt);
    const auto list = list_labelled_folder(dataset);
    Confusion conf;
    conf.labels = model.gestures();
    std::set<std::string> seen(conf.labels.begin(), conf.labels.end());
    for (const auto& li : list)
      if (seen.insert(li.label).second) conf.labels.push_back(li.label);
    int found = 0;
    Progress p("eval gestures", static_cast<int64_t>(list.size()), o.progress);
    cv::Mat color, depth;
    for (const auto& li : list) {
      read_labelled(li, color, depth);
      const GestureFrame& g = rec.process(depth, color, &model);
      found += g.segment.found;
      conf.add(li.label, g.label);
      p.tick();
    }
    p.finish();
    return {{"images", conf.n},
            {"accuracy", conf.accuracy()},
            {"hand_found_rate", conf.n ? double(found) / conf.n : 0.0},
            {"model", opt.model == GestureModelKind::Seed ? "seed" : "shape"},
            {"per_label", conf.per_label()},
            {"confusion", conf.json()},
            {"profiles", model.profiles()}};
  }
  const std::string protocol = o.get("protocol", "ntu");
  if (protocol != "ntu") throw InputError("eval gestures: --protocol must be 'ntu' (got '" + protocol + "')");
  // Seed 004 §5.2: 10 subjects x 10 gestures x 10 variations; train on variations 1-6 of each
  // subject (0-5 here), test on 7-10. Table I's four gestures: a database of those four only.
  const int64_t n = o.frames > 0 ? o.frames : 1000;
  const std::string source = with_frames(o.source.empty() ? "sim:depth" : o.source, n);
  const auto samples = process_source(source, n, opt, o.progress);
  GestureModel ten(opt.profile), four(opt.profile);
  std::set<std::string> labels;
  for (const auto& s : samples) {
    labels.insert(s.label);
    if (s.variation >= 6) continue;
    add_to_model(ten, s);
    if (kFour.count(s.label)) add_to_model(four, s);
  }
  auto score = [&](const GestureModel& m, bool four_only, GestureModelKind kind, Confusion& c) {
    for (const auto& s : samples) {
      if (s.variation < 6 || (four_only && !kFour.count(s.label))) continue;
      std::string got;
      double sc = 0;
      if (s.hand) {
        if (kind == GestureModelKind::Seed) {
          auto js = s.joints;
          got = m.classify_seed(js, &sc);
        } else {
          got = m.classify_shape(s.shape, opt.knn, &sc);
        }
      }
      c.add(s.label, got);
    }
  };
  Confusion c10, c4, s10, s4;
  c10.labels = s10.labels = std::vector<std::string>(labels.begin(), labels.end());
  for (const auto& l : c10.labels)
    if (kFour.count(l)) c4.labels.push_back(l), s4.labels.push_back(l);
  score(ten, false, opt.model, c10);
  score(four, true, opt.model, c4);
  score(ten, false, GestureModelKind::Seed, s10);
  score(four, true, GestureModelKind::Seed, s4);
  int hands = 0;
  for (const auto& s : samples) hands += s.hand;
  return {{"protocol", "ntu"},
          {"source", source},
          {"model", opt.model == GestureModelKind::Seed ? "seed" : "shape"},
          {"frames", samples.size()},
          {"hand_found_rate", samples.empty() ? 0.0 : double(hands) / samples.size()},
          {"accuracy_four", c4.accuracy()},
          {"accuracy_ten", c10.accuracy()},
          {"per_gesture", c10.per_label()},
          {"confusion", c10.json()},
          {"confusion_four", c4.json()},
          {"profiles", ten.profiles()},
          {"profiles_four", four.profiles()},
          {"seed_model",
           {{"accuracy_four", s4.accuracy()},
            {"accuracy_ten", s10.accuracy()},
            {"per_gesture", s10.per_label()},
            {"confusion", s10.json()}}},
          {"seed_paper", {{"accuracy_four", 0.90}}}};
}

nlohmann::json bench_gestures(const RunOptions& o) {
  GestureOptions opt = options_from(o);
  const std::string source = o.source.empty() ? "sim:depth" : o.source;
  const int n = static_cast<int>(o.frames > 0 ? o.frames : 60);
  std::vector<Frame> frames;
  {
    auto src = open_source(source);
    Frame f;
    while (static_cast<int>(frames.size()) < n && src->read(f)) {
      Frame c = f;
      c.depth = f.depth.clone(), c.color = f.color.clone();
      frames.push_back(c);
    }
  }
  if (frames.empty()) throw InputError("bench gestures: '" + source + "' gave no frames");
  // A database of 7,000 profiles (the seed's has 6,940): the joints of the frames, then jittered
  // copies of them (amplitudes and grey levels +-5 %) until 7,000, duplicates allowed.
  GestureRecogniser rec(opt);
  GestureModel model(opt.profile);
  std::vector<std::vector<profiles::Feature>> pool;
  for (const auto& f : frames) {
    const GestureFrame& g = rec.process(f.depth, f.color, nullptr);
    for (const auto& j : g.joints) pool.push_back(j.features);
    if (g.segment.found) model.add_shape(f.truth.is_object() ? f.truth.value("gesture_name", "hand") : "hand", g.shape);
  }
  if (pool.empty()) throw InputError("bench gestures: no hand joints found on '" + source + "'");
  cv::RNG rng(1234);
  for (size_t i = 0; model.profiles() < 7000; ++i) {
    auto f = pool[i % pool.size()];
    if (i >= pool.size())
      for (auto& x : f) x.amplitude *= 1 + rng.uniform(-0.05, 0.05), x.frequency *= 1 + rng.uniform(-0.05, 0.05);
    model.add_profile("joint", "g" + std::to_string(i % 10), f, 2.0);
  }
  OpenCvOneThread one;
  GestureRecogniser timed(opt);
  size_t k = 0;
  const nlohmann::json per_frame = time_ms(5, std::max(30, n * 2), [&] {
    const Frame& f = frames[k++ % frames.size()];
    timed.process(f.depth, f.color, &model);
  });
  nlohmann::json stages = nlohmann::json::object();
  for (const auto& s : stage_times(timed.stages())) stages[s.name] = {{"median", s.median_ms}, {"p90", s.p90_ms}};
  GestureOptions sopt = opt;
  sopt.model = GestureModelKind::Seed;
  GestureRecogniser seed_rec(sopt);
  k = 0;
  const nlohmann::json seed_frame = time_ms(5, std::max(30, n * 2), [&] {
    const Frame& f = frames[k++ % frames.size()];
    seed_rec.process(f.depth, f.color, &model);
  });
  std::vector<float> wave;
  profiles::synthesize(pool[0], opt.profile, wave);
  double sink = 0;
  const nlohmann::json q = time_ms(10, 200, [&] {
    double s = 0;
    model.query(wave, &s);
    sink += s;
  });
  return {{"source", source},
          {"size",
           {frames[0].depth.empty() ? frames[0].color.cols : frames[0].depth.cols,
            frames[0].depth.empty() ? frames[0].color.rows : frames[0].depth.rows}},
          {"frames", frames.size()},
          {"ms_per_frame", per_frame},
          {"ms_per_frame_seed_model", seed_frame},
          {"stages", stages},
          {"query_ms", q},
          {"profiles", model.profiles()},
          {"threads", 1},
          {"checksum", sink > 0 ? 1 : 0}};
}

AppRunResult run_gestures_demo(const AppSpec& spec, int64_t frames, const std::string& dir, bool progress) {
  AppRunResult r = run_app_to_folder(spec, spec.default_source, frames, dir, Config(), progress);
  RunOptions o;
  o.progress = false;
  const nlohmann::json e = run_gestures_eval(o);
  r.notes.push_back(fmt::format(
      "NTU protocol on sim:depth (seed 004 §5.2, train variations 1-6, test 7-10): Table I's four {:.3f} (paper 0.90), "
      "all ten {:.3f}; the seed's model {:.3f} / {:.3f}; hands found {:.3f}",
      e["accuracy_four"].get<double>(), e["accuracy_ten"].get<double>(), e["seed_model"]["accuracy_four"].get<double>(),
      e["seed_model"]["accuracy_ten"].get<double>(), e["hand_found_rate"].get<double>()));
  const nlohmann::json b = bench_gestures(o);
  r.notes.push_back(fmt::format(
      "bench: {:.2f} ms per 640x480 depth+colour frame (median, one thread), {:.3f} ms per "
      "query against {} profiles",
      b["ms_per_frame"]["median"].get<double>(), b["query_ms"]["median"].get<double>(), b["profiles"].get<size_t>()));
  return r;
}

}  // namespace handsight
