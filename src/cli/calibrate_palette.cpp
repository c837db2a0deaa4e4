// handsight calibrate palette --image IMG --box x,y,w,h --name NAME [--palette FILE] [--hue-sigmas K]
// handsight calibrate palette --samples BOXES.tsv [--palette FILE] [--hue-sigmas K]
// Seed 000 §3.4: "drag a box over a coloured region ... the average and standard deviation are
// calculated and saved". Adds (or replaces) colour NAME in the palette YAML, prints its statistics
// and writes <palette folder>/<palette stem>_<NAME>.png: the image with the box and every pixel
// the updated palette assigns to NAME outlined.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/segment/palette.hpp"

namespace fs = std::filesystem;

namespace handsight::cli {

namespace {

cv::Rect parse_box(const std::string& text) {
  std::vector<int> v;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stoi(part, &used));
      if (used != part.size()) throw std::invalid_argument(part);
    } catch (const std::exception&) {
      throw InputError("--box '" + text + "': expected x,y,w,h (four integers)");
    }
  }
  if (v.size() != 4) throw InputError("--box '" + text + "': expected x,y,w,h (four integers)");
  if (v[2] <= 0 || v[3] <= 0) throw InputError("--box '" + text + "': width and height must be positive");
  return {v[0], v[1], v[2], v[3]};
}

/// `--samples FILE`: one box per line, "IMAGE NAME x,y,w,h" (tabs or spaces; '#' starts a
/// comment). Every colour is calibrated from all its boxes pooled (Palette::from_regions), in
/// the order the names first appear; images are read once each.
void calibrate_from_samples(const std::string& path, Palette& p) {
  require_file(path, "samples file");
  std::ifstream in(path);
  std::vector<std::string> order;
  std::map<std::string, std::vector<std::pair<cv::Mat, cv::Rect>>> boxes;
  std::map<std::string, cv::Mat> images;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    std::string image, name, box, extra;
    if (!(ss >> image)) continue;
    const std::string where = "samples file '" + path + "' line " + std::to_string(line_no);
    if (!(ss >> name >> box) || (ss >> extra)) throw InputError(where + ": expected 'IMAGE NAME x,y,w,h'");
    cv::Mat& img = images[image];
    if (img.empty()) {
      const fs::path resolved = fs::path(image).is_absolute() ? fs::path(image) : fs::path(path).parent_path() / image;
      require_file(resolved.string(), "image");
      img = cv::imread(resolved.string(), cv::IMREAD_COLOR);
      if (img.empty()) throw InputError(where + ": image '" + resolved.string() + "' cannot be decoded");
    }
    cv::Rect r;
    try {
      r = parse_box(box);
    } catch (const InputError& e) {
      throw InputError(where + ": " + e.what());
    }
    if ((r & cv::Rect(0, 0, img.cols, img.rows)) != r) throw InputError(where + ": box " + box + " leaves the image");
    if (!boxes.count(name)) order.push_back(name);
    boxes[name].emplace_back(img, r);
  }
  if (order.empty()) throw InputError("samples file '" + path + "' lists no box");
  for (const auto& name : order) {
    // Boxes with no coloured pixel (a patch hidden under the box centre) or on white cloth are
    // left out by from_regions itself.
    int used = 0;
    PaletteColor c;
    try {
      c = Palette::from_regions(boxes[name], name, p.hue_sigmas, &used);
    } catch (const InputError& e) {
      throw InputError("samples file '" + path + "': " + e.what());
    }
    p.add_or_replace(c);
    std::printf("colour '%s' from %d of %zu boxes: hue %.2f (accepts +- %.2f deg), S >= %.3f, V >= %.3f\n",
                name.c_str(), used, boxes[name].size(), c.hue_mean, p.hue_sigmas * c.hue_std, c.sat_min, c.val_min);
  }
}

}  // namespace

void register_calibrate_palette(Cli& cli) {
  struct Args {
    std::string image, box, name, samples, palette = "palette.yaml";
    double hue_sigmas = 0;
    bool merge = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = cli.calibrate->add_subcommand(
      "palette", "measure a glove colour inside a box of an image and add it to a palette YAML (seed 000 §3.4)");
  cmd->add_option("--image", a->image, "image showing the glove (PNG/JPG)");
  cmd->add_option("--box", a->box, "x,y,w,h of a box over the coloured patch");
  cmd->add_option("--name", a->name, "colour name (replaces a colour of the same name)");
  cmd->add_option(
      "--samples", a->samples,
      "file of boxes, one per line 'IMAGE NAME x,y,w,h' (many frames and lights): each colour from all its boxes "
      "pooled, tails trimmed (instead of --image/--box/--name)");
  cmd->add_option("--palette", a->palette, "palette YAML to create or update")->capture_default_str();
  cmd->add_option("--hue-sigmas", a->hue_sigmas, "accept |hue - mean| <= K * std (sets the palette's hue_sigmas)");
  cmd->add_flag("--merge", a->merge,
                "widen an existing colour NAME to also accept this box (several lights) instead of replacing it");
  cmd->callback([a] {
    if (!a->samples.empty()) {
      if (!a->image.empty() || !a->box.empty() || !a->name.empty())
        throw InputError("calibrate palette: give either --samples or --image/--box/--name, not both");
      Palette p;
      if (fs::exists(a->palette)) p = Palette::load(a->palette);
      if (a->hue_sigmas != 0) {
        if (!(a->hue_sigmas > 0 && a->hue_sigmas <= 36)) throw InputError("--hue-sigmas must be in (0, 36]");
        p.hue_sigmas = a->hue_sigmas;
      }
      calibrate_from_samples(a->samples, p);
      p.save(a->palette);
      std::printf("palette '%s': %zu colours\n", a->palette.c_str(), p.colors.size());
      return;
    }
    if (a->image.empty() || a->box.empty() || a->name.empty())
      throw InputError("calibrate palette: --image, --box and --name are required (or --samples FILE)");
    require_file(a->image, "image");
    const cv::Mat img = cv::imread(a->image, cv::IMREAD_COLOR);
    if (img.empty()) throw InputError("image '" + a->image + "': cannot be decoded as an image");
    const cv::Rect box = parse_box(a->box);
    Palette p;
    if (fs::exists(a->palette)) p = Palette::load(a->palette);
    if (a->hue_sigmas != 0) {
      if (!(a->hue_sigmas > 0 && a->hue_sigmas <= 36)) throw InputError("--hue-sigmas must be in (0, 36]");
      p.hue_sigmas = a->hue_sigmas;
    }
    const PaletteColor c = Palette::from_region(img, box, a->name);
    const int index = a->merge ? p.add_or_merge(c) : p.add_or_replace(c);
    p.save(a->palette);

    // Coverage: pixels of the box and of the whole image the updated palette gives this colour.
    const ColorLut lut(p);
    cv::Mat classes;
    lut.classify_image(img, classes);
    const cv::Mat mine = classes == (index + 1);
    const int in_box = cv::countNonZero(mine(box)), in_image = cv::countNonZero(mine);
    const PaletteColor& saved = p.colors[size_t(index)];
    std::printf("box '%s': hue %.2f +- %.2f deg, S >= %.3f, V >= %.3f\n", c.name.c_str(), c.hue_mean, c.hue_std,
                c.sat_min, c.val_min);
    std::printf("colour %d '%s'%s: hue %.2f +- %.2f deg (accepts +- %.2f), S [%.3f, %.3f], V [%.3f, %.3f]\n", index,
                saved.name.c_str(), a->merge ? " (merged)" : "", saved.hue_mean, saved.hue_std,
                p.hue_sigmas * saved.hue_std, saved.sat_min, saved.sat_max, saved.val_min, saved.val_max);
    std::printf("box %d,%d,%d,%d: %d of %d pixels classified '%s' (%.1f%%); whole image: %d pixels\n", box.x, box.y,
                box.width, box.height, in_box, box.area(), c.name.c_str(), 100.0 * in_box / box.area(), in_image);
    std::printf("palette '%s': %zu colours\n", a->palette.c_str(), p.colors.size());

    cv::Mat shown = img.clone();
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mine.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(shown, contours, -1, cv::Scalar(255, 255, 0), 1);
    cv::rectangle(shown, box, cv::Scalar(0, 0, 0), 3);
    cv::rectangle(shown, box, cv::Scalar(255, 255, 255), 1);
    cv::putText(shown, c.name + " h=" + std::to_string(int(std::lround(c.hue_mean))), {box.x, std::max(12, box.y - 6)},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    const fs::path pal(a->palette);
    const fs::path pic = pal.parent_path() / (pal.stem().string() + "_" + a->name + ".png");
    std::vector<uchar> png;
    if (!cv::imencode(".png", shown, png)) throw Error("cannot encode '" + pic.string() + "'");
    write_file_atomic(pic, std::string(png.begin(), png.end()));
    std::printf("picture: %s\n", pic.string().c_str());
  });
}

}  // namespace handsight::cli
