#include "handsight/segment/palette.hpp"
#include "handsight/core/filestorage_guard.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight {

namespace {

constexpr double kPi = 3.14159265358979323846;

/// Wrapped difference a - b in degrees, in (-180, 180].
double hue_diff(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

/// Classification of one HSV triple; the single definition used by the LUT and classify_direct.
uint8_t classify_hsv(const Palette& p, double h, double s, double v) {
  int best = -1;
  double best_score = 0;
  for (size_t i = 0; i < p.colors.size(); ++i) {
    const PaletteColor& c = p.colors[i];
    if (s < c.sat_min || s > c.sat_max || v < c.val_min || v > c.val_max) continue;
    const double d = std::abs(hue_diff(h, c.hue_mean));
    if (d > p.hue_sigmas * c.hue_std) continue;
    const double score = d / c.hue_std;
    if (best < 0 || score < best_score) {
      best = int(i);
      best_score = score;
    }
  }
  return uint8_t(best + 1);
}

double read_real(const cv::FileNode& n, const std::string& key, double fallback, const std::string& where) {
  const cv::FileNode v = n[key];
  if (v.empty() || v.isNone()) return fallback;
  if (!v.isReal() && !v.isInt()) throw InputError(where + ": '" + key + "' must be a number");
  return double(v);
}

}  // namespace

void bgr_to_hsv(uint8_t b, uint8_t g, uint8_t r, double& h, double& s, double& v) {
  const int mx = std::max({int(b), int(g), int(r)});
  const int mn = std::min({int(b), int(g), int(r)});
  const int c = mx - mn;
  v = mx / 255.0;
  s = mx > 0 ? double(c) / mx : 0.0;
  if (c == 0) {
    h = 0;
    return;
  }
  if (mx == r)
    h = 60.0 * double(int(g) - int(b)) / c;
  else if (mx == g)
    h = 120.0 + 60.0 * double(int(b) - int(r)) / c;
  else
    h = 240.0 + 60.0 * double(int(r) - int(g)) / c;
  if (h < 0) h += 360.0;
  if (h >= 360.0) h -= 360.0;
}

uint8_t classify_direct(const Palette& p, uint8_t b, uint8_t g, uint8_t r) {
  double h, s, v;
  bgr_to_hsv(b, g, r, h, s, v);
  return classify_hsv(p, h, s, v);
}

// ---------------------------------------------------------------- Palette

int Palette::find(const std::string& name) const {
  for (size_t i = 0; i < colors.size(); ++i)
    if (colors[i].name == name) return int(i);
  return -1;
}

int Palette::add_or_replace(const PaletteColor& c) {
  const int i = find(c.name);
  if (i >= 0) {
    colors[size_t(i)] = c;
    return i;
  }
  colors.push_back(c);
  return int(colors.size()) - 1;
}

int Palette::add_or_merge(const PaletteColor& c) {
  const int i = find(c.name);
  if (i < 0) return add_or_replace(c);
  PaletteColor& o = colors[size_t(i)];
  // Intervals on the circle as (start, length) with length <= 360; the union arc starts at the
  // one start from which the other interval's far end is nearest going counter-clockwise.
  const double k = hue_sigmas;
  const double a0 = o.hue_mean - k * o.hue_std, al = 2 * k * o.hue_std;
  const double b0 = c.hue_mean - k * c.hue_std, bl = 2 * k * c.hue_std;
  auto wrap = [](double x) { return std::fmod(std::fmod(x, 360.0) + 360.0, 360.0); };
  const double from_a = std::max(al, wrap(b0 - a0) + bl);  // start at a0, cover b
  const double from_b = std::max(bl, wrap(a0 - b0) + al);  // start at b0, cover a
  const double start = from_a <= from_b ? a0 : b0, len = std::min({from_a, from_b, 360.0});
  o.hue_mean = wrap(start + len / 2);
  o.hue_std = std::min(180.0, len / (2 * k));
  o.sat_min = std::min(o.sat_min, c.sat_min);
  o.sat_max = std::max(o.sat_max, c.sat_max);
  o.val_min = std::min(o.val_min, c.val_min);
  o.val_max = std::max(o.val_max, c.val_max);
  return i;
}

void Palette::validate(const std::string& what) const {
  if (!(hue_sigmas > 0 && hue_sigmas <= 36))
    throw InputError(what + ": hue_sigmas must be in (0, 36], got " + std::to_string(hue_sigmas));
  if (colors.size() > size_t(ColorLut::kMaxColors))
    throw InputError(what + ": at most " + std::to_string(ColorLut::kMaxColors) + " colours, got " +
                     std::to_string(colors.size()));
  std::set<std::string> names;
  for (size_t i = 0; i < colors.size(); ++i) {
    const PaletteColor& c = colors[i];
    const std::string w = what + ": colour " + std::to_string(i) + " ('" + c.name + "')";
    if (c.name.empty()) throw InputError(what + ": colour " + std::to_string(i) + " has no name");
    if (!names.insert(c.name).second) throw InputError(w + ": name used twice");
    if (!(c.hue_mean >= 0 && c.hue_mean < 360))
      throw InputError(w + ": hue_mean must be in [0, 360), got " + std::to_string(c.hue_mean));
    if (!(c.hue_std > 0 && c.hue_std <= 180))
      throw InputError(w + ": hue_std must be in (0, 180], got " + std::to_string(c.hue_std));
    auto check_range = [&](double lo, double hi, const char* key) {
      if (!(lo >= 0 && lo <= 1 && hi >= 0 && hi <= 1 && lo <= hi))
        throw InputError(w + ": " + key + "_min/" + key + "_max must satisfy 0 <= min <= max <= 1, got " +
                         std::to_string(lo) + ", " + std::to_string(hi));
    };
    check_range(c.sat_min, c.sat_max, "sat");
    check_range(c.val_min, c.val_max, "val");
  }
}

void Palette::save(const std::string& path) const {
  validate("palette '" + path + "'");
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs.writeComment("Handsight glove palette (seed 000 §3.4): per colour hue mean/std (degrees), S/V bounds [0,1].");
  fs << "hue_sigmas" << hue_sigmas;
  fs << "colors"
     << "[";
  for (const PaletteColor& c : colors) {
    fs << "{:"
       << "name" << c.name << "hue_mean" << c.hue_mean << "hue_std" << c.hue_std << "sat_min" << c.sat_min << "sat_max"
       << c.sat_max << "val_min" << c.val_min << "val_max" << c.val_max << "}";
  }
  fs << "]";
  write_file_atomic(path, fs.releaseAndGetString());
}

Palette Palette::load(const std::string& path) {
  const std::string what = "palette '" + path + "'";
  if (!std::filesystem::exists(path)) throw InputError(what + ": does not exist");
  const std::string text = read_file(path);
  const cv::FileStorage fs = open_filestorage_text(text, what);
  Palette p;
  try {
    p.hue_sigmas = read_real(fs.root(), "hue_sigmas", p.hue_sigmas, what);
    const cv::FileNode cs = fs["colors"];
    if (cs.empty() || cs.isNone()) throw InputError(what + ": no 'colors' list");
    if (!cs.isSeq()) throw InputError(what + ": 'colors' must be a list");
    int i = 0;
    for (const cv::FileNode n : cs) {
      const std::string w = what + ": colour " + std::to_string(i++);
      if (!n.isMap()) throw InputError(w + ": must be a map with name, hue_mean, hue_std, ...");
      PaletteColor c;
      if (!n["name"].isString()) throw InputError(w + ": 'name' must be a string");
      c.name = std::string(n["name"]);
      if (n["hue_mean"].empty()) throw InputError(w + " ('" + c.name + "'): 'hue_mean' is missing");
      c.hue_mean = read_real(n, "hue_mean", c.hue_mean, w);
      c.hue_std = read_real(n, "hue_std", c.hue_std, w);
      c.sat_min = read_real(n, "sat_min", c.sat_min, w);
      c.sat_max = read_real(n, "sat_max", c.sat_max, w);
      c.val_min = read_real(n, "val_min", c.val_min, w);
      c.val_max = read_real(n, "val_max", c.val_max, w);
      p.colors.push_back(c);
    }
  } catch (const cv::Exception& e) {
    throw InputError(what + ": " + std::string(e.err));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(what + ": " + std::string(e.what()));
  }
  p.validate(what);
  return p;
}

namespace {

void check_box(const cv::Mat& bgr, const cv::Rect& box) {
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw InputError("palette calibration: image must be a non-empty 8-bit BGR image");
  const cv::Rect full(0, 0, bgr.cols, bgr.rows);
  if (box.width <= 0 || box.height <= 0 || (box & full) != box)
    throw InputError("palette calibration: box " + std::to_string(box.x) + "," + std::to_string(box.y) + "," +
                     std::to_string(box.width) + "," + std::to_string(box.height) + " is not inside the " +
                     std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + " image");
}

/// HSV of the box's coloured pixels (S >= kCalibrationMinSat, V >= kCalibrationMinVal).
void coloured_pixels(const cv::Mat& bgr, const cv::Rect& box, std::vector<double>& hues, std::vector<double>& sats,
                     std::vector<double>& vals) {
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* row = bgr.ptr<uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      double h, s, v;
      bgr_to_hsv(row[3 * x], row[3 * x + 1], row[3 * x + 2], h, s, v);
      if (s < Palette::kCalibrationMinSat || v < Palette::kCalibrationMinVal) continue;
      hues.push_back(h);
      sats.push_back(s);
      vals.push_back(v);
    }
  }
}

double circular_mean_deg(const std::vector<double>& hues) {
  double sx = 0, sy = 0;
  for (double h : hues) sx += std::cos(h * kPi / 180), sy += std::sin(h * kPi / 180);
  double mean = std::atan2(sy, sx) * 180 / kPi;
  if (mean < 0) mean += 360;
  if (mean >= 360) mean -= 360;
  return mean;
}

double percentile(std::vector<double> v, double q) {
  const size_t k = std::min(v.size() - 1, size_t(q * double(v.size())));
  std::nth_element(v.begin(), v.begin() + long(k), v.end());
  return v[k];
}

std::string no_pixel_message(const std::string& what, const std::string& name) {
  return "palette calibration: " + what +
         " holds no saturated pixel (S >= " + std::to_string(Palette::kCalibrationMinSat) + ") for colour '" + name +
         "'";
}

}  // namespace

PaletteColor Palette::from_region(const cv::Mat& bgr, const cv::Rect& box, const std::string& name) {
  check_box(bgr, box);
  if (name.empty()) throw InputError("palette calibration: the colour needs a name");
  std::vector<double> hues, sats, vals;
  coloured_pixels(bgr, box, hues, sats, vals);
  if (hues.empty())
    throw InputError(no_pixel_message("box " + std::to_string(box.x) + "," + std::to_string(box.y) + "," +
                                          std::to_string(box.width) + "," + std::to_string(box.height),
                                      name));
  PaletteColor c;
  c.name = name;
  c.hue_mean = circular_mean_deg(hues);
  double ss = 0;
  for (double h : hues) ss += hue_diff(h, c.hue_mean) * hue_diff(h, c.hue_mean);
  c.hue_std = std::max(1.5, std::sqrt(ss / double(hues.size())));
  c.sat_min = std::max(0.1, 0.5 * percentile(sats, 0.05));
  c.sat_max = 1.0;
  c.val_min = std::max(0.08, 0.5 * percentile(vals, 0.05));
  c.val_max = 1.0;
  return c;
}

PaletteColor Palette::from_regions(const std::vector<std::pair<cv::Mat, cv::Rect>>& boxes, const std::string& name,
                                   double hue_sigmas, int* boxes_used) {
  if (name.empty()) throw InputError("palette calibration: the colour needs a name");
  if (!(hue_sigmas > 0 && hue_sigmas <= 36)) throw InputError("palette calibration: hue_sigmas must be in (0, 36]");
  // Boxes that landed mostly on white cloth (a patch hidden under its centroid) are dropped
  // first: a box whose median saturation is below 0.6 x the median of the boxes' medians.
  std::vector<std::vector<double>> bh(boxes.size()), bs(boxes.size()), bv(boxes.size());
  std::vector<double> box_median_s;
  for (size_t i = 0; i < boxes.size(); ++i) {
    check_box(boxes[i].first, boxes[i].second);
    coloured_pixels(boxes[i].first, boxes[i].second, bh[i], bs[i], bv[i]);
    if (!bs[i].empty()) box_median_s.push_back(percentile(bs[i], 0.5));
  }
  const double typical_s = box_median_s.empty() ? 0.0 : percentile(box_median_s, 0.5);
  if (boxes_used) *boxes_used = 0;
  std::vector<double> hues, sats, vals;
  for (size_t i = 0; i < boxes.size(); ++i) {
    if (bs[i].empty() || percentile(bs[i], 0.5) < 0.6 * typical_s) continue;
    if (boxes_used) ++*boxes_used;
    hues.insert(hues.end(), bh[i].begin(), bh[i].end());
    sats.insert(sats.end(), bs[i].begin(), bs[i].end());
    vals.insert(vals.end(), bv[i].begin(), bv[i].end());
  }
  if (hues.empty()) throw InputError(no_pixel_message(std::to_string(boxes.size()) + " boxes", name));
  // The colour's hue is the mode of the pooled hues (1-degree histogram smoothed over +-5
  // degrees): boxes that landed on another colour are a minority and fall outside +-30 degrees
  // of it. The window is then measured on the pixels within those 30 degrees only.
  std::vector<double> hist(360, 0.0);
  for (double h : hues) hist[static_cast<size_t>(std::min(359.0, std::floor(h)))] += 1;
  int mode = 0;
  double best = -1;
  for (int b = 0; b < 360; ++b) {
    double sum = 0;
    for (int k = -5; k <= 5; ++k) sum += hist[static_cast<size_t>((b + k + 360) % 360)];
    if (sum > best) best = sum, mode = b;
  }
  std::vector<double> kept_h, kept_s, kept_v;
  for (size_t i = 0; i < hues.size(); ++i)
    if (std::abs(hue_diff(hues[i], mode + 0.5)) <= 30.0)
      kept_h.push_back(hues[i]), kept_s.push_back(sats[i]), kept_v.push_back(vals[i]);
  hues.swap(kept_h), sats.swap(kept_s), vals.swap(kept_v);
  const double mean = circular_mean_deg(hues);
  std::vector<double> d(hues.size());
  for (size_t i = 0; i < hues.size(); ++i) d[i] = hue_diff(hues[i], mean);
  const double lo = percentile(d, 0.005) - 2.0, hi = percentile(d, 0.995) + 2.0;
  PaletteColor c;
  c.name = name;
  c.hue_mean = std::fmod(mean + (lo + hi) / 2 + 360.0, 360.0);
  c.hue_std = std::clamp((hi - lo) / 2 / hue_sigmas, 1e-3, 180.0);
  c.sat_min = std::clamp(percentile(sats, 0.01) - 0.05, kCalibrationMinSat, 1.0);
  c.sat_max = 1.0;
  c.val_min = std::clamp(0.8 * percentile(vals, 0.01), 0.08, 1.0);
  c.val_max = 1.0;
  return c;
}

// ---------------------------------------------------------------- ColorLut

void ColorLut::build(const Palette& p, int bits) {
  if (bits < 4 || bits > 8)
    throw InputError("colour LUT: bits per channel must be in [4, 8], got " + std::to_string(bits));
  p.validate();
  bits_ = bits;
  shift_ = 8 - bits;
  num_colors_ = int(p.colors.size());
  const int n = 1 << bits;
  table_.assign(size_t(1) << (3 * bits), 0);
  coarse_.assign(size_t(1) << 15 >> 6, 0);
  min_chroma_ = 256;
  if (p.colors.empty()) return;
  // Every block of 8 per channel holding a non-zero entry (a quantised cell of side 2^shift <= 8
  // lies in one block; at 4 bits, side 16, it spans 2 per channel and marks them all).
  struct MarkCoarse {
    std::vector<uint64_t>& bits;
    int side;
    void operator()(int b0, int g0, int r0) const {
      for (int r = r0; r < r0 + side; r += 8)
        for (int g = g0; g < g0 + side; g += 8)
          for (int b = b0; b < b0 + side; b += 8) {
            const size_t i = ColorLut::coarse_index(uint32_t(b), uint32_t(g), uint32_t(r));
            bits[i >> 6] |= uint64_t(1) << (i & 63);
          }
    }
  } const mark{coarse_, std::max(1 << shift_, 8)};
  const int half = shift_ > 0 ? (1 << (shift_ - 1)) : 0;  // a quantised cell is classified by its centre
  uint8_t* out = table_.data();
  // Smallest chroma of any pixel whose entry is non-zero: a cell of side 2^shift holds pixels
  // whose chroma is up to 2^shift - 1 below (or above) the centre's.
  auto note_chroma = [&](int b, int g, int r) {
    const int c = std::max({b, g, r}) - std::min({b, g, r}) - ((1 << shift_) - 1);
    min_chroma_ = std::min(min_chroma_, std::max(0, c));
  };
  if (p.colors.size() > 64) {  // rare: no bit masks, classify every entry directly
    for (int qr = 0; qr < n; ++qr)
      for (int qg = 0; qg < n; ++qg)
        for (int qb = 0; qb < n; ++qb, ++out) {
          const int b = (qb << shift_) + half, g = (qg << shift_) + half, r = (qr << shift_) + half;
          *out = classify_direct(p, uint8_t(b), uint8_t(g), uint8_t(r));
          if (*out) note_chroma(b, g, r), mark(qb << shift_, qg << shift_, qr << shift_);
        }
    return;
  }
  // The rule is separable: S and V depend only on (max, min); H depends only on which channel is
  // the max, the signed numerator and the chroma (bgr_to_hsv). Bit masks of the colours that
  // accept each part are tabulated with the same arithmetic as classify_direct, so the table is
  // identical to it; only entries that two colours accept fall back to classify_direct (nearest).
  std::vector<uint64_t> sv_ok(256 * 256, 0);  // [max * 256 + min]
  for (int mx = 0; mx < 256; ++mx)
    for (int mn = 0; mn <= mx; ++mn) {
      const double v = mx / 255.0, s = mx > 0 ? double(mx - mn) / mx : 0.0;
      uint64_t m = 0;
      for (size_t i = 0; i < p.colors.size(); ++i) {
        const PaletteColor& c = p.colors[i];
        if (s >= c.sat_min && s <= c.sat_max && v >= c.val_min && v <= c.val_max) m |= uint64_t(1) << i;
      }
      sv_ok[size_t(mx) * 256 + size_t(mn)] = m;
    }
  // hue_ok[(which * 511 + numerator + 255) * 256 + chroma], which: 0 = r max, 1 = g max, 2 = b max.
  std::vector<uint64_t> hue_ok(size_t(3) * 511 * 256, 0);
  for (int which = 0; which < 3; ++which)
    for (int num = -255; num <= 255; ++num)
      for (int chroma = 0; chroma < 256; ++chroma) {
        if (std::abs(num) > chroma) continue;
        double h = 0;
        if (chroma > 0) {
          h = 120.0 * which + 60.0 * double(num) / chroma;  // as bgr_to_hsv (0.0 + x == x exactly)
          if (h < 0) h += 360.0;
          if (h >= 360.0) h -= 360.0;
        }
        uint64_t m = 0;
        for (size_t i = 0; i < p.colors.size(); ++i) {
          const PaletteColor& c = p.colors[i];
          if (std::abs(hue_diff(h, c.hue_mean)) <= p.hue_sigmas * c.hue_std) m |= uint64_t(1) << i;
        }
        hue_ok[(size_t(which) * 511 + size_t(num + 255)) * 256 + size_t(chroma)] = m;
      }
  for (int qr = 0; qr < n; ++qr) {
    const int r = (qr << shift_) + half;
    for (int qg = 0; qg < n; ++qg) {
      const int g = (qg << shift_) + half;
      for (int qb = 0; qb < n; ++qb, ++out) {
        const int b = (qb << shift_) + half;
        const int mx = std::max({b, g, r}), mn = std::min({b, g, r});
        const uint64_t sv = sv_ok[size_t(mx) * 256 + size_t(mn)];
        if (sv == 0) continue;
        int which, num;
        if (mx == r)
          which = 0, num = g - b;
        else if (mx == g)
          which = 1, num = b - r;
        else
          which = 2, num = r - g;
        const uint64_t m = sv & hue_ok[(size_t(which) * 511 + size_t(num + 255)) * 256 + size_t(mx - mn)];
        if (m == 0) continue;
        if ((m & (m - 1)) == 0)
          *out = uint8_t(1 + __builtin_ctzll(m));
        else
          *out = classify_direct(p, uint8_t(b), uint8_t(g), uint8_t(r));
        if (*out) note_chroma(b, g, r), mark(qb << shift_, qg << shift_, qr << shift_);
      }
    }
  }
}

void ColorLut::classify_image(const cv::Mat& bgr, cv::Mat& classes) const {
  if (bgr.type() != CV_8UC3) throw InputError("colour LUT: expected an 8-bit BGR image");
  classes.create(bgr.size(), CV_8U);
  for (int y = 0; y < bgr.rows; ++y) {
    const uint8_t* in = bgr.ptr<uint8_t>(y);
    uint8_t* o = classes.ptr<uint8_t>(y);
    for (int x = 0; x < bgr.cols; ++x, in += 3) o[x] = classify(in[0], in[1], in[2]);
  }
}

}  // namespace handsight
