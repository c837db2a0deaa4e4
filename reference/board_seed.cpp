// Seed 002 approaches 1 and 2, faithfully (see board_seed.hpp).
#include "board_seed.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace handsight::reference {

namespace {

// §2.1.2.1: H = 60 * H', S = C / V, V = M (H in degrees, S and V in 0..1).
void seed_hsv(double r, double g, double b, double& h, double& s) {
  const double M = std::max({r, g, b}), m = std::min({r, g, b}), C = M - m;
  double hp = 0;
  if (C == 0)
    hp = 0;
  else if (M == r)
    hp = std::fmod((g - b) / C, 6.0);
  else if (M == g)
    hp = (b - r) / C + 2;
  else
    hp = (r - g) / C + 4;
  h = 60 * hp;
  if (h < 0) h += 360;
  s = M == 0 ? 0 : C / M;
}

double gauss(const Gaussian2& g, double x0, double x1) {
  // The classifier's predict: the density with the inverse and determinant worked out per call.
  const cv::Matx22d inv = g.cov.inv();
  const double det = cv::determinant(g.cov);
  const double d0 = x0 - g.mean[0], d1 = x1 - g.mean[1];
  const double m = d0 * (inv(0, 0) * d0 + inv(0, 1) * d1) + d1 * (inv(1, 0) * d0 + inv(1, 1) * d1);
  return std::exp(-0.5 * m) / (2 * CV_PI * std::sqrt(det));
}

int find(std::vector<int>& parent, int x) {
  while (parent[static_cast<size_t>(x)] != x) x = parent[static_cast<size_t>(x)];
  return x;
}

}  // namespace

cv::Mat seed_skin_per_pixel(const cv::Mat& bgr, const SkinBayes& model) {
  cv::Mat out(bgr.size(), CV_8UC1);
  for (int y = 0; y < bgr.rows; ++y) {
    const auto* p = bgr.ptr<cv::Vec3b>(y);
    uchar* o = out.ptr<uchar>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      double h, s;
      seed_hsv(p[x][2] / 255.0, p[x][1] / 255.0, p[x][0] / 255.0, h, s);
      const double hh = model.unwrap(h / 2), ss = s * 255;  // the model's units (OpenCV 8-bit HSV)
      const double ps = gauss(model.skin, hh, ss) * model.prior_skin;
      const double po = gauss(model.other, hh, ss) * (1 - model.prior_skin);
      o[x] = ps > po ? 255 : 0;
    }
  }
  return out;
}

int seed_two_pass_label(const cv::Mat& binary, cv::Mat& labels) {
  labels = cv::Mat::zeros(binary.size(), CV_32S);
  std::vector<int> parent{0};
  for (int y = 0; y < binary.rows; ++y) {
    const uchar* b = binary.ptr<uchar>(y);
    int* l = labels.ptr<int>(y);
    const int* up = y > 0 ? labels.ptr<int>(y - 1) : nullptr;
    for (int x = 0; x < binary.cols; ++x) {
      if (!b[x]) continue;
      int nb[4] = {x > 0 ? l[x - 1] : 0, up && x > 0 ? up[x - 1] : 0, up ? up[x] : 0,
                   up && x + 1 < binary.cols ? up[x + 1] : 0};
      int m = 0;
      for (int v : nb)
        if (v && (!m || v < m)) m = v;
      if (!m) {
        m = static_cast<int>(parent.size());
        parent.push_back(m);
      } else {
        for (int v : nb)
          if (v) {
            const int a = find(parent, v), c = find(parent, m);
            if (a != c) parent[static_cast<size_t>(std::max(a, c))] = std::min(a, c);
          }
      }
      l[x] = m;
    }
  }
  std::vector<int> final_label(parent.size(), 0);
  int n = 0;
  for (size_t i = 1; i < parent.size(); ++i) {
    const int r = find(parent, static_cast<int>(i));
    if (r == static_cast<int>(i)) final_label[i] = ++n;
  }
  for (size_t i = 1; i < parent.size(); ++i) final_label[i] = final_label[static_cast<size_t>(find(parent, int(i)))];
  for (int y = 0; y < labels.rows; ++y) {
    int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) l[x] = final_label[static_cast<size_t>(l[x])];
  }
  return n;
}

SeedBoardResult seed_board_mono(const cv::Mat& bgr, const SkinBayes& model, const cv::ml::ANN_MLP& hand,
                                const cv::ml::ANN_MLP& gesture, int min_area) {
  SeedBoardResult r;
  const cv::Mat skin = seed_skin_per_pixel(bgr, model);
  cv::Mat labels;
  const int n = seed_two_pass_label(skin, labels);
  std::vector<int> area(static_cast<size_t>(n + 1), 0);
  std::vector<cv::Rect> box(static_cast<size_t>(n + 1));
  std::vector<int> x0(static_cast<size_t>(n + 1), 1 << 30), y0(x0), x1(static_cast<size_t>(n + 1), -1), y1(x1);
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const auto k = static_cast<size_t>(l[x]);
      if (!k) continue;
      ++area[k];
      x0[k] = std::min(x0[k], x), y0[k] = std::min(y0[k], y), x1[k] = std::max(x1[k], x), y1[k] = std::max(y1[k], y);
    }
  }
  for (int k = 1; k <= n; ++k) {
    const auto kk = static_cast<size_t>(k);
    if (area[kk] < min_area) continue;
    ++r.regions;
    const cv::Rect b(x0[kk], y0[kk], x1[kk] - x0[kk] + 1, y1[kk] - y0[kk] + 1);
    cv::Mat crop = (labels(b) == k);
    cv::Mat img;
    cv::resize(crop, img, {100, 100}, 0, 0, cv::INTER_NEAREST);
    cv::Mat f(1, 200, CV_32F, cv::Scalar(0));
    for (int y = 0; y < 100; ++y)
      for (int x = 0; x < 100; ++x)
        if (img.at<uchar>(y, x)) f.at<float>(0, y) += 0.01f, f.at<float>(0, 100 + x) += 0.01f;
    cv::Mat out;
    hand.predict(f, out);
    if (out.at<float>(0, 0) > out.at<float>(0, 1)) {
      ++r.hands;
      cv::Mat g;
      gesture.predict(f, g);
      cv::Point best;
      cv::minMaxLoc(g, nullptr, nullptr, nullptr, &best);
      if (r.digit < 0) r.digit = best.x;
    }
  }
  return r;
}

SeedBoardResult seed_board_stereo(const cv::Mat& left, const cv::Mat& right, const SkinBayes& model,
                                  const cv::ml::ANN_MLP& hand, const cv::ml::ANN_MLP& gesture, int min_area) {
  // Appendix B: grey, block matching with the seed's parameters over the whole pair.
  cv::Mat gl, gr, disp;
  cv::cvtColor(left, gl, cv::COLOR_BGR2GRAY);
  cv::cvtColor(right, gr, cv::COLOR_BGR2GRAY);
  auto bm = cv::StereoBM::create(128, 41);
  bm->setPreFilterSize(41);
  bm->setPreFilterCap(31);
  bm->setMinDisparity(-64);
  bm->setTextureThreshold(10);
  bm->setUniquenessRatio(15);
  bm->compute(gl, gr, disp);
  SeedBoardResult a = seed_board_mono(left, model, hand, gesture, min_area);
  const SeedBoardResult b = seed_board_mono(right, model, hand, gesture, min_area);
  a.regions += b.regions;
  return a;
}

}  // namespace handsight::reference
