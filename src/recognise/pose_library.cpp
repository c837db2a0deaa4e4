// Seed 000 §3.3.3 / appendix B: the pose library, its files, the matcher and the placement.
#include "handsight/recognise/pose_library.hpp"

#include "handsight/core/filestorage_guard.hpp"

#include <immintrin.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <filesystem>
#include <map>

#include <opencv2/core.hpp>

#include "handsight/core/cpu.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight {

namespace {
constexpr double kPi2 = M_PI * M_PI;
constexpr char kFormat[] = "handsight-glove-library";
constexpr int kVersion = 1;

uint64_t mask_of(const std::vector<double>& angles) {
  uint64_t m = 0;
  for (size_t p = 0; p < angles.size(); ++p)
    if (!std::isnan(angles[p])) m |= uint64_t{1} << p;
  return m;
}
}  // namespace

// ----------------------------------------------------------------------------- entries

int PoseLibraryEntry::pairs_present() const { return std::popcount(pair_mask); }

void PoseLibraryEntry::update_mask() { pair_mask = mask_of(angles); }

PoseLibraryEntry PoseLibraryEntry::from_identifier(const PoseIdentifier& id, const std::string& pose,
                                                   cv::Vec3d rotation, const cv::Point2d* center, double scale) {
  PoseLibraryEntry e;
  e.pose = pose;
  e.rotation = rotation;
  e.angles = id.angles;
  e.centroids = id.centroids;
  e.color_present = id.color_present;
  e.areas.assign(id.num_colors, 0.0);
  e.covariances.assign(id.num_colors, cv::Vec3d(0, 0, 0));
  for (int c = 0; c < id.num_colors; ++c) {
    if (!e.color_present[c]) {
      e.centroids[c] = {0, 0};
      continue;
    }
    if (c < static_cast<int>(id.areas.size())) e.areas[c] = static_cast<double>(id.areas[c]);
    if (c < static_cast<int>(id.covariances.size())) e.covariances[c] = id.covariances[c];
  }
  e.update_mask();
  if (center) {
    e.center = *center;
  } else {
    cv::Point2d sum{0, 0};
    int n = 0;
    for (int c = 0; c < id.num_colors; ++c)
      if (id.color_present[c]) sum += id.centroids[c], ++n;
    e.center = n ? sum * (1.0 / n) : cv::Point2d{0, 0};
  }
  e.scale = scale;
  return e;
}

// ----------------------------------------------------------------------------- library

void PoseLibrary::add(PoseLibraryEntry e) {
  const int n = num_colors();
  if (static_cast<int>(e.angles.size()) != num_pairs() || static_cast<int>(e.centroids.size()) != n ||
      static_cast<int>(e.color_present.size()) != n || (!e.areas.empty() && static_cast<int>(e.areas.size()) != n) ||
      (!e.covariances.empty() && static_cast<int>(e.covariances.size()) != n))
    throw InputError(
        "pose library: entry '" + e.pose + "' has " + std::to_string(e.angles.size()) + " angles and " +
        std::to_string(e.centroids.size()) + " centroids; the library's " + std::to_string(n) + " colours need " +
        std::to_string(num_pairs()) + " and " + std::to_string(n) +
        (e.areas.empty() ? "" : " (and " + std::to_string(n) + " areas, has " + std::to_string(e.areas.size()) + ")") +
        (e.covariances.empty()
             ? ""
             : " (and " + std::to_string(n) + " covariances, has " + std::to_string(e.covariances.size()) + ")"));
  e.update_mask();
  entries.push_back(std::move(e));
}

void PoseLibrary::merge(const PoseLibrary& other) {
  if (entries.empty() && color_names.empty()) color_names = other.color_names;
  if (other.color_names != color_names) {
    auto join = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& x : v) s += (s.empty() ? "" : ",") + x;
      return s;
    };
    throw InputError("pose library merge: colour lists differ (" + join(color_names) + " vs " +
                     join(other.color_names) + ")");
  }
  for (const auto& e : other.entries) entries.push_back(e);
}

std::vector<std::pair<std::string, int>> PoseLibrary::pose_counts() const {
  std::vector<std::pair<std::string, int>> out;
  for (const auto& e : entries) {
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& p) { return p.first == e.pose; });
    if (it == out.end())
      out.emplace_back(e.pose, 1);
    else
      ++it->second;
  }
  return out;
}

void PoseLibrary::save(const std::string& path) const {
  const std::string ext = std::filesystem::path(path).extension().string();
  int flags = cv::FileStorage::WRITE | cv::FileStorage::MEMORY;
  if (ext == ".json")
    flags |= cv::FileStorage::FORMAT_JSON;
  else if (ext == ".yaml" || ext == ".yml")
    flags |= cv::FileStorage::FORMAT_YAML;
  else
    throw InputError("pose library '" + path + "': use a .yaml, .yml or .json name");
  cv::FileStorage fs(ext, flags);
  if (!made_by.empty() && (flags & cv::FileStorage::FORMAT_YAML)) fs.writeComment("Made by: " + made_by);
  fs << "format" << kFormat << "version" << kVersion;
  if (!made_by.empty()) fs << "made_by" << made_by;
  fs << "colors"
     << "[:";
  for (const auto& c : color_names) fs << c;
  fs << "]";
  fs << "missing_angle" << kSeedMissingAngle;
  fs << "entries"
     << "[";
  for (const auto& e : entries) {
    fs << "{";
    fs << "pose" << e.pose;
    fs << "rotation"
       << "[:" << e.rotation[0] << e.rotation[1] << e.rotation[2] << "]";
    fs << "center"
       << "[:" << e.center.x << e.center.y << "]";
    fs << "scale" << e.scale << "samples" << e.samples;
    fs << "angles"
       << "[:";
    for (double a : e.angles) fs << (std::isnan(a) ? kSeedMissingAngle : std::round(a * 1e6) / 1e6);
    fs << "]";
    fs << "present"
       << "[:";
    for (uint8_t p : e.color_present) fs << static_cast<int>(p);
    fs << "]";
    fs << "centroids"
       << "[:";
    for (const auto& c : e.centroids) fs << std::round(c.x * 1e3) / 1e3 << std::round(c.y * 1e3) / 1e3;
    fs << "]";
    if (!e.areas.empty()) {
      fs << "areas"
         << "[:";
      for (double a : e.areas) fs << std::round(a * 10) / 10;
      fs << "]";
    }
    if (!e.covariances.empty()) {
      fs << "covariances"
         << "[:";
      for (const auto& v : e.covariances)
        for (int k = 0; k < 3; ++k) fs << std::round(v[k] * 100) / 100;
      fs << "]";
    }
    fs << "}";
  }
  fs << "]";
  write_file_atomic(path, fs.releaseAndGetString());
}

namespace {
std::vector<double> read_numbers(const cv::FileNode& n, const std::string& what, const std::string& where) {
  if (n.empty() || !n.isSeq()) throw InputError(where + ": '" + what + "' must be a list of numbers");
  std::vector<double> v;
  v.reserve(n.size());
  for (const auto& x : n) {
    if (!x.isReal() && !x.isInt()) throw InputError(where + ": '" + what + "' must contain numbers only");
    v.push_back(static_cast<double>(x));
  }
  return v;
}
}  // namespace

PoseLibrary PoseLibrary::load(const std::string& path) {
  const cv::FileStorage fs = open_filestorage_file(path, "pose library");
  const std::string where = "pose library '" + path + "'";
  try {
    PoseLibrary lib;
    if (fs["format"].empty() || !fs["format"].isString() || static_cast<std::string>(fs["format"]) != kFormat)
      throw InputError(where + ": not a glove pose library (expected 'format: " + std::string(kFormat) + "')");
    if (fs["made_by"].isString()) lib.made_by = static_cast<std::string>(fs["made_by"]);
    const cv::FileNode colors = fs["colors"];
    if (colors.empty() || !colors.isSeq() || colors.size() < 2)
      throw InputError(where + ": 'colors' must list at least 2 colour names");
    for (const auto& c : colors) {
      if (!c.isString()) throw InputError(where + ": 'colors' must be names");
      lib.color_names.push_back(static_cast<std::string>(c));
    }
    if (lib.num_colors() > kMaxGloveColors)
      throw InputError(where + ": " + std::to_string(lib.num_colors()) + " colours, at most " +
                       std::to_string(kMaxGloveColors));
    const cv::FileNode entries = fs["entries"];
    if (entries.empty() || !entries.isSeq()) throw InputError(where + ": 'entries' must be a list");
    const int n = lib.num_colors(), pairs = lib.num_pairs();
    int k = 0;
    for (const auto& en : entries) {
      const std::string ew = where + " entry " + std::to_string(k++);
      if (!en.isMap()) throw InputError(ew + ": must be a mapping");
      PoseLibraryEntry e;
      if (en["pose"].empty() || !en["pose"].isString() || static_cast<std::string>(en["pose"]).empty())
        throw InputError(ew + ": 'pose' must be a non-empty name");
      e.pose = static_cast<std::string>(en["pose"]);
      const auto rot = read_numbers(en["rotation"], "rotation", ew);
      if (rot.size() != 3) throw InputError(ew + ": 'rotation' needs 3 numbers (rx, ry, rz degrees)");
      e.rotation = {rot[0], rot[1], rot[2]};
      const auto ctr = read_numbers(en["center"], "center", ew);
      if (ctr.size() != 2) throw InputError(ew + ": 'center' needs 2 numbers");
      e.center = {ctr[0], ctr[1]};
      if (!en["scale"].empty()) e.scale = static_cast<double>(en["scale"]);
      if (!en["samples"].empty()) e.samples = static_cast<int>(en["samples"]);
      const auto ang = read_numbers(en["angles"], "angles", ew);
      if (static_cast<int>(ang.size()) != pairs)
        throw InputError(ew + ": 'angles' has " + std::to_string(ang.size()) + " values, " + std::to_string(n) +
                         " colours need " + std::to_string(pairs));
      e.angles.resize(pairs);
      for (int p = 0; p < pairs; ++p) {
        if (ang[p] == kSeedMissingAngle) {
          e.angles[p] = std::numeric_limits<double>::quiet_NaN();
        } else if (!(ang[p] >= -M_PI - 1e-5 && ang[p] <= M_PI + 1e-5)) {
          throw InputError(ew + ": angle " + std::to_string(p) + " = " + std::to_string(ang[p]) +
                           " is outside [-pi, pi] (missing pairs are " + std::to_string(kSeedMissingAngle) + ")");
        } else {
          e.angles[p] = ang[p];
        }
      }
      const auto pres = read_numbers(en["present"], "present", ew);
      if (static_cast<int>(pres.size()) != n) throw InputError(ew + ": 'present' needs one flag per colour");
      const auto cen = read_numbers(en["centroids"], "centroids", ew);
      if (static_cast<int>(cen.size()) != 2 * n) throw InputError(ew + ": 'centroids' needs x,y per colour");
      for (int c = 0; c < n; ++c) {
        e.color_present.push_back(pres[c] != 0);
        e.centroids.emplace_back(cen[2 * c], cen[2 * c + 1]);
      }
      if (!en["areas"].empty()) {  // optional (version-1 files written before areas were kept)
        e.areas = read_numbers(en["areas"], "areas", ew);
        if (static_cast<int>(e.areas.size()) != n) throw InputError(ew + ": 'areas' needs one pixel count per colour");
        for (double a : e.areas)
          if (!(a >= 0)) throw InputError(ew + ": 'areas' must be pixel counts >= 0");
      }
      if (!en["covariances"].empty()) {  // optional (files written before shapes were kept)
        const auto cov = read_numbers(en["covariances"], "covariances", ew);
        if (static_cast<int>(cov.size()) != 3 * n) throw InputError(ew + ": 'covariances' needs xx, xy, yy per colour");
        for (int c = 0; c < n; ++c) {
          const cv::Vec3d v(cov[3 * c], cov[3 * c + 1], cov[3 * c + 2]);
          if (!(v[0] >= 0 && v[2] >= 0 && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])))
            throw InputError(ew + ": 'covariances' needs xx >= 0 and yy >= 0 (colour " + std::to_string(c) + ")");
          e.covariances.push_back(v);
        }
      }
      lib.add(std::move(e));
    }
    return lib;
  } catch (const cv::Exception& ex) {
    throw InputError(where + ": malformed (" + ex.err + ")");
  }
}

// ----------------------------------------------------------------------------- matching

double symmetric_distance(const PoseIdentifier& q, const PoseLibraryEntry& e) {
  const int pairs = static_cast<int>(std::min(q.angles.size(), e.angles.size()));
  double s_lib = 0, s_cur = 0;
  int n_lib = 0, n_cur = 0;
  for (int p = 0; p < pairs; ++p) {
    const bool in_lib = !std::isnan(e.angles[p]), in_cur = q.has_pair(p);
    if (in_lib && in_cur) {
      const double d = angle_difference(e.angles[p], q.angles[p]);
      s_lib += d * d;
      s_cur += d * d;
    } else if (in_lib) {
      s_lib += kPi2;  // "assumed to be 180 degrees, the maximum possible"
    } else if (in_cur) {
      s_cur += kPi2;
    }
    n_lib += in_lib;
    n_cur += in_cur;
  }
  return (n_lib ? s_lib / n_lib : kPi2) + (n_cur ? s_cur / n_cur : kPi2);
}

PoseMatch match_brute_force(const PoseLibrary& lib, const PoseIdentifier& q) {
  PoseMatch best;
  for (size_t i = 0; i < lib.entries.size(); ++i) {
    const double d = symmetric_distance(q, lib.entries[i]);
    if (d < best.distance) best = {static_cast<int>(i), d};
  }
  return best;
}

namespace {
constexpr size_t kBlock = 1024;  // entries per block: the partial sums stay in L1

// C[e] += max(min(|a-q|, 2pi-|a-q|)^2, 0) with NaN (missing) -> 0: x86 max returns the
// second operand when the first is NaN.
void accumulate_sse(const float* a, float q, float* c, size_t n) {
  const __m128 vq = _mm_set1_ps(q), two_pi = _mm_set1_ps(static_cast<float>(2 * M_PI)), zero = _mm_setzero_ps();
  const __m128 abs_mask = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  for (size_t e = 0; e < n; e += 4) {
    __m128 d = _mm_and_ps(_mm_sub_ps(_mm_load_ps(a + e), vq), abs_mask);
    d = _mm_min_ps(d, _mm_sub_ps(two_pi, d));
    _mm_store_ps(c + e, _mm_add_ps(_mm_load_ps(c + e), _mm_max_ps(_mm_mul_ps(d, d), zero)));
  }
}

__attribute__((target("avx2"))) void accumulate_avx2(const float* a, float q, float* c, size_t n) {
  const __m256 vq = _mm256_set1_ps(q), two_pi = _mm256_set1_ps(static_cast<float>(2 * M_PI)),
               zero = _mm256_setzero_ps();
  const __m256 abs_mask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
  for (size_t e = 0; e < n; e += 8) {
    __m256 d = _mm256_and_ps(_mm256_sub_ps(_mm256_load_ps(a + e), vq), abs_mask);
    d = _mm256_min_ps(d, _mm256_sub_ps(two_pi, d));
    _mm256_store_ps(c + e, _mm256_add_ps(_mm256_load_ps(c + e), _mm256_max_ps(_mm256_mul_ps(d, d), zero)));
  }
}

/// The seed's distance per entry of one block from the summed squared differences s = c[i]
/// over the common pairs: S_L = S_Q = s on them; each side adds pi^2 per pair only it has.
[[gnu::always_inline]] inline void finish_block(const uint64_t* masks, const float* counts, uint64_t qmask,
                                                uint64_t ignore, float nq, float* c, size_t n) {
  const float pi2 = static_cast<float>(kPi2);
  for (size_t i = 0; i < n; ++i) {
    const float k = static_cast<float>(std::popcount(masks[i] & qmask));
    const float ne = ignore ? static_cast<float>(std::popcount(masks[i] & ~ignore)) : counts[i], s = c[i];
    c[i] = (ne > 0 ? (s + (ne - k) * pi2) / ne : pi2) + (nq > 0 ? (s + (nq - k) * pi2) / nq : pi2);
  }
}
/// The same with the POPCNT instruction (every AVX2 CPU has it; the generic build calls libgcc).
__attribute__((target("popcnt"))) void finish_block_popcnt(const uint64_t* masks, const float* counts, uint64_t qmask,
                                                           uint64_t ignore, float nq, float* c, size_t n) {
  finish_block(masks, counts, qmask, ignore, nq, c, n);
}

// Leave-one-colour-out in one pass (match_k_leave_one_out). Each pair's squared differences
// are computed once and added to the total T and to the sums S_a, S_b of its two colours; the
// sum without colour j is then T - S_j. Both sides' pair sets are every pair of their colours
// (PoseIndex::colour_sets_), so the counts are triangular numbers: with m_e the entry's
// colours, c = |entry ∩ query| and b = [j in entry], the entry keeps tri(m_e - b) pairs, the
// common ones tri(c - b), the query tri(m_q - 1).
// __restrict: without it the three stores may alias and nothing is vectorised.
[[gnu::always_inline]] inline void accumulate3(const float* __restrict a, float q, float* __restrict t,
                                               float* __restrict sa, float* __restrict sb, size_t n) {
  const float two_pi = static_cast<float>(2 * M_PI);
  for (size_t e = 0; e < n; ++e) {
    float d = std::fabs(a[e] - q);
    d = std::min(d, two_pi - d);
    // NaN (the entry lacks the pair) -> 0, as accumulate_*: x86 max takes the second operand.
    const float sq = d * d > 0.f ? d * d : 0.f;
    t[e] += sq, sa[e] += sq, sb[e] += sq;
  }
}
__attribute__((target("avx2"))) void accumulate3_avx2(const float* a, float q, float* t, float* sa, float* sb,
                                                      size_t n) {
  accumulate3(a, q, t, sa, sb, n);
}
void accumulate3_generic(const float* a, float q, float* t, float* sa, float* sb, size_t n) {
  accumulate3(a, q, t, sa, sb, n);
}

struct LeaveOneOutQuery {
  int colours = 0;   ///< number of glove colours
  uint32_t set = 0;  ///< the query's colours
  int m = 0;         ///< |set|
  float penalty = 0;
  const float* const* sums;  ///< [colour] -> S_colour of this block; sums[colours] = T
};

/// The seed's distance (s + (ne - k) pi^2) / ne + (s + (nq - k) pi^2) / nq, a side with no
/// pairs adding pi^2, written as pi^2 + (s - k pi^2) / ne per side with the query's 1 / nq
/// (0 when nq = 0) given: branch-free, so the entry loops vectorise.
[[gnu::always_inline]] inline float seed_distance(float s, float ne, float k, float inv_nq) {
  const float pi2 = static_cast<float>(kPi2);
  const float r = 1.f / std::max(ne, 1.f);  // outside the select: a division may not be speculated
  const float inv_ne = ne > 0.f ? r : 0.f;
  const float sk = s - k * pi2;
  return 2.f * pi2 + sk * inv_ne + sk * inv_nq;
}

/// best[i] = min(D, min_j D_{-j} + penalty) for the block's entries (sets[i], sizes[i] =
/// |sets[i]|).
[[gnu::always_inline]] inline void finish_leave_one_out(const LeaveOneOutQuery& q, const uint32_t* __restrict sets,
                                                        const float* __restrict sizes, float* __restrict common,
                                                        float* __restrict best, size_t n) {
  auto tri = [](float x) { return 0.5f * x * (x - 1.f); };
  for (size_t i = 0; i < n; ++i) common[i] = static_cast<float>(std::popcount(sets[i] & q.set));
  const float* __restrict t = q.sums[q.colours];
  const float nq = tri(static_cast<float>(q.m)), nq_j = tri(static_cast<float>(q.m - 1));
  const float inv_nq = nq > 0 ? 1.f / nq : 0.f, inv_nq_j = nq_j > 0 ? 1.f / nq_j : 0.f;
  for (size_t i = 0; i < n; ++i) best[i] = seed_distance(t[i], tri(sizes[i]), tri(common[i]), inv_nq);
  for (int j = 0; j < q.colours; ++j) {
    if (!((q.set >> j) & 1u)) continue;
    const float* __restrict sj = q.sums[j];
    for (size_t i = 0; i < n; ++i) {
      const float b = static_cast<float>(static_cast<int>((sets[i] >> j) & 1u));
      const float d = seed_distance(t[i] - sj[i], tri(sizes[i] - b), tri(common[i] - b), inv_nq_j) + q.penalty;
      best[i] = std::min(best[i], d);
    }
  }
}
__attribute__((target("avx2,popcnt"))) void finish_leave_one_out_avx2(const LeaveOneOutQuery& q, const uint32_t* sets,
                                                                      const float* sizes, float* common, float* best,
                                                                      size_t n) {
  finish_leave_one_out(q, sets, sizes, common, best, n);
}
void finish_leave_one_out_generic(const LeaveOneOutQuery& q, const uint32_t* sets, const float* sizes, float* common,
                                  float* best, size_t n) {
  finish_leave_one_out(q, sets, sizes, common, best, n);
}

/// The pairs of every colour in `set` (pair_index order), as a pair mask.
uint64_t pairs_of(uint32_t set, int colours) {
  uint64_t m = 0;
  for (int i = 0, p = 0; i < colours; ++i)
    for (int j = i + 1; j < colours; ++j, ++p)
      if (((set >> i) & 1u) && ((set >> j) & 1u)) m |= uint64_t{1} << p;
  return m;
}
}  // namespace

void PoseIndex::build(const PoseLibrary& lib) {
  n_ = lib.entries.size();
  pairs_ = lib.num_pairs();
  stride_ = (n_ + kBlock - 1) / kBlock * kBlock;
  angles_.assign(static_cast<size_t>(pairs_) * stride_ + 16, std::numeric_limits<float>::quiet_NaN());
  // 32-byte aligned view into angles_ (load_ps needs alignment).
  masks_.assign(n_, 0);
  counts_.assign(n_, 0);
  pose_id_.assign(n_, 0);
  std::map<std::string, int> pose_ids;
  // Rows start at the first 32-byte boundary of the buffer (match() reads from there).
  const size_t offset = (32 - reinterpret_cast<uintptr_t>(angles_.data()) % 32) % 32 / sizeof(float);
  for (size_t i = 0; i < n_; ++i) {
    const auto& e = lib.entries[i];
    for (int p = 0; p < pairs_; ++p)
      if (!std::isnan(e.angles[p])) angles_[offset + p * stride_ + i] = static_cast<float>(e.angles[p]);
    masks_[i] = e.pair_mask;
    counts_[i] = static_cast<float>(std::popcount(e.pair_mask));
    pose_id_[i] = pose_ids.emplace(e.pose, static_cast<int>(pose_ids.size())).first->second;
  }
  dist_.assign(stride_ + 16, 0.f);
  avx2_ = cpu_has_avx2();
  // Colour sets for the one-pass leave-one-out: every entry's pairs must be every pair of the
  // colours its pairs name (true of entries made from images; a hand-edited file may differ).
  colours_ = lib.num_colors();
  pair_colours_.clear();
  for (int i = 0; i < colours_; ++i)
    for (int j = i + 1; j < colours_; ++j) pair_colours_.push_back({i, j});
  sets_.assign(n_, 0);
  sizes_.assign(n_, 0);
  colour_sets_ = colours_ <= kMaxGloveColors;
  for (size_t i = 0; i < n_ && colour_sets_; ++i) {
    uint32_t set = 0;
    for (int p = 0; p < pairs_; ++p)
      if ((masks_[i] >> p) & 1u) set |= (1u << pair_colours_[p].first) | (1u << pair_colours_[p].second);
    sets_[i] = set;
    sizes_[i] = static_cast<float>(std::popcount(set));
    colour_sets_ = pairs_of(set, colours_) == masks_[i];
  }
}

namespace {
template <typename T>
T* align32(std::vector<T>& v) {
  auto p = reinterpret_cast<uintptr_t>(v.data());
  return reinterpret_cast<T*>((p + 31) & ~uintptr_t{31});
}
template <typename T>
const T* align32(const std::vector<T>& v) {
  auto p = reinterpret_cast<uintptr_t>(v.data());
  return reinterpret_cast<const T*>((p + 31) & ~uintptr_t{31});
}
}  // namespace

PoseMatch PoseIndex::match(const PoseIdentifier& q) const { return match(q, nullptr); }

const float* PoseIndex::distances(const PoseIdentifier& q, uint64_t ignore) const {
  if (static_cast<int>(q.angles.size()) != pairs_)
    throw InputError("pose index: identifier has " + std::to_string(q.angles.size()) + " pairs, library " +
                     std::to_string(pairs_));
  // Rows start at the first 32-byte boundary of angles_ (see build()); rows are stride_
  // long, a multiple of kBlock (itself a multiple of 8), so every row start is aligned.
  const float* base = align32(angles_);
  float* c_all = align32(dist_);
  const uint64_t qmask = q.pair_mask & ~ignore;
  const float nq = static_cast<float>(std::popcount(qmask));
  for (size_t b = 0; b < n_; b += kBlock) {
    const size_t len = std::min(kBlock, stride_ - b);
    float* c = c_all + b;
    std::fill(c, c + len, 0.f);
    for (int p = 0; p < pairs_; ++p) {
      if (!((qmask >> p) & 1u)) continue;
      const float* a = base + static_cast<size_t>(p) * stride_ + b;
      const float qa = static_cast<float>(q.angles[p]);
      if (avx2_)
        accumulate_avx2(a, qa, c, len);
      else
        accumulate_sse(a, qa, c, len);
    }
    const size_t end = std::min(n_, b + kBlock);
    if (avx2_)
      finish_block_popcnt(masks_.data() + b, counts_.data() + b, qmask, ignore, nq, c, end - b);
    else
      finish_block(masks_.data() + b, counts_.data() + b, qmask, ignore, nq, c, end - b);
  }
  return c_all;
}

PoseMatch PoseIndex::match(const PoseIdentifier& q, PoseMatch* runner_up) const {
  PoseMatch best;
  if (runner_up) *runner_up = {};
  if (n_ == 0) return best;
  const float* dist = distances(q);
  int best_pose = -1;
  float best_d = std::numeric_limits<float>::infinity(), second_d = best_d;
  int second_i = -1;
  for (size_t i = 0; i < n_; ++i) {
    const float d = dist[i];
    if (d < best_d) {
      if (best_pose >= 0 && pose_id_[i] != best_pose) second_d = best_d, second_i = best.entry;
      best_d = d;
      best = {static_cast<int>(i), d};
      best_pose = pose_id_[i];
    } else if (d < second_d && pose_id_[i] != best_pose) {
      second_d = d;
      second_i = static_cast<int>(i);
    }
  }
  if (runner_up && second_i >= 0) *runner_up = {second_i, second_d};
  return best;
}

void PoseIndex::match_k(const PoseIdentifier& q, int k, std::vector<PoseMatch>& out, uint64_t ignore) const {
  out.clear();
  if (n_ == 0 || k <= 0) return;
  select_k(distances(q, ignore), k, out);
}

void PoseIndex::match_k_leave_one_out(const PoseIdentifier& q, int k, double penalty,
                                      std::vector<PoseMatch>& out) const {
  out.clear();
  if (n_ == 0 || k <= 0) return;
  if (penalty < 0) return select_k(distances(q), k, out);
  uint32_t qset = 0;
  for (int c = 0; c < q.num_colors && c < 32; ++c)
    if (q.color_present[c]) qset |= 1u << c;
  if (colour_sets_ && q.num_colors == colours_ && pairs_of(qset, colours_) == q.pair_mask) {
    leave_one_out_one_pass(q, qset, static_cast<float>(penalty));
    return select_k(best_.data(), k, out);
  }
  // The general case: one full pass per dropped colour.
  const float* d = distances(q);
  best_.assign(d, d + n_);
  const int n = q.num_colors;
  const float pen = static_cast<float>(penalty);
  for (int drop = 0; drop < n; ++drop) {
    if (!q.color_present[drop]) continue;
    uint64_t ignore = 0;
    for (int j = 0; j < n; ++j)
      if (j != drop) ignore |= uint64_t{1} << PoseIdentifier::pair_index(std::min(j, drop), std::max(j, drop), n);
    const float* dd = distances(q, ignore);
    for (size_t i = 0; i < n_; ++i) best_[i] = std::min(best_[i], dd[i] + pen);
  }
  select_k(best_.data(), k, out);
}

void PoseIndex::leave_one_out_one_pass(const PoseIdentifier& q, uint32_t qset, float penalty) const {
  constexpr size_t kLooBlock = 512;  // (colours + 1) partial sums of a block stay in L1
  const size_t rows = static_cast<size_t>(colours_) + 1;
  sums_.resize(rows * kLooBlock + 8);
  common_.resize(kLooBlock);
  best_.resize(stride_);
  float* sums = align32(sums_);
  std::array<const float*, kMaxGloveColors + 1> rows_of{};
  for (size_t r = 0; r < rows; ++r) rows_of[r] = sums + r * kLooBlock;
  LeaveOneOutQuery lq;
  lq.colours = colours_, lq.set = qset, lq.m = std::popcount(qset), lq.penalty = penalty, lq.sums = rows_of.data();
  const float* base = align32(angles_);
  float* total = sums + static_cast<size_t>(colours_) * kLooBlock;
  for (size_t b = 0; b < n_; b += kLooBlock) {
    const size_t len = std::min(kLooBlock, stride_ - b);  // stride_ is a multiple of kLooBlock
    std::fill(sums, sums + rows * kLooBlock, 0.f);
    for (int p = 0; p < pairs_; ++p) {
      if (!((q.pair_mask >> p) & 1u)) continue;
      const float* a = base + static_cast<size_t>(p) * stride_ + b;
      const float qa = static_cast<float>(q.angles[p]);
      float* sa = sums + static_cast<size_t>(pair_colours_[p].first) * kLooBlock;
      float* sb = sums + static_cast<size_t>(pair_colours_[p].second) * kLooBlock;
      if (avx2_)
        accumulate3_avx2(a, qa, total, sa, sb, len);
      else
        accumulate3_generic(a, qa, total, sa, sb, len);
    }
    const size_t end = std::min(n_, b + kLooBlock);
    if (avx2_)
      finish_leave_one_out_avx2(lq, sets_.data() + b, sizes_.data() + b, common_.data(), best_.data() + b, end - b);
    else
      finish_leave_one_out_generic(lq, sets_.data() + b, sizes_.data() + b, common_.data(), best_.data() + b, end - b);
  }
}

void PoseIndex::select_k(const float* dist, int k, std::vector<PoseMatch>& out) const {
  out.clear();
  k = std::min<int>(k, static_cast<int>(n_));
  auto by_distance = [](const PoseMatch& a, const PoseMatch& b) {
    return a.distance < b.distance || (a.distance == b.distance && a.entry < b.entry);
  };
  if (k <= 64) {
    // Insertion into a small sorted list; only entries better than the k-th get there.
    float worst = std::numeric_limits<float>::infinity();
    for (size_t i = 0; i < n_; ++i) {
      const float d = dist[i];
      if (static_cast<int>(out.size()) == k && !(d < worst)) continue;
      PoseMatch m{static_cast<int>(i), d};
      out.insert(std::upper_bound(out.begin(), out.end(), m, by_distance), m);
      if (static_cast<int>(out.size()) > k) out.pop_back();
      if (static_cast<int>(out.size()) == k) worst = static_cast<float>(out.back().distance);
    }
    return;
  }
  const size_t step = n_ / (4 * static_cast<size_t>(k));
  if (step >= 2) {
    // A bound from every step-th entry: its rank about 1.5 k / step is, with high probability,
    // above the k-th smallest of all. Every entry at or below the bound is a candidate; when
    // there are at least k, the k best of all are among them (ties included), so by_distance
    // on the candidates alone gives the same k. Otherwise fall through to the whole list.
    kth_.clear();
    for (size_t i = 0; i < n_; i += step) kth_.push_back(dist[i]);
    const size_t rank = std::min(kth_.size() - 1, (static_cast<size_t>(k) + step - 1) / step * 3 / 2 + 2);
    std::nth_element(kth_.begin(), kth_.begin() + static_cast<std::ptrdiff_t>(rank), kth_.end());
    const float bound = kth_[rank];
    for (size_t i = 0; i < n_; ++i)
      if (dist[i] <= bound) out.push_back({static_cast<int>(i), dist[i]});
    if (out.size() >= static_cast<size_t>(k)) {
      std::nth_element(out.begin(), out.begin() + (k - 1), out.end(), by_distance);
      out.resize(static_cast<size_t>(k));
      std::sort(out.begin(), out.end(), by_distance);
      return;
    }
    out.clear();
  }
  out.resize(n_);
  for (size_t i = 0; i < n_; ++i) out[i] = {static_cast<int>(i), dist[i]};
  if (static_cast<size_t>(k) < n_) {
    std::nth_element(out.begin(), out.begin() + k, out.end(), by_distance);
    out.resize(k);
  }
  std::sort(out.begin(), out.end(), by_distance);
}

// ----------------------------------------------------------------------------- placement

namespace {
struct Fit {
  double a = 1, b = 0;  // scale * (cos, sin)
  cv::Point2d t;        // observed = R s x + t
  double rms = 0;
};
Fit fit_similarity(const cv::Point2d* src, const cv::Point2d* dst, size_t n) {
  Fit f;
  cv::Point2d ms{0, 0}, md{0, 0};
  for (size_t i = 0; i < n; ++i) ms += src[i], md += dst[i];
  ms *= 1.0 / n;
  md *= 1.0 / n;
  if (n >= 2) {
    // Complex least squares: (a + ib) = sum conj(z) w / sum |z|^2 over centred points.
    double num_re = 0, num_im = 0, den = 0;
    for (size_t i = 0; i < n; ++i) {
      const cv::Point2d z = src[i] - ms, w = dst[i] - md;
      num_re += z.x * w.x + z.y * w.y;
      num_im += z.x * w.y - z.y * w.x;
      den += z.x * z.x + z.y * z.y;
    }
    if (den > 1e-12) f.a = num_re / den, f.b = num_im / den;
  }
  f.t = md - cv::Point2d(f.a * ms.x - f.b * ms.y, f.b * ms.x + f.a * ms.y);
  double ss = 0;
  for (size_t i = 0; i < n; ++i) {
    const cv::Point2d p(f.a * src[i].x - f.b * src[i].y + f.t.x, f.b * src[i].x + f.a * src[i].y + f.t.y);
    const cv::Point2d r = p - dst[i];
    ss += r.dot(r);
  }
  f.rms = std::sqrt(ss / n);
  return f;
}
}  // namespace

LayoutScore layout_residual(const PoseLibraryEntry& e, const PoseIdentifier& q, int skip_color) {
  LayoutScore out;
  const int n = std::min<int>(q.num_colors, static_cast<int>(e.centroids.size()));
  double sx = 0, sy = 0, dx = 0, dy = 0;
  for (int c = 0; c < n; ++c) {
    if (c == skip_color) continue;
    const bool a = e.color_present[c], b = q.color_present[c];
    if (a && b) {
      ++out.common;
      sx += e.centroids[c].x, sy += e.centroids[c].y, dx += q.centroids[c].x, dy += q.centroids[c].y;
    } else if (a != b) {
      ++out.missing;
    }
  }
  if (out.common < 3) return out;
  const double inv = 1.0 / out.common;
  sx *= inv, sy *= inv, dx *= inv, dy *= inv;
  double ss = 0, dd = 0, re = 0, im = 0;
  for (int c = 0; c < n; ++c) {
    if (c == skip_color || !e.color_present[c] || !q.color_present[c]) continue;
    const double ax = e.centroids[c].x - sx, ay = e.centroids[c].y - sy;
    const double bx = q.centroids[c].x - dx, by = q.centroids[c].y - dy;
    ss += ax * ax + ay * ay, dd += bx * bx + by * by;
    re += ax * bx + ay * by, im += ax * by - ay * bx;  // conj(s) * d
  }
  if (ss <= 1e-12 || dd <= 1e-12) return out;
  out.residual = std::clamp(1.0 - (re * re + im * im) / (ss * dd), 0.0, 1.0);
  const double norm = std::hypot(re, im);
  if (norm > 1e-12) out.rotation_cos = re / norm, out.rotation_sin = im / norm;
  return out;
}

namespace {

constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

cv::Vec2d ellipticity_of(const cv::Vec3d& v) {
  const double t = v[0] + v[2];
  return t > 0 ? cv::Vec2d((v[0] - v[2]) / t, 2 * v[1] / t) : cv::Vec2d(kUnknown, kUnknown);
}

// Entries keep areas as double, identifiers as pixel counts: one fill for both.
template <class Area>
void fill_patch_terms(const std::vector<uint8_t>& present, const std::vector<Area>& areas,
                      const std::vector<cv::Vec3d>& covariances, PatchTerms& out) {
  const size_t n = present.size();
  out.log_area.assign(n, kUnknown);
  out.ellipticity.assign(n, cv::Vec2d(kUnknown, kUnknown));
  for (size_t c = 0; c < n; ++c) {
    if (!present[c]) continue;
    if (c < areas.size() && areas[c] > 0) out.log_area[c] = std::log(static_cast<double>(areas[c]));
    if (c < covariances.size()) out.ellipticity[c] = ellipticity_of(covariances[c]);
  }
}

}  // namespace

void patch_terms(const PoseLibraryEntry& e, PatchTerms& out) {
  fill_patch_terms(e.color_present, e.areas, e.covariances, out);
}

void patch_terms(const PoseIdentifier& q, PatchTerms& out) {
  fill_patch_terms(q.color_present, q.areas, q.covariances, out);
}

double shape_distance(const PatchTerms& e, const PatchTerms& q, double rotation_cos, double rotation_sin) {
  const size_t n = std::min(e.ellipticity.size(), q.ellipticity.size());
  // e^{2 i phi}
  const double c2 = rotation_cos * rotation_cos - rotation_sin * rotation_sin, s2 = 2 * rotation_cos * rotation_sin;
  double sum = 0;
  int k = 0;
  for (size_t c = 0; c < n; ++c) {
    const cv::Vec2d &a = e.ellipticity[c], &b = q.ellipticity[c];
    if (std::isnan(a[0]) || std::isnan(b[0])) continue;  // absent on a side, or its shape unknown
    const double dx = b[0] - (c2 * a[0] - s2 * a[1]), dy = b[1] - (s2 * a[0] + c2 * a[1]);
    sum += dx * dx + dy * dy, ++k;
  }
  return k ? sum / k : 0.0;
}

double shape_distance(const PoseLibraryEntry& e, const PoseIdentifier& q, double rotation_cos, double rotation_sin) {
  if (e.covariances.empty()) return 0.0;
  PatchTerms a, b;
  patch_terms(e, a);
  patch_terms(q, b);
  return shape_distance(a, b, rotation_cos, rotation_sin);
}

double layout_residual_best_drop(const PoseLibraryEntry& e, const PoseIdentifier& q) {
  // Raw moments over the common colours once; each colour's drop subtracts its own terms and
  // centres with n - 1: ss = sum |s|^2 - |sum s|^2 / n, dd alike, cross = sum conj(s) d -
  // conj(sum s) sum d / n. O(n) for all drops instead of two passes per drop.
  const int n = std::min<int>(q.num_colors, static_cast<int>(e.centroids.size()));
  double sx = 0, sy = 0, dx = 0, dy = 0, qs = 0, qd = 0, re = 0, im = 0;
  int common = 0;
  for (int c = 0; c < n; ++c) {
    if (!e.color_present[c] || !q.color_present[c]) continue;
    const cv::Point2d a = e.centroids[c], b = q.centroids[c];
    ++common;
    sx += a.x, sy += a.y, dx += b.x, dy += b.y;
    qs += a.x * a.x + a.y * a.y, qd += b.x * b.x + b.y * b.y;
    re += a.x * b.x + a.y * b.y, im += a.x * b.y - a.y * b.x;
  }
  double best = 1.0;
  if (common - 1 < 3) return best;
  const double inv = 1.0 / (common - 1);
  for (int c = 0; c < n; ++c) {
    if (!e.color_present[c] || !q.color_present[c]) continue;
    const cv::Point2d a = e.centroids[c], b = q.centroids[c];
    const double Sx = sx - a.x, Sy = sy - a.y, Dx = dx - b.x, Dy = dy - b.y;
    const double ss = qs - (a.x * a.x + a.y * a.y) - (Sx * Sx + Sy * Sy) * inv;
    const double dd = qd - (b.x * b.x + b.y * b.y) - (Dx * Dx + Dy * Dy) * inv;
    const double cr = re - (a.x * b.x + a.y * b.y) - (Sx * Dx + Sy * Dy) * inv;
    const double ci = im - (a.x * b.y - a.y * b.x) - (Sx * Dy - Sy * Dx) * inv;
    if (ss <= 1e-12 || dd <= 1e-12) continue;
    best = std::min(best, std::clamp(1.0 - (cr * cr + ci * ci) / (ss * dd), 0.0, 1.0));
  }
  return best;
}

AreaLogStats area_log_stats(const PatchTerms& e, const PatchTerms& q) {
  AreaLogStats out;
  const size_t n = std::min(e.log_area.size(), q.log_area.size());
  double sum = 0, sum2 = 0;
  int k = 0;
  for (size_t c = 0; c < n; ++c) {
    if (std::isnan(e.log_area[c]) || std::isnan(q.log_area[c])) continue;
    const double l = q.log_area[c] - e.log_area[c];
    sum += l, sum2 += l * l, ++k;
  }
  out.count = k;
  if (k < 2) return out;
  out.mean = sum / k;
  out.spread = std::max(0.0, sum2 / k - out.mean * out.mean);
  return out;
}

AreaLogStats area_log_stats(const PoseLibraryEntry& e, const PoseIdentifier& q) {
  if (e.areas.empty()) return {};
  PatchTerms a, b;
  patch_terms(e, a);
  patch_terms(q, b);
  return area_log_stats(a, b);
}

double area_log_spread(const PoseLibraryEntry& e, const PoseIdentifier& q) { return area_log_stats(e, q).spread; }

HandPlacement place_hand(const PoseLibraryEntry& e, const PoseIdentifier& q, bool robust) {
  HandPlacement h;
  // Fixed-size scratch (at most kMaxGloveColors colours): called several times per frame.
  std::array<cv::Point2d, kMaxGloveColors> src, dst, s2, d2;
  const int n = std::min({q.num_colors, static_cast<int>(e.centroids.size()), kMaxGloveColors});
  size_t m = 0;
  for (int c = 0; c < n; ++c)
    if (q.color_present[c] && e.color_present[c]) src[m] = e.centroids[c], dst[m] = q.centroids[c], ++m;
  if (m == 0) return h;
  Fit f = fit_similarity(src.data(), dst.data(), m);
  if (robust && m >= 4) {
    // One outlier-rejection round (a centroid dragged by glove-coloured clutter or a partly
    // hidden patch): refit without each colour in turn; drop the colour whose removal
    // shrinks the residual the most, when the rest then fit at least 3x better and the
    // dropped centroid is > 4 px from where the refit puts it.
    size_t best_k = m;
    Fit best_fit;
    double best_rms = f.rms;
    for (size_t k = 0; k < m; ++k) {
      size_t j = 0;
      for (size_t i = 0; i < m; ++i)
        if (i != k) s2[j] = src[i], d2[j] = dst[i], ++j;
      const Fit g = fit_similarity(s2.data(), d2.data(), j);
      if (g.rms < best_rms) best_rms = g.rms, best_k = k, best_fit = g;
    }
    if (best_k < m && best_rms * 3.0 < f.rms) {
      const cv::Point2d& z = src[best_k];
      const cv::Point2d p(best_fit.a * z.x - best_fit.b * z.y + best_fit.t.x,
                          best_fit.b * z.x + best_fit.a * z.y + best_fit.t.y);
      if (cv::norm(p - dst[best_k]) > 4.0) {
        for (size_t i = best_k + 1; i < m; ++i) src[i - 1] = src[i], dst[i - 1] = dst[i];
        --m;
        f = best_fit;
      }
    }
  }
  h.valid = true;
  h.colors_used = static_cast<int>(m);
  h.a = f.a, h.b = f.b, h.t = f.t;
  h.center = h.map(e.center);
  h.scale = std::hypot(f.a, f.b) * e.scale;
  h.angle_deg = std::atan2(f.b, f.a) * 180.0 / M_PI;
  h.rms_px = f.rms;
  return h;
}

}  // namespace handsight
