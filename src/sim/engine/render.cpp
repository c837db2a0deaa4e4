// The one ray-caster (spheres, capsules, ellipsoids through a distorted pinhole camera) and
// the hand drawn from capsules and decals.
#include "handsight/sim/engine/render.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight::sim {

Rasterizer::Rasterizer(const CameraModel& camera) : cam_(camera) {
  if (cam_.size.width <= 0 || cam_.size.height <= 0) throw InputError("renderer: camera image size must be positive");
  const int w = cam_.size.width, h = cam_.size.height;
  rays_.create(h, w, CV_32FC3);
  const bool distorted = cv::norm(cam_.dist) > 0;
  std::vector<cv::Point2f> undist;
  if (distorted) {
    std::vector<cv::Point2f> pix;
    pix.reserve(static_cast<size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) pix.emplace_back(static_cast<float>(x), static_cast<float>(y));
    cv::undistortPoints(pix, undist, cv::Mat(cam_.K), cv::Mat(cam_.dist), cv::noArray(), cv::noArray(),
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 40, 1e-9));
  }
  const double fx = cam_.K(0, 0), fy = cam_.K(1, 1), cx = cam_.K(0, 2), cy = cam_.K(1, 2), skew = cam_.K(0, 1);
  for (int y = 0; y < h; ++y) {
    auto* row = rays_.ptr<cv::Vec3f>(y);
    for (int x = 0; x < w; ++x) {
      double nx, ny;
      if (distorted) {
        nx = undist[static_cast<size_t>(y) * w + x].x;
        ny = undist[static_cast<size_t>(y) * w + x].y;
      } else {
        ny = (y - cy) / fy;
        nx = (x - cx - skew * ny) / fx;
      }
      const double n = std::sqrt(nx * nx + ny * ny + 1.0);
      row[x] = cv::Vec3f(static_cast<float>(nx / n), static_cast<float>(ny / n), static_cast<float>(1.0 / n));
    }
  }
  set_lighting(Lighting{});
}

void Rasterizer::set_lighting(const Lighting& l) {
  light_ = l;
  const double n = cv::norm(l.direction);
  light_dir_ = n > 0 ? l.direction / n : cv::Vec3d(0, 0, -1);
}

void Rasterizer::clear(RenderTarget& t, const cv::Mat& background) const {
  const cv::Size s = cam_.size;
  if (background.empty()) {
    t.color.create(s, CV_8UC3);
    t.color.setTo(cv::Scalar::all(0));
  } else {
    if (background.type() != CV_8UC3) throw InputError("renderer: background must be 8-bit BGR");
    if (background.size() == s)
      background.copyTo(t.color);
    else
      cv::resize(background, t.color, s, 0, 0, cv::INTER_AREA);
  }
  t.depth.create(s, CV_32FC1);
  t.depth.setTo(cv::Scalar::all(0));
  t.label.create(s, CV_8UC1);
  t.label.setTo(cv::Scalar::all(0));
}

cv::Rect Rasterizer::bounds(const cv::Point3d& c, double r) const {
  const cv::Rect image(0, 0, cam_.size.width, cam_.size.height);
  if (c.z + r <= 1.0) return {};
  if (c.z - r <= 1.0) return image;  // straddles the camera plane: test every pixel
  // Exact normalised-plane extent of the sphere's outline: tangents from the centre of
  // projection in the xz and yz planes.
  auto extent = [&](double lateral, double& lo, double& hi) {
    const double theta = std::atan2(lateral, c.z), rho = std::hypot(lateral, c.z);
    const double alpha = std::asin(std::min(1.0, r / rho));
    const double a0 = theta - alpha, a1 = theta + alpha;
    const double lim = 1.45;  // ~83 degrees
    lo = a0 < -lim ? -std::tan(lim) : std::tan(a0);
    hi = a1 > lim ? std::tan(lim) : std::tan(a1);
  };
  double x0, x1, y0, y1;
  extent(c.x, x0, x1);
  extent(c.y, y0, y1);
  // Keep within a bit more than the field of view: the distortion polynomial folds back far
  // outside it.
  const double fx = cam_.K(0, 0), fy = cam_.K(1, 1);
  const double xl = -(cam_.K(0, 2) + 0.3 * cam_.size.width) / fx, xh = (cam_.size.width * 1.3 - cam_.K(0, 2)) / fx;
  const double yl = -(cam_.K(1, 2) + 0.3 * cam_.size.height) / fy, yh = (cam_.size.height * 1.3 - cam_.K(1, 2)) / fy;
  if (x1 < xl || x0 > xh || y1 < yl || y0 > yh) return {};
  x0 = std::max(x0, xl), x1 = std::min(x1, xh), y0 = std::max(y0, yl), y1 = std::min(y1, yh);
  double u0 = 1e18, u1 = -1e18, v0 = 1e18, v1 = -1e18;
  for (int i = 0; i <= 2; ++i)
    for (int j = 0; j <= 2; ++j) {
      const cv::Point2d p = cam_.project(cv::Point3d(x0 + (x1 - x0) * i * 0.5, y0 + (y1 - y0) * j * 0.5, 1.0));
      u0 = std::min(u0, p.x), u1 = std::max(u1, p.x), v0 = std::min(v0, p.y), v1 = std::max(v1, p.y);
    }
  const double m = 2.0 + 0.02 * std::max(u1 - u0, v1 - v0);
  const int ix0 = static_cast<int>(std::floor(u0 - m)), iy0 = static_cast<int>(std::floor(v0 - m));
  const int ix1 = static_cast<int>(std::ceil(u1 + m)), iy1 = static_cast<int>(std::ceil(v1 + m));
  return cv::Rect(cv::Point(ix0, iy0), cv::Point(ix1 + 1, iy1 + 1)) & image;
}

template <class Hit>
void Rasterizer::fill(RenderTarget& t, cv::Rect box, const Surface& s, std::span<const Decal> decals,
                      const Texture* texture, const cv::Matx33d& to_local, const cv::Vec3d& origin, Hit hit) const {
  if (box.empty()) return;
  Surface textured;
  const cv::Vec3d L = light_dir_;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const auto* ray = rays_.ptr<cv::Vec3f>(y);
    auto* col = t.color.ptr<cv::Vec3b>(y);
    auto* dep = t.depth.ptr<float>(y);
    auto* lab = t.label.ptr<uint8_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      const cv::Vec3d d(ray[x][0], ray[x][1], ray[x][2]);
      double tr;
      cv::Vec3d n;
      if (!hit(d, tr, n)) continue;
      const float z = static_cast<float>(tr * d[2]);
      if (dep[x] != 0.f && z >= dep[x]) continue;
      if (s.flatten > 0) {  // smooth-shading hint of the primitive (also used to pick decals)
        const cv::Vec3d ax(s.flatten_axis[0], s.flatten_axis[1], s.flatten_axis[2]);
        n += ax * (n.dot(ax) >= 0 ? s.flatten : -s.flatten);
        n *= 1.0 / std::max(1e-9, cv::norm(n));
      }
      const Surface* surf = &s;
      if (!decals.empty()) {
        const cv::Vec3d p = d * tr;
        for (const Decal& dc : decals) {
          const cv::Vec3d q = p - dc.center;
          if (q.dot(q) <= dc.radius * dc.radius && n.dot(dc.normal) >= dc.min_cos) {
            surf = &dc.surface;
            break;
          }
        }
      }
      if (texture) {
        textured = *surf;
        (*texture)(to_local * (d * tr - origin), textured);
        surf = &textured;
      }
      dep[x] = z;
      lab[x] = surf->label;
      const double ndl = std::max(0.0, n.dot(L));
      double lum = light_.ambient + light_.diffuse * ndl;
      double spec = 0;
      if (surf->specular > 0 && ndl > 0) {
        cv::Vec3d hv = L - d;
        const double hn = cv::norm(hv);
        if (hn > 0) {
          const double c = std::max(0.0, n.dot(hv) / hn);
          const double c2 = c * c, c4 = c2 * c2, c8 = c4 * c4, c16 = c8 * c8;
          spec = surf->specular * c16 * c8 * 255.0;
        }
      }
      const double e = surf->emissive;
      for (int k = 0; k < 3; ++k) {
        const double lit = (surf->bgr[k] * lum + spec) * light_.tint[k];
        const double v = lit * (1.0 - e) + surf->bgr[k] * e;
        col[x][k] = static_cast<uint8_t>(std::clamp(v + 0.5, 0.0, 255.0));
      }
    }
  }
}

namespace {
/// Nearest hit t > 0 of the ray t * d (unit d, from the camera centre) with the sphere of
/// centre C, given cc = |C|^2 - r^2.
inline bool hit_sphere(const cv::Vec3d& d, const cv::Vec3d& C, double cc, double& t) {
  const double b = d.dot(C), h = b * b - cc;
  if (h < 0) return false;
  t = b - std::sqrt(h);
  return t > 0;
}
}  // namespace

void Rasterizer::sphere(RenderTarget& t, const cv::Point3d& center, double radius, const Surface& s,
                        std::span<const Decal> decals) const {
  const cv::Vec3d C(center.x, center.y, center.z);
  const double cc = C.dot(C) - radius * radius, inv_r = 1.0 / radius;
  fill(t, bounds(center, radius), s, decals, nullptr, {}, {}, [&](const cv::Vec3d& d, double& tr, cv::Vec3d& n) {
    if (!hit_sphere(d, C, cc, tr)) return false;
    n = (d * tr - C) * inv_r;
    return true;
  });
}

void Rasterizer::capsule(RenderTarget& t, const cv::Point3d& pa, const cv::Point3d& pb, double radius, const Surface& s,
                         std::span<const Decal> decals) const {
  const cv::Vec3d A(pa.x, pa.y, pa.z), B(pb.x, pb.y, pb.z);
  const cv::Vec3d ba = B - A, oa = -A;
  const double baba = ba.dot(ba), baoa = ba.dot(oa), oaoa = oa.dot(oa), rr = radius * radius;
  const double ca = A.dot(A) - rr, cb = B.dot(B) - rr, inv_r = 1.0 / radius;
  // Union of the boxes of spheres along the axis: each box is clipped to the image, so the two
  // end spheres alone would cut the capsule short where one end lies wholly off the image.
  const int segments = std::clamp(static_cast<int>(std::ceil(cv::norm(pb - pa) / (2 * radius))), 1, 16);
  cv::Rect box;
  for (int i = 0; i <= segments; ++i) box |= bounds(pa + (pb - pa) * (double(i) / segments), radius);
  fill(t, box, s, decals, nullptr, {}, {}, [&](const cv::Vec3d& d, double& tr, cv::Vec3d& n) {
    double best = std::numeric_limits<double>::infinity();
    // Cylinder body (inigo quilez's ray-capsule), ray origin at the camera centre.
    if (baba > 1e-12) {
      const double bard = ba.dot(d), rdoa = d.dot(oa);
      const double qa = baba - bard * bard, qb = baba * rdoa - baoa * bard, qc = baba * oaoa - baoa * baoa - rr * baba;
      if (qa > 1e-12) {
        const double h = qb * qb - qa * qc;
        if (h >= 0) {
          const double tc = (-qb - std::sqrt(h)) / qa;
          const double yy = baoa + tc * bard;
          if (tc > 0 && yy > 0 && yy < baba) {
            best = tc;
            n = (d * tc - (A + ba * (yy / baba))) * inv_r;
          }
        }
      }
    }
    // End caps (spheres).
    for (const auto& [C, cc] :
         {std::pair<const cv::Vec3d&, double>{A, ca}, std::pair<const cv::Vec3d&, double>{B, cb}}) {
      double tc;
      if (hit_sphere(d, C, cc, tc) && tc < best) {
        best = tc;
        n = (d * tc - C) * inv_r;
      }
    }
    if (!std::isfinite(best)) return false;
    tr = best;
    return true;
  });
}

void Rasterizer::ellipsoid(RenderTarget& t, const cv::Matx33d& R, const cv::Point3d& center, const cv::Vec3d& radii,
                           const Surface& s, const Texture& texture) const {
  // In the ellipsoid's own frame scaled to a unit sphere: o + t d hits |q| = 1.
  const cv::Matx33d Rt = R.t();
  const cv::Vec3d C(center.x, center.y, center.z), inv_r(1 / radii[0], 1 / radii[1], 1 / radii[2]);
  const cv::Vec3d o = Rt * -C;  // camera centre in the own frame
  const cv::Vec3d os(o[0] * inv_r[0], o[1] * inv_r[1], o[2] * inv_r[2]);
  const double c = os.dot(os) - 1.0;
  if (c <= 0) return;                                         // camera inside
  const cv::Matx33d to_unit = cv::Matx33d::diag(inv_r) * Rt;  // camera direction -> unit-sphere space
  fill(t, bounds(center, std::max({radii[0], radii[1], radii[2]})), s, {}, texture ? &texture : nullptr, Rt, C,
       [&](const cv::Vec3d& d, double& tr, cv::Vec3d& n) {
         const cv::Vec3d ds = to_unit * d;
         const double a = ds.dot(ds), b = os.dot(ds), h = b * b - a * c;
         if (h < 0) return false;
         tr = (-b - std::sqrt(h)) / a;
         if (tr <= 0) return false;
         const cv::Vec3d p = o + (Rt * d) * tr;
         n = R * cv::Vec3d(p[0] * inv_r[0] * inv_r[0], p[1] * inv_r[1] * inv_r[1], p[2] * inv_r[2] * inv_r[2]);
         n *= 1.0 / cv::norm(n);
         return true;
       });
}

// ---------------------------------------------------------------------------------------------

const std::vector<SkinTone>& skin_tones() {
  static const std::vector<SkinTone> t{
      {"light", {178, 196, 232}}, {"fair", {150, 176, 222}}, {"medium", {118, 150, 205}},
      {"olive", {96, 136, 178}},  {"brown", {70, 102, 150}}, {"dark", {48, 66, 102}},
  };
  return t;
}

HandAppearance HandAppearance::skin(int tone_index) {
  const auto& tones = skin_tones();
  if (tone_index < 0 || tone_index >= static_cast<int>(tones.size()))
    throw InputError("skin tone " + std::to_string(tone_index) + " out of range 0.." +
                     std::to_string(tones.size() - 1));
  HandAppearance a;
  a.base = tones[tone_index].bgr;
  // Palms are lighter and pinker than the back of the hand, more so for darker skin.
  const double k = 0.08 + 0.18 * tone_index / 5.0;
  for (int c = 0; c < 3; ++c) a.palm_side[c] = static_cast<uint8_t>(std::min(255.0, a.base[c] + k * (235 - a.base[c])));
  a.palm_side[2] = static_cast<uint8_t>(std::min(255, a.palm_side[2] + 6));
  a.glove = false;
  a.specular = 0.05f;
  a.sleeve = {90, 70, 60};
  return a;
}

HandAppearance HandAppearance::gloved(const std::vector<GloveColor>& palette) {
  validate_glove_palette(palette, "glove palette");
  HandAppearance a;
  a.glove = true;
  a.base = {232, 236, 238};
  a.patches = palette;
  a.specular = 0.04f;
  return a;
}

void draw_hand(const Rasterizer& r, RenderTarget& t, const PosedHand& hand, const HandAppearance& look,
               int label_base) {
  if (label_base < 1 || label_base + kLabelsPerHand - 1 > 255)
    throw InputError("draw_hand: label_base must be within 1..224");
  auto surface = [&](cv::Vec3b c, int label) {
    Surface s;
    s.bgr = cv::Vec3f(c[0], c[1], c[2]);
    s.label = static_cast<uint8_t>(label_base + label);
    s.specular = look.specular;
    return s;
  };
  double palm_r = 11, forearm_r = 27;
  const HandCapsule* forearm = nullptr;
  for (const auto& c : hand.capsules) {
    if (c.part == kPartPalm) palm_r = c.radius;
    if (c.part == kPartForearm) forearm_r = c.radius, forearm = &c;
  }
  const cv::Vec3d N = hand.palm_normal;
  const cv::Vec3d P(hand.palm_center.x, hand.palm_center.y, hand.palm_center.z);
  auto at = [&](int k) { return cv::Vec3d(hand.keypoints[k].x, hand.keypoints[k].y, hand.keypoints[k].z); };
  cv::Vec3d forearm_dir(0, 1, 0), forearm_a = at(0);
  if (forearm) {
    forearm_a = cv::Vec3d(forearm->a.x, forearm->a.y, forearm->a.z);
    const cv::Vec3d fb(forearm->b.x, forearm->b.y, forearm->b.z);
    forearm_dir = (fb - forearm_a) / std::max(1e-9, cv::norm(fb - forearm_a));
  }

  // Per-part decal lists (glove patches / palm-side tint / cuff), then the part's own surface.
  std::array<std::vector<Decal>, kPartCount> decals;
  std::array<Surface, kPartCount> base;
  // A patch band around the joint at keypoint k, on the two phalanges it joins; its radius
  // follows the finger's thickness (from the capsule of `radius_part`, else `fallback_r`).
  auto band = [&](int k, int radius_part, double fallback_r, int part_a, int part_b, const auto& surface_of_band) {
    double r = fallback_r;
    for (const auto& c : hand.capsules)
      if (c.part == radius_part) r = c.radius;
    const Decal d{at(k), std::sqrt(r * r + 8.0 * 8.0), {0, 0, 0}, -2, surface_of_band};
    decals[part_a].push_back(d);
    decals[part_b].push_back(d);
  };
  for (int p = 0; p < kPartCount; ++p) base[p] = surface(look.base, p);
  auto flatten_palm = [&](Surface& s) {
    s.flatten_axis = cv::Vec3f(static_cast<float>(N[0]), static_cast<float>(N[1]), static_cast<float>(N[2]));
    s.flatten = 8.0f;
  };
  flatten_palm(base[kPartPalm]);
  base[kPartForearm] = surface(look.bare_forearm ? look.base : look.sleeve, kPartForearm);
  if (look.glove) {
    const int n = static_cast<int>(look.patches.size());
    for (int i = 0; i < n; ++i) {
      const Surface ps = surface(look.patches[i].bgr, kLabelPatch + i);
      switch (i) {
        case 0:
        case 1:
        case 2:
        case 3:
        case 4: base[phalanx_part(i, 2)] = ps; break;
        case 5:
        case 6: {
          Surface flat = ps;
          flatten_palm(flat);
          if (i == 5)
            decals[kPartPalm].push_back({P + N * palm_r, 1.9 * palm_r, N, 0.3, flat});
          else
            decals[kPartPalm].push_back({P - N * palm_r, 2.1 * palm_r, -N, 0.3, flat});
          break;
        }
        case 7: {
          const Decal d{
              forearm_a + forearm_dir * 8.0, std::sqrt(forearm_r * forearm_r + 14.0 * 14.0), {0, 0, 0}, -2, ps};
          decals[kPartForearm].push_back(d);
          decals[kPartPalm].push_back(d);
          break;
        }
        case 8: band(6, phalanx_part(1, 0), 9, phalanx_part(1, 0), phalanx_part(1, 1), ps); break;
        case 9: band(2, phalanx_part(0, 1), 11, phalanx_part(0, 0), phalanx_part(0, 1), ps); break;
        default: break;
      }
    }
    // The glove's white cuff over the first ~7 cm of the forearm.
    decals[kPartForearm].push_back({forearm_a + forearm_dir * 20.0,
                                    std::sqrt(forearm_r * forearm_r + 50.0 * 50.0),
                                    {0, 0, 0},
                                    -2,
                                    surface(look.base, kPartForearm)});
  } else {
    if (look.palm_side != cv::Vec3b(0, 0, 0))
      for (int p = 0; p < kPartCount; ++p)
        if (p != kPartForearm) {
          Surface s = surface(look.palm_side, p);
          if (p == kPartPalm) flatten_palm(s);
          decals[p].push_back({P, 1e4, N, 0.1, s});
        }
    // Finger nails: a lighter, shinier oval on the back of each distal phalanx.
    const cv::Vec3d lateral = hand.finger_axis.cross(N);  // the hand's x axis (flexion axis)
    for (const auto& c : hand.capsules) {
      if (c.part < kPartPhalanxBase || (c.part - kPartPhalanxBase) % 3 != 2) continue;
      const cv::Vec3d a(c.a.x, c.a.y, c.a.z), b(c.b.x, c.b.y, c.b.z);
      const double len = cv::norm(b - a);
      if (len < 1e-6) continue;
      const cv::Vec3d axis = (b - a) / len;
      cv::Vec3d dorsal = axis.cross(lateral);
      const double dn = cv::norm(dorsal);
      if (dn < 1e-6) continue;
      dorsal /= dn;
      Surface nail = surface(look.base, c.part);
      for (int k = 0; k < 3; ++k) nail.bgr[k] = 0.55f * look.base[k] + 0.45f * cv::Vec3f(205, 212, 238)[k];
      nail.specular = 0.3f;
      decals[c.part].insert(decals[c.part].begin(), Decal{b + dorsal * (0.8 * c.radius) - axis * (0.1 * len),
                                                          0.75 * c.radius, dorsal, 0.45, nail});
    }
    if (!look.bare_forearm)  // skin shows between the wrist and the sleeve
      decals[kPartForearm].push_back({forearm_a + forearm_dir * 10.0,
                                      std::sqrt(forearm_r * forearm_r + 45.0 * 45.0),
                                      {0, 0, 0},
                                      -2,
                                      surface(look.base, kPartForearm)});
  }
  for (const auto& c : hand.capsules) {
    if (c.part == kPartForearm && !look.forearm) continue;
    r.capsule(t, c.a, c.b, c.radius, base[c.part], decals[c.part]);
  }
  if (look.led_keypoint >= 0 && look.led_keypoint < kHandKeypoints) {
    Surface led;
    led.bgr = cv::Vec3f(look.led_bgr[0], look.led_bgr[1], look.led_bgr[2]);
    led.label = static_cast<uint8_t>(label_base + kLabelLed);
    led.emissive = 1.f;
    r.sphere(t, hand.keypoints[look.led_keypoint], look.led_radius, led);
  }
}

cv::Mat hand_mask(const cv::Mat& label, int label_base, bool with_forearm) {
  cv::Mat mask;
  cv::inRange(label, cv::Scalar(label_base), cv::Scalar(label_base + kLabelsPerHand - 1), mask);
  if (!with_forearm) mask.setTo(0, label == label_base + kPartForearm);
  return mask;
}

}  // namespace handsight::sim
