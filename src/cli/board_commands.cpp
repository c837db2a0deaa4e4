// handsight board train-skin | train — the board's models (seed 002 §2.1.2-2.1.4):
//   train-skin  fits the Bayes H x S skin classifier from labelled pixels: the simulator's skin
//               masks (sim:board?mask=1, several skin tones) and/or real photos labelled by
//               boxes (--boxes FILE: lines "IMAGE X Y W H", the box on skin only; pixels beyond
//               the box grown by half its size count as not skin).
//   train       fits the hand/not-hand and the ten-digit classifiers (the seed's networks or the
//               default SVMs) from a Sign-Language-Digits folder (hands with their digit) and the
//               simulator (its hands with the digit of their gesture, every other skin region
//               as a non-hand). Progress bar; files written atomically.
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "handsight/apps/board/board.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/paths.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/io/sources.hpp"

namespace handsight::cli {

namespace {

std::string with_option(const std::string& spec, const std::string& kv) {
  return spec + (spec.find('?') == std::string::npos ? "?" : "&") + kv;
}

cv::Mat runs_mask(const nlohmann::json& runs, cv::Size s) {
  cv::Mat m(s, CV_8UC1, cv::Scalar(0));
  for (const auto& r : runs) {
    const int y = r[0].get<int>(), x0 = r[1].get<int>(), x1 = r[2].get<int>();
    if (y < 0 || y >= s.height) continue;
    m.row(y).colRange(std::clamp(x0, 0, s.width), std::clamp(x1, 0, s.width)).setTo(255);
  }
  return m;
}

struct SkinArgs {
  std::string source = "sim:board", boxes, out = "config/board/skin.yml";
  int frames = 40, tones = 6;
  double prior = 0.5;
  bool quiet = false;
};

void train_skin(const SkinArgs& a) {
  SkinBayes model;
  int images = 0;
  if (!a.source.empty() && a.source != "none") {
    Progress p("skin", int64_t(a.frames) * a.tones, !a.quiet);
    for (int tone = 0; tone < a.tones; ++tone) {
      // Frames spread over the stream (every 5th), so hand poses and places vary.
      auto src = open_source(with_option(a.source, fmt::format("mask=1&skin={}&seed={}&frames={}", tone, tone + 1,
                                                               a.frames * 5)));
      Frame f;
      for (int i = 0; i < a.frames * 5 && src->read(f); ++i) {
        if (i % 5) continue;
        p.tick();
        if (!f.truth.is_object() || !f.truth.contains("skin_runs"))
          throw InputError("board train-skin: '" + a.source + "' gives no skin masks (use sim:board)");
        const cv::Mat m = runs_mask(f.truth["skin_runs"], f.color.size());
        model.add(f.color, m);
        ++images;
      }
    }
    p.finish();
  }
  if (!a.boxes.empty()) {
    std::ifstream in(a.boxes);
    if (!in) throw InputError("board train-skin: cannot read boxes file '" + a.boxes + "'");
    std::string line;
    int ln = 0;
    while (std::getline(in, line)) {
      ++ln;
      if (line.empty() || line[0] == '#') continue;
      std::istringstream ss(line);
      std::string path;
      int x, y, w, h;
      if (!(ss >> path >> x >> y >> w >> h) || w <= 0 || h <= 0)
        throw InputError(fmt::format("board train-skin: '{}' line {}: expected IMAGE X Y W H", a.boxes, ln));
      const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
      if (img.empty()) throw InputError(fmt::format("board train-skin: '{}' line {}: cannot read image '{}'", a.boxes, ln, path));
      const cv::Rect box = cv::Rect(x, y, w, h) & cv::Rect(0, 0, img.cols, img.rows);
      if (box.area() == 0) throw InputError(fmt::format("board train-skin: '{}' line {}: the box is outside the image", a.boxes, ln));
      cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0)), valid(img.size(), CV_8UC1, cv::Scalar(255));
      mask(box).setTo(255);
      const cv::Rect grown = cv::Rect(box.x - w / 2, box.y - h / 2, w * 2, h * 2) & cv::Rect(0, 0, img.cols, img.rows);
      valid(grown).setTo(0);
      valid(box).setTo(255);
      model.add(img, mask, valid);
      ++images;
    }
  }
  if (images == 0) throw InputError("board train-skin: nothing to learn from (give --source sim:board or --boxes FILE)");
  model.fit(a.prior);
  const SkinLut lut(model);
  lut.save(a.out, fmt::format("handsight board train-skin --source {} --frames {} --tones {}{}", a.source, a.frames,
                              a.tones, a.boxes.empty() ? "" : " --boxes " + a.boxes));
  int skin_cells = 0;
  for (int h = 0; h < 180; ++h)
    for (int s = 0; s < 256; ++s) skin_cells += lut.at(h, s);
  std::printf("skin: %d images; skin mean H %.1f S %.1f, prior %.3f; %d of 46080 H x S cells are skin; wrote %s\n",
              images, model.skin.mean[0], model.skin.mean[1], model.prior_skin, skin_cells, a.out.c_str());
}

struct TrainArgs {
  std::string dataset, sim = "sim:board", skin = "config/board/skin.yml", out, model = "default";
  int sim_frames = 150, iterations = 300, hidden = 0, folds = 5, fold = -1, min_area = 400, components = 150;
  double svm_c = 30, svm_gamma = 10;
  uint64_t seed = 1;
  bool quiet = false;
};

void train(const TrainArgs& a) {
  const board::ModelKind kind = a.model == "seed" ? board::ModelKind::Seed : board::ModelKind::Default;
  if (a.model != "seed" && a.model != "default") throw InputError("board train: --model must be seed or default");
  const auto skin_ptr = std::make_shared<const SkinLut>(SkinLut::load(resolve_data_path(a.skin)));
  const SkinLut& skin = *skin_ptr;
  board::Models probe;
  probe.kind = kind;
  std::vector<board::TrainSample> samples;
  int photos = 0, photos_skipped = 0, sim_hands = 0;
  if (!a.dataset.empty()) {
    const auto images = board::list_digit_dataset(a.dataset);
    Progress p("photos", static_cast<int64_t>(images.size()), !a.quiet);
    for (const auto& im : images) {
      p.tick();
      if (a.fold >= 0 && board::held_out(im, a.folds, a.fold)) continue;
      const cv::Mat img = cv::imread(im.path, cv::IMREAD_COLOR);
      if (img.empty()) throw InputError("board train: cannot read image '" + im.path + "'");
      const int min_area = std::max(1, img.cols * img.rows / 25);
      auto r = board::photo_region(img, skin, min_area);
      if (!r) {
        ++photos_skipped;
        continue;
      }
      ++photos;
      samples.push_back({probe.features(*r), 1, im.digit});
    }
    p.finish();
  }
  if (!a.sim.empty() && a.sim != "none" && a.sim_frames > 0) {
    // The simulator's digits for its gestures under the default map (point = 1, fist = 0, palm = 5).
    const std::map<std::string, int> digit_of = {{"move", 1}, {"left_click", 0}, {"right_click", 5}};
    Progress p("sim", a.sim_frames, !a.quiet);
    constexpr int kStreams = 3;
    // The simulator cycles move, left click, move, right click in 2.5 s segments (the hand away
    // every 8th): each stream is sampled evenly over two cycles (600 frames) so every gesture is
    // in the training set however few frames are asked for.
    const int per_stream = std::max(1, a.sim_frames / kStreams), stream_frames = std::max(per_stream, 600);
    const int stride = stream_frames / per_stream;
    for (int k = 0; k < kStreams; ++k) {
      auto src = open_source(with_option(a.sim, fmt::format("seed={}&frames={}", 11 + k, per_stream * stride)));
      Frame f;
      cv::Mat mask;
      // The hands as the tracker will crop them: the same finder, scale and area limit.
      board::RegionFinder finder(skin_ptr, a.min_area, 1 << 20);
      while (src->read(f)) {
        if (f.index % stride != 0) continue;
        p.tick();
        cv::Rect hand_box;
        const auto& t = f.truth;
        if (t.is_object() && t.contains("hand") && t["hand"].is_object()) {
          const auto& b = t["hand"]["bbox"];
          hand_box = {b[0].get<int>(), b[1].get<int>(), b[2].get<int>(), b[3].get<int>()};
        }
        const cv::Rect whole(0, 0, f.color.cols, f.color.rows);
        for (const board::Region& r : finder.find(f.color, whole, board::RegionFinder::auto_scale(0, whole.width))) {
          const double overlap = (r.box & hand_box).area() / double(r.box.area());
          if (overlap > 0.5) {
            const std::string g = t.value("gesture", std::string("none"));
            const auto it = digit_of.find(g);
            samples.push_back({probe.features(r), 1, it == digit_of.end() ? -1 : it->second});
            ++sim_hands;
          } else if (overlap < 0.05) {
            samples.push_back({probe.features(r), 0, -1});
          }
        }
        skin.classify(f.color, mask);
        // Skin-free crops of the picture are not hands either (the seed's "something else").
        cv::RNG rng(static_cast<uint64_t>(f.index) * 7919 + static_cast<uint64_t>(k));
        for (int j = 0; j < 2; ++j) {
          const int side = rng.uniform(40, std::min(f.color.cols, f.color.rows) / 2);
          // One draw per statement, in GCC's order (argument order is unspecified: sim/engine/random.hpp).
          const int y = rng.uniform(0, f.color.rows - side), x = rng.uniform(0, f.color.cols - side);
          const cv::Rect box(x, y, side, side);
          if ((box & hand_box).area() > 0) continue;
          cv::Mat lab(f.color.size(), CV_32S, cv::Scalar(0));
          lab(box).setTo(1, mask(box));
          samples.push_back({probe.features(board::make_region(f.color, lab, 1, box, side * side, {})), 0, -1});
        }
      }
    }
    p.finish();
  }
  board::TrainOptions o;
  o.kind = kind, o.iterations = a.iterations, o.hidden = a.hidden, o.seed = a.seed, o.progress = !a.quiet;
  o.components = a.components, o.svm_c = a.svm_c, o.svm_gamma = a.svm_gamma;
  board::Models m = board::train_models(samples, o);
  m.made_by += fmt::format("; data: {} photos of '{}'{} ({} without a skin region), {} simulator hands from {} frames",
                           photos, a.dataset,
                           a.fold >= 0 ? fmt::format(" without fold {} of {}", a.fold, a.folds) : std::string(),
                           photos_skipped, sim_hands, a.sim_frames);
  const std::string out = a.out.empty() ? "config/board/" + a.model + "_models.yml.gz" : a.out;
  m.save(out);
  std::printf("board train: %zu samples (%d photos, %d simulator hands); wrote %s\n", samples.size(), photos, sim_hands,
              out.c_str());
}

}  // namespace

void register_board_commands(Cli& cli) {
  auto* board = cli.root.add_subcommand("board", "the virtual smart board (seed 002): skin and model training");
  board->require_subcommand(1);
  auto s = std::make_shared<SkinArgs>();
  auto* ts = board->add_subcommand("train-skin", "fit the Bayes H x S skin classifier and bake its look-up table");
  ts->add_option("--source,-s", s->source, "a source with skin masks (sim:board; 'none' for --boxes only)")
      ->capture_default_str();
  ts->add_option("--frames,-n", s->frames, "frames per skin tone")->capture_default_str();
  ts->add_option("--tones", s->tones, "simulator skin tones (0..N-1)")->capture_default_str();
  ts->add_option("--boxes", s->boxes, "real photos labelled by boxes: lines 'IMAGE X Y W H' (box on skin only)");
  ts->add_option("--out,-o", s->out, "the skin model (OpenCV YAML), written atomically")->capture_default_str();
  ts->add_option("--prior", s->prior, "P(skin) of the Bayes decision; 0 = the labelled share")->capture_default_str();
  ts->add_flag("--quiet,-q", s->quiet, "no progress bar");
  ts->callback([s] { train_skin(*s); });

  auto t = std::make_shared<TrainArgs>();
  auto* tr = board->add_subcommand("train", "train the hand/not-hand and digit classifiers (seed or default model)");
  tr->add_option("--dataset,-d", t->dataset, "labelled hand photos DIR/<digit>/*.JPG (Sign-Language-Digits layout)");
  tr->add_option("--sim", t->sim, "simulator source for non-hand regions and its hands ('none' = off)")
      ->capture_default_str();
  tr->add_option("--sim-frames", t->sim_frames, "simulator frames")->capture_default_str();
  tr->add_option("--skin", t->skin, "skin model")->capture_default_str();
  tr->add_option("--model,-m", t->model, "seed (row/column sums, 200-400-N, back-propagation) or default (HOG; digit by PCA + RBF SVM)")
      ->capture_default_str();
  tr->add_option("--hidden", t->hidden, "seed model: hidden units (0 = the seed's 400)");
  tr->add_option("--components", t->components, "default model: principal components the digit SVM sees")
      ->capture_default_str();
  tr->add_option("--svm-c", t->svm_c, "default model: the digit SVM's C")->capture_default_str();
  tr->add_option("--svm-gamma", t->svm_gamma, "default model: the digit SVM's RBF gamma times the components")
      ->capture_default_str();
  tr->add_option("--iterations", t->iterations, "seed model: training epochs")->capture_default_str();
  tr->add_option("--seed", t->seed, "random seed of the initial weights")->capture_default_str();
  tr->add_option("--hold-out", t->fold,
                 "leave fold K of the split by people out of training (see eval board --set fold=K); -1 = use all")
      ->capture_default_str();
  tr->add_option("--folds", t->folds, "folds of the split by people")->capture_default_str();
  tr->add_option("--out,-o", t->out, "model file (default config/board/MODEL_models.yml.gz), written atomically");
  tr->add_flag("--quiet,-q", t->quiet, "no progress bar");
  tr->callback([t] { train(*t); });
}

}  // namespace handsight::cli
