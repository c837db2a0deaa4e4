// handsight gestures train — builds the gestures database (seed 004 §5.2): profiles per labelled
// joint, duplicates removed by self-correlation, and the shape descriptors of the default model.
#include <cstdio>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/progress.hpp"
#include "handsight/eval/gestures.hpp"

namespace handsight::cli {

void register_gestures_commands(Cli& cli) {
  auto* g = cli.root.add_subcommand("gestures", "gestures app tools (seed 004): train the database");
  g->require_subcommand(1);
  auto* t = g->add_subcommand("train", "build a gestures database from a labelled folder or a simulator source");
  struct Args {
    std::string dataset, source, out;
    int64_t frames = -1;
    std::vector<std::string> set;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  t->add_option("--dataset", a->dataset, "labelled folder DIR/<label>/<image> (+ optional <stem>_depth.png, mm)");
  t->add_option("--source", a->source, "a source with gesture truth instead (sim:depth)");
  t->add_option("--frames,-n", a->frames, "source frames to use (default: all)");
  t->add_option("--out,-o", a->out, "the database file to write")->required();
  t->add_option("--set", a->set, "gestures option KEY=VALUE (run gestures --help-config)");
  t->add_flag("--quiet,-q", a->quiet, "no progress bar");
  t->callback([a] {
    if (a->dataset.empty() == a->source.empty())
      throw InputError("gestures train: give exactly one of --dataset DIR and --source SRC");
    Config c;
    for (const auto& kv : a->set) c.set_override(kv);
    GestureTrainOptions o;
    o.dataset = a->dataset, o.source = a->source, o.frames = a->frames;
    o.options = read_gesture_options(c);
    o.progress = !a->quiet;
    GestureModel model;
    const nlohmann::json r = train_gestures(o, model);
    if (model.shapes() == 0)
      throw InputError("gestures train: no hand was found in any image of '" +
                       (a->dataset.empty() ? a->source : a->dataset) + "' (check the skin / depth options)");
    model.save(a->out, "handsight gestures train " +
                           (a->dataset.empty() ? "--source " + a->source : "--dataset " + a->dataset));
    std::printf("%s\n", r.dump(2).c_str());
    std::fprintf(stderr, "wrote %s (%zu profiles, %zu shapes)\n", a->out.c_str(), model.profiles(), model.shapes());
  });
}

}  // namespace handsight::cli
