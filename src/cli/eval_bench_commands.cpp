// handsight eval NAME / handsight bench NAME — one option set for every entry.
#include <cstdio>
#include <map>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/eval/entries.hpp"

namespace handsight::cli {

namespace {
void add_entries(CLI::App* parent, const std::vector<RunEntry>& entries, Cli& cli) {
  for (const auto& entry : entries) {
    auto* c = parent->add_subcommand(entry.name, entry.summary);
    struct Args {
      RunOptions opt;
      std::vector<std::string> set;
      std::string json;
      bool quiet = false;
    };
    auto a = std::make_shared<Args>();
    c->add_option("--source,-s", a->opt.source, "source string (default: the entry's own)");
    c->add_option("--frames,-n", a->opt.frames, "number of frames (default: the entry's own)");
    c->add_option("--seed", a->opt.seed, "random seed")->capture_default_str();
    c->add_option("--out,-o", a->opt.out_dir, "folder for pictures and extra files");
    c->add_option("--json", a->json, "write the results here as JSON");
    c->add_option("--set", a->set, "entry parameter KEY=VALUE (repeatable)");
    c->add_flag("--quiet,-q", a->quiet, "no progress bar");
    auto extra = std::make_shared<std::map<std::string, std::string>>();
    for (const auto& fl : entry.flags) c->add_option("--" + fl.flag, (*extra)[fl.key], fl.doc);
    CLI::Option* seeds = nullptr;
    if (entry.takes_seeds) {
      seeds = c->add_option("--seeds", a->opt.seeds,
                            "run one stream per seed and pool them: A-B, a,b,c or both (e.g. 1-40, 2,4,9)");
      c->add_option("--jobs,-j", a->opt.jobs, "streams run at once with --seeds (e.g. 2 for both cores)")
          ->capture_default_str()
          ->check(CLI::Range(1, 64));
    }
    const RunEntry* e = &entry;
    c->callback([a, e, extra, seeds] {
      if (seeds && seeds->count() > 0 && a->opt.seeds.empty()) parse_seed_list("");  // the error for an empty list
      for (const auto& [k, v] : *extra)
        if (!v.empty()) a->opt.set[k] = v;
      for (const auto& kv : a->set) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos || eq == 0) throw InputError("--set '" + kv + "': expected KEY=VALUE");
        a->opt.set[kv.substr(0, eq)] = kv.substr(eq + 1);
      }
      a->opt.progress = !a->quiet;
      nlohmann::json r = e->run(a->opt);
      std::printf("%s\n", r.dump(2).c_str());
      write_json_output(a->json, r);
    });
  }
}
}  // namespace

void register_eval_bench_commands(Cli& cli) {
  add_entries(cli.eval, eval_entries(), cli);
  add_entries(cli.bench, bench_entries(), cli);
  // `bench all`: every bench entry, results keyed by name.
  auto* all = cli.bench->add_subcommand("all", "run every benchmark; --json OUT gets one object per entry");
  auto json = std::make_shared<std::string>();
  all->add_option("--json", *json, "write the results here as JSON");
  all->callback([json, &cli] {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& e : bench_entries()) {
      RunOptions o;
      o.progress = false;
      std::fprintf(stderr, "bench: %s ...\n", e.name.c_str());
      try {
        out[e.name] = e.run(o);
      } catch (const Error& ex) {
        out[e.name] = {{"error", ex.what()}};
        cli.exit_code = 1;
      }
    }
    std::printf("%s\n", out.dump(2).c_str());
    write_json_output(*json, out);
  });
  if (eval_entries().empty()) cli.eval->description("measure accuracy (no evaluations are built yet)");
}

}  // namespace handsight::cli
