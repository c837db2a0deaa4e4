// Ray-cast rendering base for the rig scenes: per-pixel ray tables, ellipsoids, capsules,
// plane maps and the sensor model (exposure, gain, white balance, noise, blur, JPEG).
#include "handsight/sim/rig_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight::sim {

namespace {

uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
double hash_unit(uint64_t seed, int64_t k) {  // in [-1, 1]
  const uint64_t h = mix64(seed * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(k) * 0xD1B54A32D192ED03ull + 1);
  return static_cast<double>(h >> 11) / static_cast<double>(1ull << 53) * 2.0 - 1.0;
}
}  // namespace

double smooth_noise(uint64_t seed, double t) {
  const double f = std::floor(t);
  const auto k = static_cast<int64_t>(f);
  const double a = hash_unit(seed, k), b = hash_unit(seed, k + 1);
  const double s = (1 - std::cos((t - f) * CV_PI)) * 0.5;
  return a + (b - a) * s;
}

cv::Matx33d rig_rotation_deg(double rx, double ry, double rz) {
  const double a = rx * CV_PI / 180, b = ry * CV_PI / 180, c = rz * CV_PI / 180;
  const cv::Matx33d Rx(1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a));
  const cv::Matx33d Ry(std::cos(b), 0, std::sin(b), 0, 1, 0, -std::sin(b), 0, std::cos(b));
  const cv::Matx33d Rz(std::cos(c), -std::sin(c), 0, std::sin(c), std::cos(c), 0, 0, 0, 1);
  return Rz * Ry * Rx;
}

cv::Matx33d look_rotation(const cv::Vec3d& forward, const cv::Vec3d& up) {
  // Columns are the new frame's x (right), y (down), z (forward) axes.
  const cv::Vec3d z = cv::normalize(forward);
  cv::Vec3d x = cv::normalize((-up).cross(z));
  const cv::Vec3d y = z.cross(x);
  return cv::Matx33d(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
}

void View::reset(const CameraModel& cam) {
  cam_ = cam;
  const int w = cam.size.width, h = cam.size.height;
  std::vector<cv::Point2f> px;
  px.reserve(static_cast<size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) px.emplace_back(static_cast<float>(x), static_cast<float>(y));
  std::vector<cv::Point2f> und;
  // Many iterations: the render must agree with CameraModel::project to well under 0.1 px.
  cv::undistortPoints(px, und, cv::Mat(cam.K), cv::Mat(cam.dist), cv::noArray(), cv::noArray(),
                          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 1e-10));
  rays_.create(h, w, CV_32FC2);
  for (int y = 0; y < h; ++y) {
    auto* row = rays_.ptr<cv::Vec2f>(y);
    for (int x = 0; x < w; ++x) row[x] = cv::Vec2f(und[static_cast<size_t>(y) * w + x].x, und[static_cast<size_t>(y) * w + x].y);
  }
  color.create(h, w, CV_8UC3);
  z.create(h, w, CV_32FC1);
  label.create(h, w, CV_8UC1);
  clear();
}

void View::clear(const cv::Vec3b& bg) {
  color.setTo(cv::Scalar(bg[0], bg[1], bg[2]));
  z.setTo(0);
  label.setTo(0);
}

namespace {
// Unclipped pixel box of a sphere; `full` when it reaches behind/near the camera.
cv::Rect2d sphere_box(const CameraModel& cam, const cv::Point3d& c, double radius, bool& full) {
  full = false;
  if (c.z - radius < 20.0) {
    full = true;
    return {};
  }
  // Pinhole projection for the box (distortion within the frame moves points by less
  // than the 30% margin; far outside it the polynomial is meaningless).
  const double x = c.x / c.z, y = c.y / c.z;
  const double r2 = x * x + y * y;
  const cv::Point2d p = r2 < 1.0 ? cam.project(c) : cv::Point2d(cam.fx() * x + cam.K(0, 2), cam.fy() * y + cam.K(1, 2));
  const double r = std::max(cam.fx(), cam.fy()) * radius / (c.z - radius) * 1.3 + 3.0;
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
    full = true;
    return {};
  }
  return {p.x - r, p.y - r, 2 * r + 1, 2 * r + 1};
}
cv::Rect clip_box(const cv::Rect2d& b, cv::Size s) {
  const double x0 = std::max(0.0, std::floor(b.x)), y0 = std::max(0.0, std::floor(b.y));
  const double x1 = std::min<double>(s.width, std::ceil(b.x + b.width) + 1), y1 = std::min<double>(s.height, std::ceil(b.y + b.height) + 1);
  if (x1 <= x0 || y1 <= y0) return {};
  return {static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0), static_cast<int>(y1 - y0)};
}
}  // namespace

cv::Rect View::bounds_of_sphere(const cv::Point3d& c, double radius) const {
  if (c.z + radius <= 1.0) return {};
  bool full = false;
  const cv::Rect2d b = sphere_box(cam_, c, radius, full);
  if (full) return {0, 0, cam_.size.width, cam_.size.height};
  return clip_box(b, cam_.size);
}

cv::Rect View::bounds_of_capsule(const cv::Point3d& a, const cv::Point3d& b, double radius) const {
  if (a.z + radius <= 1.0 && b.z + radius <= 1.0) return {};
  bool fa = false, fb = false;
  const cv::Rect2d ba = sphere_box(cam_, a, radius, fa), bb = sphere_box(cam_, b, radius, fb);
  if (fa || fb) return {0, 0, cam_.size.width, cam_.size.height};
  return clip_box(ba | bb, cam_.size);
}

cv::Vec3f lambert(const cv::Vec3f& albedo, const cv::Vec3d& n, const cv::Vec3d& to_light, double ambient) {
  const double d = std::max(0.0, n.dot(to_light));
  const float k = static_cast<float>(ambient + (1 - ambient) * d);
  return albedo * k;
}

static inline cv::Vec3b to_bgr(const cv::Vec3f& c) {
  return cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]), cv::saturate_cast<uchar>(c[2]));
}

int draw_ellipsoid(View& v, const Ellipsoid& e, uint8_t label, const Shader& shade) {
  const double rmax = std::max({e.radii[0], e.radii[1], e.radii[2]});
  const cv::Rect box = v.bounds_of_sphere(to_point(e.pose.t), rmax);
  if (box.empty()) return 0;
  const cv::Matx33d Rt = e.pose.R.t();
  const cv::Vec3d inv_r(1 / e.radii[0], 1 / e.radii[1], 1 / e.radii[2]);
  const cv::Vec3d o = -(Rt * e.pose.t);  // camera centre in the local frame
  const cv::Vec3d os(o[0] * inv_r[0], o[1] * inv_r[1], o[2] * inv_r[2]);
  const cv::Vec3d ex(Rt(0, 0), Rt(1, 0), Rt(2, 0)), ey(Rt(0, 1), Rt(1, 1), Rt(2, 1)), ez(Rt(0, 2), Rt(1, 2), Rt(2, 2));
  const double c = os.dot(os) - 1.0;
  if (c <= 0) return 0;  // camera inside
  int n = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const auto* ray = v.rays().ptr<cv::Vec2f>(y);
    auto* zr = v.z.ptr<float>(y);
    auto* cr = v.color.ptr<cv::Vec3b>(y);
    auto* lr = v.label.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      const cv::Vec3d dl = ex * ray[x][0] + ey * ray[x][1] + ez;  // local direction of (rx, ry, 1)
      const cv::Vec3d ds(dl[0] * inv_r[0], dl[1] * inv_r[1], dl[2] * inv_r[2]);
      const double a = ds.dot(ds), b = os.dot(ds);
      const double disc = b * b - a * c;
      if (disc < 0) continue;
      const double s = (-b - std::sqrt(disc)) / a;  // = camera z, since the ray has z = 1
      if (s <= 0 || (zr[x] > 0 && s >= zr[x])) continue;
      const cv::Vec3d p = o + dl * s;
      cv::Vec3d nl(p[0] * inv_r[0] * inv_r[0], p[1] * inv_r[1] * inv_r[1], p[2] * inv_r[2] * inv_r[2]);
      const cv::Vec3d nc = cv::normalize(e.pose.R * nl);
      zr[x] = static_cast<float>(s);
      cr[x] = to_bgr(shade(p, nc));
      lr[x] = label;
      ++n;
    }
  }
  return n;
}

int draw_capsule(View& v, const Capsule& cap, uint8_t label, const Shader& shade) {
  const cv::Rect box = v.bounds_of_capsule(cap.a, cap.b, cap.radius);
  if (box.empty()) return 0;
  const cv::Vec3d A = to_vec(cap.a), B = to_vec(cap.b), ba = B - A;
  const double r = cap.radius, baba = ba.dot(ba);
  const cv::Vec3d oa = -A, ob = -B;  // ray origin (camera centre) minus the ends
  const double baoa = ba.dot(oa), oaoa = oa.dot(oa), obob = ob.dot(ob);
  int n = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const auto* ray = v.rays().ptr<cv::Vec2f>(y);
    auto* zr = v.z.ptr<float>(y);
    auto* cr = v.color.ptr<cv::Vec3b>(y);
    auto* lr = v.label.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      cv::Vec3d rd(ray[x][0], ray[x][1], 1.0);
      const double len = std::sqrt(rd.dot(rd));
      rd /= len;
      // Capsule intersection (after I. Quilez): cylinder body, then the end spheres.
      const double bard = ba.dot(rd), rdoa = rd.dot(oa);
      const double qa = baba - bard * bard, qb = baba * rdoa - baoa * bard, qc = baba * oaoa - baoa * baoa - r * r * baba;
      double t = -1;
      const double h = qb * qb - qa * qc;
      if (h >= 0 && qa > 1e-12) {
        const double t0 = (-qb - std::sqrt(h)) / qa;
        const double yy = baoa + t0 * bard;
        if (yy > 0 && yy < baba) {
          t = t0;
        } else {
          const bool at_a = yy <= 0;
          const double b2 = rd.dot(at_a ? oa : ob), c2 = (at_a ? oaoa : obob) - r * r;
          const double h2 = b2 * b2 - c2;
          if (h2 > 0) t = -b2 - std::sqrt(h2);
        }
      }
      if (t <= 0) continue;
      const double zc = t * rd[2];
      if (zr[x] > 0 && zc >= zr[x]) continue;
      const cv::Vec3d p = rd * t;
      const cv::Vec3d pa = p - A;
      const double hh = std::clamp(pa.dot(ba) / baba, 0.0, 1.0);
      const cv::Vec3d nrm = (pa - ba * hh) * (1.0 / r);
      zr[x] = static_cast<float>(zc);
      cr[x] = to_bgr(shade(p, nrm));
      lr[x] = label;
      ++n;
    }
  }
  return n;
}

PlaneMap map_plane(const View& view, const cv::Point3d& origin, const cv::Vec3d& au, const cv::Vec3d& av) {
  PlaneMap m;
  const cv::Size s = view.size();
  m.u.create(s, CV_32FC1);
  m.v.create(s, CV_32FC1);
  m.z.create(s, CV_32FC1);
  const cv::Vec3d O = to_vec(origin), n = au.cross(av);
  const double nO = n.dot(O);
  // Solve X - O = u au + v av in the least-squares sense (exact on the plane).
  const double g11 = au.dot(au), g12 = au.dot(av), g22 = av.dot(av), det = g11 * g22 - g12 * g12;
  for (int y = 0; y < s.height; ++y) {
    const auto* ray = view.rays().ptr<cv::Vec2f>(y);
    auto* ur = m.u.ptr<float>(y);
    auto* vr = m.v.ptr<float>(y);
    auto* zr = m.z.ptr<float>(y);
    for (int x = 0; x < s.width; ++x) {
      const cv::Vec3d d(ray[x][0], ray[x][1], 1.0);
      const double nd = n.dot(d);
      const double t = std::abs(nd) > 1e-12 ? nO / nd : -1;
      if (t <= 0) {
        ur[x] = vr[x] = -1e6f;
        zr[x] = 0;
        continue;
      }
      const cv::Vec3d q = d * t - O;
      const double b1 = q.dot(au), b2 = q.dot(av);
      ur[x] = static_cast<float>((g22 * b1 - g12 * b2) / det);
      vr[x] = static_cast<float>((g11 * b2 - g12 * b1) / det);
      zr[x] = static_cast<float>(t);
    }
  }
  return m;
}

SensorModel drifted(const SensorModel& base, int64_t index, uint64_t seed) {
  SensorModel m = base;
  const double t = index / 90.0;  // changes over a few seconds at 30 fps
  m.exposure *= 1.0 + 0.06 * smooth_noise(seed ^ 0x1111, t);
  m.white[0] *= 1.0 + 0.04 * smooth_noise(seed ^ 0x2222, t * 0.7);
  m.white[2] *= 1.0 + 0.04 * smooth_noise(seed ^ 0x3333, t * 0.7);
  return m;
}

SensorPipeline::SensorPipeline(cv::Size size, uint64_t seed) {
  bank_.create(size.height + kMargin, size.width + kMargin, CV_16SC3);
  cv::RNG rng(seed ^ 0x5EED5EED5EEDull);
  rng.fill(bank_, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(16));
}

void SensorPipeline::apply(cv::Mat& bgr, const SensorModel& m, cv::RNG& rng) const {
  CV_Assert(bgr.type() == CV_8UC3 && bgr.cols + kMargin == bank_.cols && bgr.rows + kMargin == bank_.rows);
  const double k = m.exposure * m.gain;
  const cv::Matx33f gains(static_cast<float>(k * m.white[0]), 0, 0, 0, static_cast<float>(k * m.white[1]), 0, 0, 0,
                          static_cast<float>(k * m.white[2]));
  cv::transform(bgr, bgr, gains);
  const double sigma = m.noise_sigma * std::sqrt(m.gain);
  if (sigma > 0) {
    const int ox = rng.uniform(0, kMargin), oy = rng.uniform(0, kMargin);
    const cv::Mat noise = bank_(cv::Rect(ox, oy, bgr.cols, bgr.rows));
    // In 1/16 grey levels: 16 * bgr + sigma * noise, then back with saturation.
    bgr.convertTo(scratch_, CV_16SC3, 16.0);
    cv::addWeighted(scratch_, 1.0, noise, sigma, 0.0, scratch_, CV_16S);
    scratch_.convertTo(bgr, CV_8UC3, 1.0 / 16.0);
  }
  if (m.jpeg_quality > 0) {
    std::vector<uchar> buf;
    cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, m.jpeg_quality});
    cv::imdecode(buf, cv::IMREAD_COLOR, &bgr);
  }
}

void motion_blur(cv::Mat& bgr, cv::Rect rect, cv::Point2d vel) {
  const double len = std::hypot(vel.x, vel.y);
  if (len < 1.5) return;
  const int L = std::min(31, static_cast<int>(std::ceil(len)) | 1);
  cv::Mat k = cv::Mat::zeros(L, L, CV_32F);
  const double ux = vel.x / len, uy = vel.y / len;
  const int samples = 4 * L;
  for (int i = 0; i < samples; ++i) {
    const double s = (i / (samples - 1.0) - 0.5) * (L - 1);
    const int x = cvRound(L / 2 + s * ux), y = cvRound(L / 2 + s * uy);
    k.at<float>(std::clamp(y, 0, L - 1), std::clamp(x, 0, L - 1)) += 1.0f;
  }
  k /= cv::sum(k)[0];
  const cv::Rect big = cv::Rect(rect.x - L, rect.y - L, rect.width + 2 * L, rect.height + 2 * L) &
                       cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (big.empty()) return;
  cv::Mat roi = bgr(big);
  cv::Mat out;
  cv::filter2D(roi, out, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  out.copyTo(roi);
}

StereoRig make_stereo_rig(cv::Size size, double hfov_deg, double baseline_mm, double toe_in_deg, int variant) {
  StereoRig rig;
  rig.left = CameraModel::from_hfov(size, hfov_deg);
  rig.right = rig.left;
  const double s = size.width / 640.0;
  const double v = variant % 2 == 0 ? 1.0 : -1.0;
  // Per-camera lens distortion and small intrinsic differences, as a real pair has.
  rig.left.dist = {-0.11 * v, 0.045, 0.0006, -0.0004, 0.0};
  rig.right.dist = {-0.085, 0.03 * v, -0.0005, 0.0007, -0.004};
  rig.left.K(0, 2) += 3.5 * s;
  rig.left.K(1, 2) -= 2.0 * s;
  rig.right.K(0, 0) *= 1.007;
  rig.right.K(1, 1) *= 1.006;
  rig.right.K(0, 2) -= 4.0 * s;
  rig.right.K(1, 2) += 2.5 * s;
  // Left camera turned inwards (towards +x) by toe_in, right camera by -toe_in (about y).
  const cv::Matx33d Rl = rig_rotation_deg(0.15, toe_in_deg, 0.1);      // left camera -> rig frame
  const cv::Matx33d Rr = rig_rotation_deg(-0.1, -toe_in_deg, -0.2);   // right camera -> rig frame
  const cv::Vec3d Cl(-baseline_mm / 2, 0, 0), Cr(baseline_mm / 2, 0.4, -0.6);
  // X_rig = Rl X_l + Cl = Rr X_r + Cr  =>  X_r = Rr^T Rl X_l + Rr^T (Cl - Cr).
  rig.R = Rr.t() * Rl;
  rig.T = Rr.t() * (Cl - Cr);
  return rig;
}

cv::Mat load_sample_photo(const std::string& name) {
  const std::string path = "/usr/share/doc/opencv-doc/examples/data/" + name;
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw SourceError("sample photo '" + path + "': missing or unreadable (install the Debian package opencv-doc)");
  return m;
}

SensorModel sensor_options(const SceneOptions& o, const SensorModel& d) {
  SensorModel m = d;
  m.noise_sigma = number_option(o, "noise", d.noise_sigma, 0, 50);
  m.jpeg_quality = int_option(o, "jpeg", d.jpeg_quality, 0, 100);
  m.gain = number_option(o, "gain", d.gain, 0.1, 8);
  return m;
}

int int_option(const SceneOptions& o, const std::string& key, int fallback, int lo, int hi) {
  const double v = o.spec.option_number(key, fallback);
  if (v != std::floor(v) || v < lo || v > hi)
    throw InputError("sim:" + o.spec.arg + ": option '" + key + "=" + o.spec.option(key, "") + "' must be an integer in " +
                     std::to_string(lo) + ".." + std::to_string(hi));
  return static_cast<int>(v);
}

double number_option(const SceneOptions& o, const std::string& key, double fallback, double lo, double hi) {
  const double v = o.spec.option_number(key, fallback);
  if (!(v >= lo && v <= hi))
    throw InputError("sim:" + o.spec.arg + ": option '" + key + "=" + o.spec.option(key, "") + "' must be within " +
                     cv::format("%g..%g", lo, hi));
  return v;
}

}  // namespace handsight::sim
