// Evaluation and bench of the board app (seed 002 §3: error rates, distance error, response
// times). See board_eval.hpp.
#include "board_eval.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "board_seed.hpp"
#include "handsight/apps/board/board.hpp"
#include "handsight/core/config.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/options.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/core/stats.hpp"
#include "handsight/eval/rendered_frames.hpp"
#include "handsight/geometry/triangulation.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/output/pointer.hpp"
#include <filesystem>

namespace handsight {

namespace {

std::string with_option(const std::string& spec, const std::string& kv) {
  return spec + (spec.find('?') == std::string::npos ? "?" : "&") + kv;
}

BoardAppOptions board_options(const RunOptions& opt, std::initializer_list<const char*> own) {
  Config c;
  for (const auto& [k, v] : opt.set) {
    bool mine = false;
    for (const char* o : own) mine = mine || k == o;
    if (!mine) c.set_override(k, v);
  }
  check_known_keys(c, board_app_schema().rows(), "board");  // a misspelt key is an error, as in `run`
  return board_app_schema().read(c);
}

std::vector<cv::Point2d> json_points(const nlohmann::json& a) {
  std::vector<cv::Point2d> p;
  for (const auto& q : a) p.emplace_back(q[0].get<double>(), q[1].get<double>());
  return p;
}

// ------------------------------------------------------------------ photos

struct PhotoScore {
  int images = 0, detected = 0, correct = 0;
  std::vector<std::vector<int>> confusion = std::vector<std::vector<int>>(10, std::vector<int>(11, 0));
  nlohmann::json json(bool full) const {
    nlohmann::json j = {{"images", images},
                        {"hand_detected_rate", images ? double(detected) / images : 0.0},
                        {"accuracy", images ? double(correct) / images : 0.0}};
    if (full) j["confusion"] = confusion;
    return j;
  }
};

nlohmann::json eval_photos(const RunOptions& opt) {
  const std::string dir = opt.get("dataset", "");
  BoardAppOptions bo = board_options(opt, {"dataset", "fold", "folds", "seed_model"});
  const int fold = std::stoi(opt.get("fold", "-1")), folds = std::stoi(opt.get("folds", "5"));
  const auto skin = load_board_skin(bo);
  const auto ours = load_board_models(bo);
  BoardAppOptions so = bo;
  so.model = opt.get("seed_model", "seed");
  const auto seed = load_board_models(so);
  auto images = board::list_digit_dataset(dir);
  if (fold >= 0) {
    std::vector<board::DatasetImage> keep;
    for (auto& im : images)
      if (board::held_out(im, folds, fold)) keep.push_back(im);
    images.swap(keep);
    if (images.empty()) throw InputError(fmt::format("eval board: fold {} of {} holds no photos of '{}'", fold, folds, dir));
  }
  PhotoScore a, b;
  Progress p("photos", static_cast<int64_t>(images.size()), opt.progress);
  for (const auto& im : images) {
    p.tick();
    const cv::Mat img = cv::imread(im.path, cv::IMREAD_COLOR);
    if (img.empty()) throw InputError("eval board: cannot read image '" + im.path + "'");
    const auto r = board::photo_region(img, *skin, std::max(1, img.cols * img.rows / 25));
    for (int k = 0; k < 2; ++k) {
      const board::Models& m = k == 0 ? *ours : *seed;
      PhotoScore& s = k == 0 ? a : b;
      ++s.images;
      int predicted = 10;  // column 10: no hand detected
      if (r) {
        const auto f = m.features(*r);
        if (m.hand_score(f) >= bo.hand_threshold) {
          ++s.detected;
          predicted = m.digit(f);
        }
      }
      s.correct += predicted == im.digit;
      ++s.confusion[static_cast<size_t>(im.digit)][static_cast<size_t>(predicted)];
    }
  }
  p.finish();
  nlohmann::json j = a.json(true);
  j["seed_model"] = b.json(true);
  j["dataset"] = dir;
  j["fold"] = fold;
  j["confusion_columns"] = "predicted digit 0..9, then 'no hand detected'; rows: true digit 0..9";
  j["model"] = bo.model;
  return j;
}

// ------------------------------------------------------------------ simulator

struct SimSetup {
  geometry::CornerCalibration corners;
  std::optional<StereoRig> rig;
};

cv::Vec4d plane_through(const std::vector<cv::Point3d>& p) {
  cv::Mat A(static_cast<int>(p.size()), 3, CV_64F);
  cv::Point3d c(0, 0, 0);
  for (const auto& q : p) c += q;
  c *= 1.0 / double(p.size());
  for (size_t i = 0; i < p.size(); ++i)
    A.at<double>(int(i), 0) = p[i].x - c.x, A.at<double>(int(i), 1) = p[i].y - c.y, A.at<double>(int(i), 2) = p[i].z - c.z;
  cv::SVD svd(A, cv::SVD::FULL_UV);
  const cv::Vec3d n(svd.vt.at<double>(2, 0), svd.vt.at<double>(2, 1), svd.vt.at<double>(2, 2));
  return {n[0], n[1], n[2], -n.dot(cv::Vec3d(c.x, c.y, c.z))};
}

// The corner calibration the simulator's user makes (calibrate corners on sim:board).
SimSetup sim_setup(Source& src, const Frame& first) {
  SimSetup s;
  const auto& t = first.truth;
  if (!t.is_object() || !t.contains("corners")) throw InputError("eval board: the source is not sim:board (no truth corners)");
  const cv::Size ss(t["screen_size"][0].get<int>(), t["screen_size"][1].get<int>());
  s.corners = geometry::CornerCalibration::solve(first.color.size(), ss, json_points(t["corners"]),
                                                 geometry::CornerCalibration::screen_corners(ss));
  if (!first.right.empty()) {
    s.rig = StereoRig::read(src.info().calibration, "sim:board");
    const geometry::RigTriangulator tri(*s.rig);
    const auto l = json_points(t["corners"]), r = json_points(t["corners_right"]);
    std::vector<cv::Point3d> pts;
    for (size_t i = 0; i < l.size(); ++i) pts.push_back(tri.midpoint(l[i], r[i]));
    s.corners.plane = plane_through(pts);
  }
  return s;
}

struct Click {
  int64_t begin, end;
  std::string kind;
  bool matched = false;
};

nlohmann::json eval_sim(const RunOptions& opt) {
  const std::string source = opt.source.empty() ? "sim:board" : opt.source;
  const SourceSpec spec = SourceSpec::parse(source);
  const std::string variant = spec.option("variant", "mono");
  BoardAppOptions bo = board_options(opt, {});
  bo.mode = variant == "stereo" ? BoardMode::Stereo : variant == "ir" ? BoardMode::Ir : BoardMode::Mono;
  const int64_t frames = opt.frames > 0 ? opt.frames : 600;
  auto src = open_source(with_option(source, fmt::format("frames={}&seed={}{}", frames, opt.seed,
                                                         variant == "ir" ? "" : "&mask=1")));
  Frame f;
  if (!src->read(f)) throw InputError("eval board: '" + source + "' gave no frames");
  SimSetup setup = sim_setup(*src, f);
  std::shared_ptr<const SkinLut> skin;
  std::shared_ptr<const board::Models> models;
  if (bo.mode != BoardMode::Ir) skin = load_board_skin(bo), models = load_board_models(bo);
  BoardTracker tracker(bo, setup.corners, setup.rig, skin, models);

  double skin_wrong = 0, skin_total = 0;
  std::vector<double> cursor, cursor_touch, dist_ratio, plane_err;
  int64_t led_visible = 0, led_found = 0, hand_frames = 0, hand_found = 0, away_frames = 0, away_found = 0;
  std::vector<Click> truth_clicks;
  std::vector<std::pair<int64_t, std::string>> predicted;
  std::string prev_gesture = "none", prev_switch = "none";
  Progress p("board", frames, opt.progress);
  cv::Mat truth_mask;
  do {
    p.tick();
    const auto& t = f.truth;
    const BoardResult& r = tracker.process(f.color, f.right);
    const bool present = t["hand"].is_object();
    const std::string g = t.value("gesture", std::string("none"));
    const bool touching = present && t["hand"].value("touching", false);
    // Truth clicks: each left/right-click gesture segment (stereo: only those made with the hand
    // on the wall; a fist's curled fingertip is off it, so the sim says so per segment).
    const bool at_wall = present && t["hand"].value("at_wall", touching);
    if (g != prev_gesture && (g == "left_click" || g == "right_click") && (bo.mode != BoardMode::Stereo || at_wall))
      truth_clicks.push_back({f.index, f.index, g});
    if (!truth_clicks.empty() && g == truth_clicks.back().kind && truth_clicks.back().end == f.index - 1)
      truth_clicks.back().end = f.index;
    prev_gesture = g;
    if (r.action_changed && (r.action == board::Action::LeftClick || r.action == board::Action::RightClick) &&
        r.touching && r.hand)
      predicted.emplace_back(f.index, to_string(r.action));
    if (bo.mode == BoardMode::Ir) {
      // IR clicks come from the glove's switches (here the simulator's, as `--switches sim`):
      // a switch pressed while the LED is found clicks.
      const std::string sw = t["led"].value("switch", std::string("none"));
      if (sw != prev_switch && sw != "none" && r.hand) predicted.emplace_back(f.index, sw + "_click");
      prev_switch = sw;
    }
    if (bo.mode != BoardMode::Ir) {
      truth_mask = cv::Mat::zeros(f.color.size(), CV_8UC1);
      for (const auto& run : t["skin_runs"])
        truth_mask.row(run[0].get<int>()).colRange(run[1].get<int>(), run[2].get<int>()).setTo(255);
      cv::Mat ours = cv::Mat::zeros(f.color.size(), CV_8UC1);
      const cv::Mat& m = tracker.skin_mask(0);
      // The tracker looks inside the calibrated picture only; elsewhere it calls nothing skin.
      if (!m.empty()) {
        const cv::Rect b = tracker.roi();
        cv::Mat full;
        cv::resize(m, full, b.size(), 0, 0, cv::INTER_NEAREST);
        full.copyTo(ours(b));
      }
      cv::Mat diff;
      cv::bitwise_xor(ours, truth_mask, diff);
      skin_wrong += cv::countNonZero(diff);
      skin_total += static_cast<double>(diff.total());
    }
    if (!present) ++away_frames, away_found += r.hand;
    if (present) {
      ++hand_frames;
      const bool seen = bo.mode == BoardMode::Ir ? t["led"].value("visible", false) : true;
      if (bo.mode == BoardMode::Ir && seen) {
        ++led_visible;
        const auto& li = t["led"]["image"];
        if (r.hand && std::hypot(r.image.x - li[0].get<double>(), r.image.y - li[1].get<double>()) < 4) ++led_found;
      }
      if (r.hand) ++hand_found;
      const auto& ts = t["hand"]["screen"];
      const cv::Point2d truth_screen(ts[0].get<double>(), ts[1].get<double>());
      if (r.hand && g == "move") {
        const double e = cv::norm(r.screen - truth_screen);
        cursor.push_back(e);
        if (touching) cursor_touch.push_back(e);
      }
      if (r.world) {
        const auto& w = t["hand"]["fingertip3d"];
        const cv::Point3d X(w[0].get<double>(), w[1].get<double>(), w[2].get<double>());
        dist_ratio.push_back(std::abs(r.world->z - X.z) / X.z);
        plane_err.push_back(std::abs(*r.distance_mm - std::abs(t["hand"].value("distance_mm", 0.0))));
      }
    }
  } while (src->read(f));
  p.finish();
  // A predicted click matches an unmatched truth click of its kind whose segment (plus the
  // debounce delay and 10 frames) contains it.
  int matched = 0;
  for (const auto& [i, kind] : predicted) {
    for (auto& c : truth_clicks) {
      if (c.matched || c.kind != kind || i < c.begin || i > c.end + bo.debounce_frames + 10) continue;
      c.matched = true;
      ++matched;
      break;
    }
  }
  auto stats = [](const std::vector<double>& v) {
    return nlohmann::json{{"median", v.empty() ? 0.0 : median(v)}, {"p90", v.empty() ? 0.0 : quantile(v, 0.9)},
                          {"n", v.size()}};
  };
  nlohmann::json j = {{"source", source},
                      {"variant", variant},
                      {"frames", frames},
                      {"model", bo.model},
                      {"hand_found_ratio", hand_frames ? double(hand_found) / double(hand_frames) : 0.0},
                      // A hand (or LED) reported while the simulator's hand is away.
                      {"false_hand_ratio", away_frames ? double(away_found) / double(away_frames) : 0.0},
                      {"away_frames", away_frames},
                      {"cursor_error_px", stats(cursor)},
                      {"cursor_error_px_touching", stats(cursor_touch)},
                      {"clicks_truth", truth_clicks.size()},
                      {"clicks_predicted", predicted.size()},
                      {"click_precision", predicted.empty() ? 0.0 : double(matched) / double(predicted.size())},
                      {"click_recall", truth_clicks.empty() ? 0.0 : double(matched) / double(truth_clicks.size())}};
  if (bo.mode != BoardMode::Ir) j["skin_error_ratio"] = skin_total > 0 ? skin_wrong / skin_total : 0.0;
  if (bo.mode == BoardMode::Stereo) {
    j["distance_error_ratio"] = dist_ratio.empty() ? 0.0 : median(dist_ratio);
    j["plane_distance_error_mm"] = stats(plane_err);
  }
  if (bo.mode == BoardMode::Ir) {
    j["ir_detection_ratio"] = led_visible ? double(led_found) / double(led_visible) : 0.0;
    j["click_source"] = "the glove's switches (simulator truth, as --switches sim)";
  }
  return j;
}

}  // namespace

nlohmann::json run_board_eval(const RunOptions& opt) {
  if (!opt.get("dataset", "").empty()) return eval_photos(opt);
  return eval_sim(opt);
}

// ------------------------------------------------------------------ bench

nlohmann::json bench_board(const RunOptions& opt) {
  BoardAppOptions bo = board_options(opt, {"reference_reps"});
  const auto skin = load_board_skin(bo);
  BoardAppOptions so = bo;
  so.model = "seed";
  const auto seed_models = load_board_models(so);
  const auto models = load_board_models(bo);
  const int frames = opt.frames > 0 ? static_cast<int>(opt.frames) : 6;
  const int ref_reps = std::stoi(opt.get("reference_reps", "2"));
  const cv::Size sizes[] = {{320, 240}, {640, 480}, {800, 600}, {1280, 960}};
  nlohmann::json table = nlohmann::json::array();
  OpenCvOneThread one;
  for (const char* mode : {"mono", "stereo"}) {
    for (const auto& sz : sizes) {
      const std::string src_spec =
          fmt::format("sim:board?variant={}&width={}&height={}&frames={}&seed={}", mode, sz.width, sz.height, frames, opt.seed);
      auto src = open_source(src_spec);
      std::vector<Frame> fs;
      Frame f;
      while (src->read(f)) fs.push_back(f);
      if (fs.empty()) throw InputError("bench board: no frames from " + src_spec);
      SimSetup setup = sim_setup(*src, fs.front());
      BoardAppOptions o = bo;
      o.mode = std::string(mode) == "stereo" ? BoardMode::Stereo : BoardMode::Mono;
      BoardTracker tracker(o, setup.corners, setup.rig, skin, models);
      std::vector<double> ours, ref;
      for (int rep = 0; rep < 3; ++rep)
        for (const auto& fr : fs) {
          const auto a = std::chrono::steady_clock::now();
          tracker.process(fr.color, fr.right);
          if (rep > 0) ours.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
        }
      for (int rep = 0; rep < ref_reps; ++rep) {
        const Frame& fr = fs[static_cast<size_t>(rep) % fs.size()];
        const auto a = std::chrono::steady_clock::now();
        if (o.mode == BoardMode::Stereo)
          reference::seed_board_stereo(fr.color, fr.right, skin->model(), *seed_models->hand, *seed_models->gesture, bo.min_area);
        else
          reference::seed_board_mono(fr.color, skin->model(), *seed_models->hand, *seed_models->gesture, bo.min_area);
        ref.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
      }
      table.push_back({{"width", sz.width},
                       {"height", sz.height},
                       {"mode", mode},
                       {"ms_median", median(ours)},
                       {"ms_p90", quantile(ours, 0.9)},
                       {"reference_ms_median", median(ref)}});
      if (opt.progress) std::fprintf(stderr, "bench board: %s %dx%d done\n", mode, sz.width, sz.height);
    }
  }
  return {{"table", table},
          {"threads", 1},
          {"model", bo.model},
          {"seed_table_ms", {{"mono", "154 (320x240) ... 1035 (1280x960)"}, {"stereo", "334 ... 1564"}}},
          {"note", "ours: the board tracker (skin LUT inside the calibrated picture, components, PCA + SVMs); "
                   "reference: the seed's per-pixel Bayes predict, two-pass labelling, row/column sums, its networks "
                   "(stereo: both views plus full-frame block matching)"}};
}

// ------------------------------------------------------------------ demo

std::vector<AppRunResult> run_board_demo(const AppSpec& spec, int64_t frames, const std::string& out_dir,
                                         bool progress) {
  namespace fs = std::filesystem;
  std::vector<AppRunResult> out;
  for (const char* mode : {"mono", "stereo", "ir"}) {
    const std::string dir = (fs::path(out_dir) / mode).string();
    fs::create_directories(dir);
    const std::string source = fmt::format("{}?variant={}", spec.default_source, mode);
    // calibrate corners, the simulator playing the user.
    auto src = open_source(with_option(source, "frames=1"));
    Frame f;
    if (!src->read(f)) throw InputError("demo board: '" + source + "' gave no frame");
    const SimSetup setup = sim_setup(*src, f);
    const std::string corners = (fs::path(dir) / "corners.yml").string();
    const CameraModel cam = setup.rig ? setup.rig->left : CameraModel::read(src->info().calibration.open().root(), "", "sim:board");
    setup.corners.save(corners, [&](cv::FileStorage& fsw) {
      if (setup.rig)
        setup.rig->write(fsw);
      else
        cam.write(fsw);
    });
    Config config;
    config.set_override("mode", mode);
    std::vector<std::unique_ptr<EventSink>> sinks;
    std::string mouse_line;
    const char* display = std::getenv("DISPLAY");
    if (display && *display) {
      try {
        auto m = make_pointer_sink("x11");
        mouse_line = "mouse -> " + m->describe();
        sinks.push_back(std::move(m));
      } catch (const Error& e) {
        mouse_line = std::string("mouse: off (") + e.what() + ")";
      }
    } else {
      mouse_line = "mouse: off (no $DISPLAY; `handsight run board --mouse x11|uinput` drives a pointer)";
    }
    AppRunResult r = run_app_to_folder(spec, source, frames, dir, config, progress, corners, std::move(sinks));
    r.app = std::string("board ") + mode;
    r.notes.push_back(fmt::format("calibrate corners on {} -> {}: residual {:.2g} px{}", source, corners,
                                  setup.corners.residual_px, setup.corners.plane ? ", plane from both views" : ""));
    r.notes.push_back(mouse_line);
    RunOptions eo;
    eo.source = source;
    eo.frames = 450;
    eo.progress = false;
    const nlohmann::json e = eval_sim(eo);
    std::string line = fmt::format("eval board --source {} (450 frames): cursor error median {:.1f} px (p90 {:.1f})",
                                   source, e["cursor_error_px"]["median"].get<double>(),
                                   e["cursor_error_px"]["p90"].get<double>());
    if (e.contains("skin_error_ratio"))
      line += fmt::format(", skin error {:.2f} % (seed 1.317 %)", 100 * e["skin_error_ratio"].get<double>());
    if (std::string(mode) != "ir")
      line += fmt::format(", clicks precision {:.2f} recall {:.2f} ({} true)", e["click_precision"].get<double>(),
                          e["click_recall"].get<double>(), e["clicks_truth"].get<int64_t>());
    if (e.contains("distance_error_ratio"))
      line += fmt::format(", distance error {:.2f} % (seed 3-4 %)", 100 * e["distance_error_ratio"].get<double>());
    if (e.contains("ir_detection_ratio")) line += fmt::format(", IR detection {:.3f}", e["ir_detection_ratio"].get<double>());
    r.notes.push_back(line);
    for (auto it = e.begin(); it != e.end(); ++it) {
      if (it.value().is_number() && it.key() != "frames")
        r.summary[it.key()] = it.value();
    }
    r.summary["cursor_error_px_median"] = e["cursor_error_px"]["median"];
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace handsight
