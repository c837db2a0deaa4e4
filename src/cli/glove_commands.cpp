// handsight glove library add|build|merge|show — the glove's pose library (seed 000 §3.4).
#include <cstdio>
#include <filesystem>
#include <thread>

#include "cli.hpp"
#include "handsight/apps/glove/glove.hpp"
#include "handsight/core/error.hpp"
#include "handsight/eval/glove_capture.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/sim/glove.hpp"
#include "handsight/sim/hand.hpp"

namespace fs = std::filesystem;

namespace handsight::cli {

namespace {

std::vector<std::string> split_list(const std::string& s) {
  std::vector<std::string> out;
  size_t a = 0;
  while (a <= s.size()) {
    const size_t b = s.find(',', a);
    const std::string item = s.substr(a, b == std::string::npos ? std::string::npos : b - a);
    if (!item.empty()) out.push_back(item);
    if (b == std::string::npos) break;
    a = b + 1;
  }
  return out;
}

PoseLibrary load_or_new(const std::string& path, const Palette& palette) {
  if (fs::exists(path)) return PoseLibrary::load(path);
  PoseLibrary lib;
  for (const auto& c : palette.colors) lib.color_names.push_back(c.name);
  return lib;
}

void show(const std::string& path) {
  const PoseLibrary lib = PoseLibrary::load(path);
  std::string colors;
  for (const auto& c : lib.color_names) colors += (colors.empty() ? "" : ", ") + c;
  std::printf("%s: %zu entries, %d colours (%s), %d pairs\n", path.c_str(), lib.entries.size(), lib.num_colors(),
              colors.c_str(), lib.num_pairs());
  for (const auto& [pose, n] : lib.pose_counts()) std::printf("  %-16s %d\n", pose.c_str(), n);
  size_t full = 0;
  for (const auto& e : lib.entries) full += e.pairs_present() == lib.num_pairs();
  std::printf("entries with every pair present: %zu of %zu\n", full, lib.entries.size());
  size_t areas = 0, shapes = 0;
  for (const auto& e : lib.entries) areas += !e.areas.empty(), shapes += !e.covariances.empty();
  std::printf("entries with patch areas: %zu, with patch shapes (covariances): %zu\n", areas, shapes);
}

}  // namespace

void register_glove_commands(Cli& cli) {
  auto* glove = cli.root.add_subcommand("glove", "the coloured glove (seed 000): pose library tools");
  glove->require_subcommand(1);
  auto* library = glove->add_subcommand("library", "pose library: add, build, merge, show");
  library->require_subcommand(1);

  struct AddArgs {
    std::string pose, rotation = "0,0,0", source, library = kDefaultGloveLibrary, palette = kDefaultGlovePalette;
    int frames = 5, min_area = GloveTrackerOptions{}.min_area;  // captured through the same blobs as the tracker
  };
  auto add = std::make_shared<AddArgs>();
  auto* c_add = library->add_subcommand(
      "add", "capture the current identifier from a source into the library as POSE at ROTATION");
  c_add->add_option("--pose", add->pose, "pose name")->required();
  c_add->add_option("--rotation", add->rotation, "rx,ry,rz of the pose model, degrees")->capture_default_str();
  c_add->add_option("--source,-s", add->source, "source (default: sim:glove?pose=POSE&rotation=R)");
  c_add->add_option("--library,-l", add->library, "library file (created when missing)")->capture_default_str();
  c_add->add_option("--palette", add->palette, "palette file")->capture_default_str();
  c_add->add_option("--frames,-n", add->frames, "frames averaged into the entry")->capture_default_str();
  c_add->add_option("--min-area", add->min_area, "components below this many pixels are missing")
      ->capture_default_str();
  c_add->callback([add] {
    const cv::Vec3d rot = sim::parse_rotation(add->rotation, "--rotation");
    const Palette palette = load_glove_palette(add->palette);
    const std::string source =
        add->source.empty() ? sim_glove_entry_source(add->pose, rot, 1000, add->frames, "") : add->source;
    PoseLibrary lib = load_or_new(add->library, palette);
    auto src = open_source(source);
    lib.add(capture_library_entry(palette, *src, add->pose, rot, add->frames, add->min_area));
    lib.save(add->library);
    const auto& e = lib.entries.back();
    std::printf("added '%s' (%g,%g,%g) from %s: %d of %d pairs, %d frames -> %s (%zu entries)\n", e.pose.c_str(),
                rot[0], rot[1], rot[2], source.c_str(), e.pairs_present(), lib.num_pairs(), e.samples,
                add->library.c_str(), lib.entries.size());
  });

  struct BuildArgs {
    std::string poses = "default", library = kDefaultGloveLibrary, palette = kDefaultGlovePalette, options;
    uint64_t seed = 1000;
    int frames = 3, samples = 1;
    int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::string centroids = "truth";
  };
  auto build = std::make_shared<BuildArgs>();
  auto* c_build = library->add_subcommand(
      "build", "render every pose preset x the 5 glove rotations with sim:glove and capture each");
  c_build
      ->add_option("--poses", build->poses,
                   "comma-separated pose names, 'default' (the sim:glove stream's 20) or 'all' (every preset)")
      ->capture_default_str();
  c_build
      ->add_option("--samples", build->samples,
                   "separate renders per pose x rotation (each its own seed: subject, place, tremor)")
      ->capture_default_str();
  c_build->add_option("--jobs,-j", build->jobs, "renders in parallel (the file does not depend on it)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  c_build->add_option("--library,-l", build->library, "output library file (.yaml/.json)")->capture_default_str();
  c_build->add_option("--palette", build->palette, "palette file")->capture_default_str();
  c_build->add_option("--seed", build->seed, "first render seed (one per entry)")->capture_default_str();
  c_build->add_option("--frames,-n", build->frames, "frames averaged per entry")->capture_default_str();
  c_build->add_option("--sim-options", build->options, "extra sim:glove options, k=v&k=v");
  c_build
      ->add_option("--centroids", build->centroids,
                   "truth: the rendered patches' centroids (a perfect capture); image: the colour blobs")
      ->check(CLI::IsMember({"truth", "image"}))
      ->capture_default_str();
  c_build->callback([build] {
    const Palette palette = load_glove_palette(build->palette);
    SimLibraryOptions o;
    if (build->poses == "all") {
      o.poses = sim::hand_pose_names();
    } else if (build->poses != "default") {
      o.poses = split_list(build->poses);
      for (const auto& p : o.poses) sim::hand_pose(p);  // throws for an unknown name
    }
    o.seed = build->seed;
    o.frames_per_entry = build->frames;
    o.samples = build->samples;
    o.extra_options = build->options;
    o.truth_centroids = build->centroids == "truth";
    o.progress = true;
    o.jobs = build->jobs;
    PoseLibrary lib = build_sim_library(palette, o);
    lib.made_by = "handsight glove library build --poses " + build->poses + " --samples " +
                  std::to_string(build->samples) + " --frames " + std::to_string(build->frames) + " --seed " +
                  std::to_string(build->seed) + " --centroids " + build->centroids +
                  (build->options.empty() ? "" : " --sim-options '" + build->options + "'");
    lib.save(build->library);
    std::printf("built %zu entries (%zu poses x %zu rotations x %d samples) -> %s\n", lib.entries.size(),
                lib.pose_counts().size(), sim::glove_rotation_set().size(), o.samples, build->library.c_str());
  });

  struct MergeArgs {
    std::vector<std::string> inputs;
    std::string out;
  };
  auto merge = std::make_shared<MergeArgs>();
  auto* c_merge = library->add_subcommand("merge", "merge libraries (same colours) into one file");
  c_merge->add_option("inputs", merge->inputs, "library files")->required()->expected(1, -1);
  c_merge->add_option("--out,-o", merge->out, "output library file")->required();
  c_merge->callback([merge] {
    PoseLibrary out;
    for (const auto& in : merge->inputs) out.merge(PoseLibrary::load(in));
    out.save(merge->out);
    std::printf("merged %zu files: %zu entries -> %s\n", merge->inputs.size(), out.entries.size(), merge->out.c_str());
  });

  auto show_path = std::make_shared<std::string>();
  auto* c_show = library->add_subcommand("show", "summarise a library file");
  c_show->add_option("file", *show_path, "library file")->required();
  c_show->callback([show_path] { show(*show_path); });
}

}  // namespace handsight::cli
