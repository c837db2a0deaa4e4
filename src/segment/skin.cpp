// Bayes H x S skin classifier and its look-up table (see segment/skin.hpp).
#include "handsight/segment/skin.hpp"
#include "handsight/core/filestorage_guard.hpp"

#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight {

double Gaussian2::log_pdf(const cv::Vec2d& x) const {
  const double det = cov(0, 0) * cov(1, 1) - cov(0, 1) * cov(1, 0);
  const cv::Matx22d inv = cov.inv();
  const cv::Vec2d d = x - mean;
  const double m = d.dot(inv * d);
  return -0.5 * m - 0.5 * std::log(det) - std::log(2 * CV_PI);
}

double SkinBayes::unwrap(double h) const {
  // Into (-90, 90] around the centre in one step (a loop of 180s took for ever on a file's
  // hue_centre of 1e300: fuzz board_models timeout-64ea271d).
  const double d = std::remainder(h - hue_centre, 180.0);
  return hue_centre + d;
}

bool SkinBayes::is_skin(int h, int s) const {
  const cv::Vec2d x(unwrap(h), s);
  return std::log(prior_skin) + skin.log_pdf(x) > std::log(1 - prior_skin) + other.log_pdf(x);
}

void SkinBayes::add(const cv::Mat& bgr, const cv::Mat& mask, const cv::Mat& valid) {
  if (bgr.type() != CV_8UC3 || mask.size() != bgr.size() || mask.type() != CV_8UC1 ||
      (!valid.empty() && (valid.size() != bgr.size() || valid.type() != CV_8UC1)))
    throw InputError("skin: labelled pixels need a BGR image and a same-size 8-bit mask");
  for (auto& h : hs_hist)
    if (h.empty()) h = cv::Mat::zeros(180, 256, CV_64F);
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  for (int y = 0; y < hsv.rows; ++y) {
    const auto* p = hsv.ptr<cv::Vec3b>(y);
    const uchar* m = mask.ptr<uchar>(y);
    const uchar* v = valid.empty() ? nullptr : valid.ptr<uchar>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      if (v && !v[x]) continue;
      hs_hist[m[x] ? 1 : 0].at<double>(p[x][0], p[x][1]) += 1;
    }
  }
}

void SkinBayes::fit(double prior) {
  const char* names[2] = {"not-skin", "skin"};
  double n[2] = {0, 0};
  for (int c = 0; c < 2; ++c) {
    n[c] = hs_hist[c].empty() ? 0 : cv::sum(hs_hist[c])[0];
    if (n[c] < 10) throw InputError(fmt::format("skin: only {} {} pixels to fit (need 10 or more)", n[c], names[c]));
  }
  // Circular mean of the skin hue.
  double cs = 0, sn = 0;
  for (int h = 0; h < 180; ++h) {
    const double w = cv::sum(hs_hist[1].row(h))[0];
    cs += w * std::cos(h * CV_PI / 90), sn += w * std::sin(h * CV_PI / 90);
  }
  hue_centre = std::atan2(sn, cs) * 90 / CV_PI;
  if (hue_centre < 0) hue_centre += 180;
  for (int c = 0; c < 2; ++c) {
    double s1 = 0, sh = 0, ss = 0, shh = 0, shs = 0, sss = 0;
    for (int h = 0; h < 180; ++h) {
      const double hu = unwrap(h);
      const double* r = hs_hist[c].ptr<double>(h);
      for (int s = 0; s < 256; ++s) {
        const double w = r[s];
        if (w == 0) continue;
        s1 += w, sh += w * hu, ss += w * s, shh += w * hu * hu, shs += w * hu * s, sss += w * s * s;
      }
    }
    Gaussian2 g;
    g.mean = {sh / s1, ss / s1};
    // A floor on the variance (one level of quantisation) keeps the covariance invertible.
    g.cov = cv::Matx22d(shh / s1 - g.mean[0] * g.mean[0] + 0.25, shs / s1 - g.mean[0] * g.mean[1],
                        shs / s1 - g.mean[0] * g.mean[1], sss / s1 - g.mean[1] * g.mean[1] + 0.25);
    (c ? skin : other) = g;
  }
  prior_skin = prior > 0 && prior < 1 ? prior : n[1] / (n[0] + n[1]);
}

SkinLut::SkinLut(const SkinBayes& model) : model_(model), table_(180, 256, CV_8UC1) {
  for (int h = 0; h < 180; ++h)
    for (int s = 0; s < 256; ++s) table_.at<uchar>(h, s) = model_.is_skin(h, s) ? 255 : 0;
}

void SkinLut::classify(const cv::Mat& bgr, cv::Mat& mask, cv::Mat& hsv) const {
  if (table_.empty()) throw InputError("skin: the look-up table is empty (no model loaded)");
  if (bgr.type() != CV_8UC3) throw InputError("skin: needs a BGR colour image");
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  mask.create(bgr.size(), CV_8UC1);
  const uchar* t = table_.ptr<uchar>(0);
  for (int y = 0; y < bgr.rows; ++y) {
    const uchar* p = hsv.ptr<uchar>(y);
    uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < bgr.cols; ++x, p += 3) m[x] = t[p[0] * 256 + p[1]];
  }
}

namespace {
void write_gauss(cv::FileStorage& fs, const char* name, const Gaussian2& g) {
  fs << std::string(name) + "_mean" << cv::Mat(g.mean);
  fs << std::string(name) + "_cov" << cv::Mat(g.cov);
}
Gaussian2 read_gauss(const cv::FileNode& root, const std::string& name, const std::string& what) {
  Gaussian2 g;
  cv::Mat m, c;
  read_small_matrix(root[name + "_mean"], m, 2, what + ": '" + name + "_mean'");
  read_small_matrix(root[name + "_cov"], c, 4, what + ": '" + name + "_cov'");
  if (m.total() != 2 || c.total() != 4)
    throw InputError(
        fmt::format("{}: '{}_mean' (2 numbers) and '{}_cov' (2x2) are missing or malformed", what, name, name));
  m.convertTo(m, CV_64F), c.convertTo(c, CV_64F);
  g.mean = {m.at<double>(0), m.at<double>(1)};
  g.cov = cv::Matx22d(c.at<double>(0), c.at<double>(1), c.at<double>(2), c.at<double>(3));
  const double det = g.cov(0, 0) * g.cov(1, 1) - g.cov(0, 1) * g.cov(1, 0);
  if (!(g.cov(0, 0) > 0) || !(det > 0) || !std::isfinite(det))
    throw InputError(fmt::format("{}: '{}_cov' is not a positive definite covariance", what, name));
  return g;
}
}  // namespace

void SkinLut::save(const std::string& path, const std::string& made_by) const {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "kind"
     << "handsight.skin_bayes";
  fs << "made_by" << made_by;
  fs << "features"
     << "OpenCV 8-bit HSV: hue 0..179 (unwrapped around hue_centre), saturation 0..255";
  fs << "prior_skin" << model_.prior_skin << "hue_centre" << model_.hue_centre;
  write_gauss(fs, "skin", model_.skin);
  write_gauss(fs, "other", model_.other);
  write_file_atomic(path, fs.releaseAndGetString());
}

SkinLut SkinLut::load(const std::string& path) {
  try {
    return load_unchecked(path);
  } catch (const cv::Exception& e) {
    throw InputError("skin model '" + path + "': malformed (truncated? " + e.msg + ")");
  }
}

SkinLut SkinLut::load_unchecked(const std::string& path) {
  const std::string what = "skin model '" + path + "'";
  const std::string text = read_file(path);
  const cv::FileStorage fs = open_filestorage_text(text, what);
  std::string kind;
  fs["kind"] >> kind;
  if (kind != "handsight.skin_bayes")
    throw InputError(what + ": kind is '" + kind +
                     "', expected 'handsight.skin_bayes' (make one with 'handsight board train-skin')");
  SkinBayes m;
  if (fs["prior_skin"].empty() || fs["hue_centre"].empty())
    throw InputError(what + ": 'prior_skin' or 'hue_centre' is missing");
  fs["prior_skin"] >> m.prior_skin;
  fs["hue_centre"] >> m.hue_centre;
  if (!(m.prior_skin > 0 && m.prior_skin < 1)) throw InputError(what + ": 'prior_skin' must be in (0, 1)");
  if (!(m.hue_centre >= 0 && m.hue_centre <= 180)) throw InputError(what + ": 'hue_centre' must be in [0, 180]");
  m.skin = read_gauss(fs.root(), "skin", what);
  m.other = read_gauss(fs.root(), "other", what);
  return SkinLut(m);
}

}  // namespace handsight
