// handsight calibrate palette --image IMG --box x,y,w,h --name NAME [--palette FILE] [--hue-sigmas K]
// Seed 000 §3.4: "drag a box over a coloured region ... the average and standard deviation are
// calculated and saved". Adds (or replaces) colour NAME in the palette YAML, prints its statistics
// and writes <palette folder>/<palette stem>_<NAME>.png: the image with the box and every pixel
// the updated palette assigns to NAME outlined.
#include <cstdio>
#include <filesystem>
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

}  // namespace

void register_calibrate_palette(Cli& cli) {
  struct Args {
    std::string image, box, name, palette = "palette.yaml";
    double hue_sigmas = 0;
    bool merge = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = cli.calibrate->add_subcommand(
      "palette", "measure a glove colour inside a box of an image and add it to a palette YAML (seed 000 §3.4)");
  cmd->add_option("--image", a->image, "image showing the glove (PNG/JPG)")->required();
  cmd->add_option("--box", a->box, "x,y,w,h of a box over the coloured patch")->required();
  cmd->add_option("--name", a->name, "colour name (replaces a colour of the same name)")->required();
  cmd->add_option("--palette", a->palette, "palette YAML to create or update")->capture_default_str();
  cmd->add_option("--hue-sigmas", a->hue_sigmas, "accept |hue - mean| <= K * std (sets the palette's hue_sigmas)");
  cmd->add_flag("--merge", a->merge, "widen an existing colour NAME to also accept this box (several lights) instead of replacing it");
  cmd->callback([a] {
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
    std::printf("box '%s': hue %.2f +- %.2f deg, S >= %.3f, V >= %.3f\n", c.name.c_str(), c.hue_mean, c.hue_std, c.sat_min, c.val_min);
    std::printf("colour %d '%s'%s: hue %.2f +- %.2f deg (accepts +- %.2f), S [%.3f, %.3f], V [%.3f, %.3f]\n", index,
                saved.name.c_str(), a->merge ? " (merged)" : "", saved.hue_mean, saved.hue_std, p.hue_sigmas * saved.hue_std,
                saved.sat_min, saved.sat_max, saved.val_min, saved.val_max);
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
