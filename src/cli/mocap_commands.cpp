// handsight mocap tune-skin — proposes the mocap app's HSV skin range (seed 001 §4.6: "a user
// would be able to configure the HSV range of values for their particular type of skin") from
// skin pixels: a box the user puts on their skin (--box), or the simulator's truth points.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "cli.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/io/sources.hpp"

namespace handsight::cli {

namespace {

struct TuneArgs {
  std::string source = "sim:mocap";
  std::string box;  ///< x,y,w,h
  int64_t frames = 30;
  std::string out;
};

cv::Rect parse_box(const std::string& s) {
  int x, y, w, h;
  char tail;
  if (std::sscanf(s.c_str(), "%d,%d,%d,%d%c", &x, &y, &w, &h, &tail) != 4 || w <= 0 || h <= 0 || x < 0 || y < 0)
    throw InputError("mocap tune-skin: --box '" + s + "' must be X,Y,W,H in pixels (W, H > 0)");
  return {x, y, w, h};
}

/// Skin sample points of a sim:mocap frame: the face centre and every hand keypoint.
void truth_points(const nlohmann::json& t, std::vector<std::pair<cv::Point, int>>& pts) {
  if (t.contains("head") && t["head"].value("visible_left", false))
    pts.emplace_back(
        cv::Point(cvRound(t["head"]["left"][0].get<double>()), cvRound(t["head"]["left"][1].get<double>())), 6);
  if (t.contains("hands"))
    for (const auto& h : t["hands"])
      for (const auto& k : h["keypoints2d_left"])
        pts.emplace_back(cv::Point(cvRound(k[0].get<double>()), cvRound(k[1].get<double>())), 3);
}

int pct(std::vector<int>& v, double q) {
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(i), v.end());
  return v[i];
}

void tune(const TuneArgs& a) {
  auto src = open_source(a.source);
  const bool use_box = !a.box.empty();
  const cv::Rect box = use_box ? parse_box(a.box) : cv::Rect();
  std::vector<int> H, S, V;
  std::vector<std::pair<cv::Point, int>> pts;
  Frame f;
  cv::Mat hsv;
  int64_t n = 0;
  for (; n < a.frames && src->read(f); ++n) {
    if (f.color.empty()) throw InputError("mocap tune-skin: '" + a.source + "' gives no colour frames");
    cv::cvtColor(f.color, hsv, cv::COLOR_BGR2HSV);
    const cv::Rect img(0, 0, hsv.cols, hsv.rows);
    auto take = [&](int x, int y) {
      const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
      // Hue is a circle: reds just below 180 count as negative, so a range through red stays one range.
      H.push_back(p[0] >= 150 ? p[0] - 180 : p[0]);
      S.push_back(p[1]);
      V.push_back(p[2]);
    };
    if (use_box) {
      if ((box & img) != box)
        throw InputError(fmt::format("mocap tune-skin: --box {},{},{},{} is outside the {}x{} frames", box.x, box.y,
                                     box.width, box.height, img.width, img.height));
      for (int y = box.y; y < box.y + box.height; ++y)
        for (int x = box.x; x < box.x + box.width; ++x) take(x, y);
    } else {
      if (!f.truth.is_object() || !f.truth.contains("hands"))
        throw InputError("mocap tune-skin: '" + a.source +
                         "' has no simulator truth to sample; put a box on your skin: --box X,Y,W,H");
      pts.clear();
      truth_points(f.truth, pts);
      for (const auto& [c, r] : pts)
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx)
            if (img.contains(c + cv::Point(dx, dy))) take(c.x + dx, c.y + dy);
    }
  }
  if (H.size() < 50)
    throw InputError(fmt::format("mocap tune-skin: only {} skin pixels sampled from '{}'", H.size(), a.source));
  // The 2nd-98th percentiles of hue, 2nd-99th of saturation, 1st-99th of value (outliers — eyes,
  // shadows, background between the fingers — left out), widened by a small margin.
  int h_lo = pct(H, 0.02) - 1, h_hi = pct(H, 0.98) + 1;
  const int s_lo = std::max(0, pct(S, 0.02) - 5), s_hi = std::min(255, pct(S, 0.99) + 5);
  const int v_lo = std::max(0, pct(V, 0.01) - 5), v_hi = pct(V, 0.99) > 235 ? 255 : pct(V, 0.99) + 10;
  const int h_min = h_lo < 0 ? 180 + h_lo : h_lo, h_max = std::clamp(h_hi, 0, 180);
  std::printf("mocap tune-skin: %zu skin pixels from %lld frames of %s (%s)\n", H.size(), static_cast<long long>(n),
              a.source.c_str(), use_box ? "the box" : "the simulator's truth points");
  const std::string sets =
      fmt::format("--set h_min={} --set h_max={} --set s_min={} --set s_max={} --set v_min={} --set v_max={}", h_min,
                  h_max, s_lo, s_hi, v_lo, v_hi);
  std::printf("proposed: %s\n", sets.c_str());
  if (!a.out.empty()) {
    cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "h_min" << h_min << "h_max" << h_max << "s_min" << s_lo << "s_max" << s_hi << "v_min" << v_lo << "v_max"
       << v_hi;
    write_file_atomic(a.out, fs.releaseAndGetString());
    std::printf("wrote %s (use: handsight run mocap --config %s)\n", a.out.c_str(), a.out.c_str());
  }
}

}  // namespace

void register_mocap_commands(Cli& cli) {
  auto* mocap = cli.root.add_subcommand("mocap", "the stereo motion capture (seed 001): skin tuning");
  mocap->require_subcommand(1);
  auto a = std::make_shared<TuneArgs>();
  auto* t = mocap->add_subcommand(
      "tune-skin", "propose the HSV skin range from a box on your skin (--box) or the simulator's truth points");
  t->add_option("--source,-s", a->source, "source (a camera, a video, or sim:mocap)")->capture_default_str();
  t->add_option("--box", a->box, "X,Y,W,H: a rectangle on skin only (your face or palm) in the (left) frame");
  t->add_option("--frames,-n", a->frames, "frames to sample")->capture_default_str();
  t->add_option("--out,-o", a->out, "write the range as a mocap config file (OpenCV YAML), atomically");
  t->callback([a] { tune(*a); });
}

}  // namespace handsight::cli
