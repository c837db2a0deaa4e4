// The gestures database: the seed's profiles (format2 stored, format1 synthesised on load) and
// the shape descriptors of the default classifier. Binary, little-endian:
//   "HSGESTDB" u32 version=1 | str made_by | u32 samples f64 t1 f64 amplitude_norm
//   | u32 n_labels {str} | u32 n_profiles {u16 joint u16 gesture u16 n {f32 A f32 f}}
//   | u32 dim u32 n_shapes {u16 gesture u8 x dim (value * 255)} | "END."          (str = u32 length + bytes)
#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/recognise/xcorr.hpp"

namespace handsight {

namespace {
constexpr char kMagic[8] = {'H', 'S', 'G', 'E', 'S', 'T', 'D', 'B'};
constexpr uint32_t kVersion = 1;

struct Writer {
  std::string b;
  template <class T>
  void put(T v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size()));
    b += s;
  }
};

struct Reader {
  const std::string& b;
  std::string origin;
  size_t pos = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("gestures database '{}': {} (at byte {} of {})", origin, what, pos, b.size()));
  }
  template <class T>
  T get(const char* what) {
    if (b.size() - pos < sizeof(T)) fail(std::string("truncated while reading ") + what);
    T v;
    std::memcpy(&v, b.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  std::string str(const char* what) {
    const uint32_t n = get<uint32_t>(what);
    if (n > 4096) fail(std::string("corrupt ") + what + " (length " + std::to_string(n) + ")");
    if (b.size() - pos < n) fail(std::string("truncated while reading ") + what);
    std::string s = b.substr(pos, n);
    pos += n;
    return s;
  }
};
}  // namespace

uint16_t GestureModel::label_id(const std::string& s) {
  for (size_t i = 0; i < labels_.size(); ++i)
    if (labels_[i] == s) return static_cast<uint16_t>(i);
  if (labels_.size() >= 65535) throw InputError("gestures database: too many labels");
  labels_.push_back(s);
  return static_cast<uint16_t>(labels_.size() - 1);
}

bool GestureModel::add_profile(const std::string& joint, const std::string& gesture,
                               const std::vector<profiles::Feature>& f, double dedupe) {
  if (f.empty()) return false;
  StoredProfile p;
  p.joint = label_id(joint), p.gesture = label_id(gesture), p.features = f;
  std::vector<float> w;
  profiles::synthesize(f, popt_, w);
  const uint32_t key = (uint32_t(p.joint) << 16) | p.gesture;
  auto& same = by_label_[key];
  const size_t L = static_cast<size_t>(popt_.samples);
  for (size_t i : same)  // self-correlation removes duplicates (seed §5.2)
    if (xcorr::ccoef(&waves_[i * L], w.data(), L) >= dedupe) return false;
  same.push_back(prof_.size());
  prof_.push_back(std::move(p));
  push_wave(w);
  return true;
}

void GestureModel::add_shape(const std::string& gesture, const std::vector<float>& d) {
  if (d.empty()) return;
  if (shape_dim_ == 0) shape_dim_ = d.size();
  if (d.size() != shape_dim_)
    throw InputError(
        fmt::format("gestures database: shape descriptor of {} values, the others have {}", d.size(), shape_dim_));
  shape_label_.push_back(label_id(gesture));
  shapes_.insert(shapes_.end(), d.begin(), d.end());
}

int GestureModel::query(const std::vector<float>& wave, double* score) const {
  // The seed's Fig. 20 grade (xcorr::seed_grade) for every profile in one pass of float
  // arithmetic: the product wave's negatives, its minimum and its sum, then eq. (6) from the
  // stored means and centred norms only for the profiles that pass the first stage.
  const size_t L = static_cast<size_t>(popt_.samples);
  int best = -1;
  double bs = 0;
  if (wave.size() == L && L >= 2) {
    double my = 0, syy = 0;
    for (float v : wave) my += v;
    my /= static_cast<double>(L);
    for (float v : wave) syy += (v - my) * (v - my);
    const float* y = wave.data();
    for (size_t i = 0; i < prof_.size(); ++i) {
      const float* x = &waves_[i * L];
      int neg = 0;
      float mn = 0, dot = 0;
      // Every grade needs fewer than 10 negatives: stop a profile once it has 10 (the result is
      // the same; most profiles of other joints get there within the first chunks).
      size_t d = 0;
      for (size_t end = std::min<size_t>(14, L - 1); d < L - 1; end = std::min(end + 14, L - 1)) {
        for (; d < end; ++d) {
          const float p = x[d] * y[d];
          neg += p < 0.f;
          mn = std::min(mn, p);
          dot += p;
        }
        if (neg >= 10) break;
      }
      if (neg >= 10) continue;
      const float pl = x[L - 1] * y[L - 1];
      neg += pl < 0.f;
      dot += pl;
      double s = 0;
      if (neg < 10 && mn < 0 && mn >= -0.2f) s = 0.75;
      if (neg < 10 && mn < -0.2f && mn >= -0.4f) s = 0.5;
      if (neg < 5 && mn <= 0 && mn >= -0.05f) {
        const double den = std::sqrt(wave_sxx_[i] * syy);
        s = den > 0 ? (dot - static_cast<double>(L) * wave_mean_[i] * my) / den : 0.0;  // eq. (6)
      }
      if (s > bs) bs = s, best = static_cast<int>(i);
    }
  }
  if (score) *score = bs;
  return best;
}

void GestureModel::push_wave(const std::vector<float>& w) {
  double m = 0, sxx = 0;
  for (float v : w) m += v;
  m /= static_cast<double>(w.size());
  for (float v : w) sxx += (v - m) * (v - m);
  wave_mean_.push_back(m);
  wave_sxx_.push_back(sxx);
  waves_.insert(waves_.end(), w.begin(), w.end());
}

void GestureModel::label_joints(std::vector<HandJoint>& joints) const {
  for (auto& j : joints) {
    const int b = query(j.wave, &j.score);
    j.type = b >= 0 ? labels_[prof_[static_cast<size_t>(b)].joint] : "";
  }
}

std::string GestureModel::classify_seed(std::vector<HandJoint>& joints, double* score) const {
  std::vector<double> votes(labels_.size(), 0.0);
  const size_t L = static_cast<size_t>(popt_.samples);
  for (auto& j : joints) {
    const int b = query(j.wave, &j.score);
    j.type = b >= 0 ? labels_[prof_[static_cast<size_t>(b)].joint] : "";
    if (b >= 0) votes[prof_[static_cast<size_t>(b)].gesture] += j.score;
  }
  (void)L;
  const auto it = std::max_element(votes.begin(), votes.end());
  if (it == votes.end() || *it <= 0) {
    if (score) *score = 0;
    return "";
  }
  if (score) *score = *it;
  return labels_[static_cast<size_t>(it - votes.begin())];
}

std::string GestureModel::classify_shape(const std::vector<float>& d, int k, double* score) const {
  if (score) *score = 0;
  if (d.size() != shape_dim_ || shape_label_.empty()) return "";
  k = std::max(1, std::min<int>(k, static_cast<int>(shape_label_.size())));
  std::vector<std::pair<float, uint16_t>> best(static_cast<size_t>(k), {1e30f, 0});
  for (size_t i = 0; i < shape_label_.size(); ++i) {
    const float* s = &shapes_[i * shape_dim_];
    float dd = 0;
    for (size_t j = 0; j < shape_dim_; ++j) {
      const float e = s[j] - d[j];
      dd += e * e;
    }
    if (dd < best.back().first) {
      best.back() = {dd, shape_label_[i]};
      std::sort(best.begin(), best.end());
    }
  }
  std::vector<double> votes(labels_.size(), 0.0);
  for (const auto& [dd, l] : best)
    if (dd < 1e29f) votes[l] += 1.0 / (std::sqrt(dd) + 1e-3);
  const auto it = std::max_element(votes.begin(), votes.end());
  double total = 0;
  for (double v : votes) total += v;
  if (score) *score = total > 0 ? *it / total : 0;
  return labels_[static_cast<size_t>(it - votes.begin())];
}

std::vector<std::string> GestureModel::gestures() const {
  std::vector<uint16_t> ids;
  for (const auto& p : prof_) ids.push_back(p.gesture);
  for (auto l : shape_label_) ids.push_back(l);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<std::string> out;
  for (auto i : ids) out.push_back(labels_[i]);
  return out;
}

void GestureModel::save(const std::string& path, const std::string& made_by) const {
  Writer w;
  w.b.append(kMagic, 8);
  w.put<uint32_t>(kVersion);
  w.str(made_by);
  w.put<uint32_t>(static_cast<uint32_t>(popt_.samples));
  w.put<double>(popt_.t1);
  w.put<double>(popt_.amplitude_norm);
  w.put<uint32_t>(static_cast<uint32_t>(labels_.size()));
  for (const auto& l : labels_) w.str(l);
  w.put<uint32_t>(static_cast<uint32_t>(prof_.size()));
  for (const auto& p : prof_) {
    w.put<uint16_t>(p.joint);
    w.put<uint16_t>(p.gesture);
    w.put<uint16_t>(static_cast<uint16_t>(p.features.size()));
    for (const auto& f : p.features) {
      w.put<float>(static_cast<float>(f.amplitude));
      w.put<float>(static_cast<float>(f.frequency));
    }
  }
  w.put<uint32_t>(static_cast<uint32_t>(shape_dim_));
  w.put<uint32_t>(static_cast<uint32_t>(shape_label_.size()));
  for (size_t i = 0; i < shape_label_.size(); ++i) {
    w.put<uint16_t>(shape_label_[i]);
    for (size_t j = 0; j < shape_dim_; ++j)  // descriptors are in [0, 1]: 8 bits each
      w.put<uint8_t>(static_cast<uint8_t>(std::lround(std::clamp(shapes_[i * shape_dim_ + j], 0.f, 1.f) * 255)));
  }
  w.b.append("END.", 4);
  write_file_atomic(path, w.b);
}

GestureModel GestureModel::parse(const std::string& bytes, const std::string& origin) {
  Reader r{bytes, origin};
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    r.fail("not a gestures database (no HSGESTDB header; make one with 'handsight gestures train')");
  r.pos = 8;
  const uint32_t version = r.get<uint32_t>("version");
  if (version != kVersion) r.fail(fmt::format("version {} is not supported (this build reads {})", version, kVersion));
  GestureModel m;
  m.made_by_ = r.str("made_by");
  const uint32_t samples = r.get<uint32_t>("samples");
  const double t1 = r.get<double>("t1"), an = r.get<double>("amplitude_norm");
  if (samples < 2 || samples > 4096 || !(t1 > 0 && t1 < 1e3) || !(an > 0 && an < 1e9))
    r.fail("corrupt profile options");
  m.popt_ = {static_cast<int>(samples), t1, an};
  const uint32_t nl = r.get<uint32_t>("label count");
  if (nl > 65535) r.fail("corrupt label count");
  for (uint32_t i = 0; i < nl; ++i) m.labels_.push_back(r.str("label"));
  const uint32_t np = r.get<uint32_t>("profile count");
  if (np > 50'000'000 || np > bytes.size()) r.fail("corrupt profile count");
  for (uint32_t i = 0; i < np; ++i) {
    const uint16_t j = r.get<uint16_t>("profile joint"), g = r.get<uint16_t>("profile gesture");
    if (j >= nl || g >= nl) r.fail(fmt::format("profile {} names label {} of {}", i, std::max(j, g), nl));
    const uint16_t nf = r.get<uint16_t>("feature count");
    std::vector<profiles::Feature> f(nf);
    for (auto& x : f) {
      x.amplitude = r.get<float>("amplitude");
      x.frequency = r.get<float>("frequency");
      if (!std::isfinite(x.amplitude) || !std::isfinite(x.frequency)) r.fail("non-finite feature");
    }
    StoredProfile p{j, g, std::move(f)};
    std::vector<float> w;
    profiles::synthesize(p.features, m.popt_, w);
    m.by_label_[(uint32_t(j) << 16) | g].push_back(m.prof_.size());
    m.prof_.push_back(std::move(p));
    m.push_wave(w);
  }
  const uint32_t dim = r.get<uint32_t>("shape dimension"), ns = r.get<uint32_t>("shape count");
  if (dim > 100000 || (ns > 0 && dim == 0) || uint64_t(ns) * dim > bytes.size()) r.fail("corrupt shape table");
  m.shape_dim_ = dim;
  m.shapes_.resize(size_t(ns) * dim);
  for (uint32_t i = 0; i < ns; ++i) {
    const uint16_t g = r.get<uint16_t>("shape label");
    if (g >= nl) r.fail(fmt::format("shape {} names label {} of {}", i, g, nl));
    m.shape_label_.push_back(g);
    if (bytes.size() - r.pos < dim) r.fail("truncated while reading a shape descriptor");
    for (uint32_t j = 0; j < dim; ++j) m.shapes_[size_t(i) * dim + j] = static_cast<uint8_t>(bytes[r.pos + j]) / 255.f;
    r.pos += dim;
  }
  if (bytes.size() - r.pos < 4 || bytes.compare(r.pos, 4, "END.") != 0) r.fail("truncated (no end marker)");
  r.pos += 4;
  if (r.pos != bytes.size()) r.fail("trailing bytes after the end marker");
  return m;
}

GestureModel GestureModel::load(const std::string& path) {
  require_file(path, "gestures database");
  return parse(read_file(path), path);
}

}  // namespace handsight
