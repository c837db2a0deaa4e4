// Seed 000 §3.3.3 / appendix B matcher rules, the fast index against brute force, library
// files (round trip, merge, bad files) and the §3.1 placement recovery.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <tuple>

#include <opencv2/core.hpp>

#include "glove_seed_matcher.hpp"
#include "handsight/core/error.hpp"
#include "handsight/recognise/pose_library.hpp"
#include "source_dir.hpp"

using namespace handsight;
namespace fs = std::filesystem;

namespace {
PoseIdentifier identifier_of(const std::vector<cv::Point2d>& pts, std::vector<int64_t> areas = {}) {
  std::vector<ColorObservation> obs(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) obs[i] = {pts[i], areas.empty() ? 100 : areas[i]};
  PoseIdentifier id;
  compute_identifier(obs, 50, id);
  return id;
}
PoseLibrary library_of(int n) {
  PoseLibrary lib;
  for (int i = 0; i < n; ++i) lib.color_names.push_back("c" + std::to_string(i));
  return lib;
}
std::vector<cv::Point2d> random_points(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(50, 450);
  std::vector<cv::Point2d> p(n);
  for (auto& x : p) x = {u(rng), u(rng)};
  return p;
}
fs::path temp_dir() {
  auto d = fs::temp_directory_path() / ("handsight_poselib_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}
/// Loading `path` must throw an InputError whose message names the file and contains `fragment`.
void expect_load_error(const std::string& path, const std::string& fragment) {
  try {
    PoseLibrary::load(path);
    ADD_FAILURE() << path << " loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}
}  // namespace

TEST(PoseMatcher, IdenticalIsZero) {
  std::mt19937 rng(1);
  const auto pts = random_points(rng, 6);
  const auto q = identifier_of(pts);
  const auto e = PoseLibraryEntry::from_identifier(q, "a", {0, 0, 0});
  EXPECT_DOUBLE_EQ(symmetric_distance(q, e), 0.0);
}

TEST(PoseMatcher, MissingPairCostsPiSquared) {
  // 4 colours, all present in the entry (6 pairs); colour 3 missing in the query (3 pairs).
  const std::vector<cv::Point2d> pts = {{0, 0}, {100, 0}, {0, 100}, {100, 100}};
  const auto e = PoseLibraryEntry::from_identifier(identifier_of(pts), "a", {0, 0, 0});
  const auto q = identifier_of(pts, {100, 100, 100, 0});
  // Library side: 3 pairs absent from the query at pi^2 each over 6; query side: all 3 match.
  EXPECT_NEAR(symmetric_distance(q, e), 3 * M_PI * M_PI / 6 + 0.0, 1e-12);
  // And the other way round (the rule is symmetric).
  const auto e2 = PoseLibraryEntry::from_identifier(q, "b", {0, 0, 0});
  const auto q2 = identifier_of(pts);
  EXPECT_NEAR(symmetric_distance(q2, e2), 0.0 + 3 * M_PI * M_PI / 6, 1e-12);
}

TEST(PoseMatcher, MatchesTheSeedFormulaWrittenDirectly) {
  // Away from the +-pi seam our rule must equal appendix B's arithmetic (without the seed's
  // self keys, which only change its divisors): check against a direct re-computation.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    auto pa = random_points(rng, 5), pb = random_points(rng, 5);
    std::vector<int64_t> aa(5, 100), ab(5, 100);
    aa[trial % 5] = 0;
    ab[(trial / 5) % 5] = 0;
    const auto qa = identifier_of(pa, aa), qb = identifier_of(pb, ab);
    const auto e = PoseLibraryEntry::from_identifier(qb, "x", {0, 0, 0});
    double sl = 0, sc = 0;
    int nl = 0, nc = 0;
    for (int p = 0; p < 10; ++p) {
      const bool inl = qb.has_pair(p), inc = qa.has_pair(p);
      double d = M_PI;
      if (inl && inc) {
        d = qb.angles[p] - qa.angles[p];
        while (d > M_PI) d -= 2 * M_PI;
        while (d <= -M_PI) d += 2 * M_PI;
      }
      if (inl) sl += d * d, ++nl;
      if (inc) sc += d * d, ++nc;
    }
    EXPECT_NEAR(symmetric_distance(qa, e), sl / nl + sc / nc, 1e-12);
  }
}

TEST(PoseMatcher, WrapAroundAtPlusMinusPi) {
  // Two colours: the angle of 0 -> 1 is 179 deg in one, -179 deg in the other.
  const double deg = M_PI / 180;
  const auto qa = identifier_of({{100, 100}, {100 + 100 * std::cos(179 * deg), 100 + 100 * std::sin(179 * deg)}});
  const auto qb = identifier_of({{100, 100}, {100 + 100 * std::cos(-179 * deg), 100 + 100 * std::sin(-179 * deg)}});
  const auto e = PoseLibraryEntry::from_identifier(qb, "b", {0, 0, 0});
  const double d2 = (2 * deg) * (2 * deg);
  EXPECT_NEAR(symmetric_distance(qa, e), d2 + d2, 1e-12);
  // The seed's literal matcher subtracts raw angles: 358 deg apart.
  using namespace handsight::reference;
  SeedAngleMap a{{{0, 1}, 179 * deg}}, b{{{0, 1}, -179 * deg}};
  EXPECT_NEAR(seed_distance(a, b), 2 * std::pow(358 * deg, 2), 1e-9);
}

TEST(PoseMatcher, EmptyQueryCostsTheMaximum) {
  const auto e = PoseLibraryEntry::from_identifier(identifier_of({{0, 0}, {10, 0}, {0, 10}}), "a", {0, 0, 0});
  const auto q = identifier_of({{0, 0}, {10, 0}, {0, 10}}, {0, 0, 0});
  EXPECT_NEAR(symmetric_distance(q, e), 2 * M_PI * M_PI, 1e-12);
}

TEST(PoseIndex, ReturnsTheBruteForceBestOnRandomLibraries) {
  std::mt19937 rng(11);
  for (int n_colors : {3, 6, 8, 11}) {
    PoseLibrary lib = library_of(n_colors);
    std::bernoulli_distribution drop(0.1);
    for (int k = 0; k < 3000; ++k) {
      auto pts = random_points(rng, n_colors);
      std::vector<int64_t> areas(n_colors, 100);
      for (auto& a : areas)
        if (drop(rng)) a = 0;
      lib.add(PoseLibraryEntry::from_identifier(identifier_of(pts, areas), "p" + std::to_string(k % 17), {0, 0, 0}));
    }
    PoseIndex index;
    index.build(lib);
    ASSERT_EQ(index.size(), lib.entries.size());
    for (int t = 0; t < 40; ++t) {
      // Half the queries are perturbed library entries (a clear winner), half random.
      PoseIdentifier q;
      if (t % 2 == 0) {
        const auto& e = lib.entries[rng() % lib.entries.size()];
        std::vector<cv::Point2d> pts = e.centroids;
        std::normal_distribution<double> jitter(0, 3);
        std::vector<int64_t> areas(n_colors);
        for (int c = 0; c < n_colors; ++c)
          pts[c] += cv::Point2d(jitter(rng), jitter(rng)), areas[c] = e.color_present[c] ? 100 : 0;
        q = identifier_of(pts, areas);
      } else {
        std::vector<int64_t> areas(n_colors, 100);
        for (auto& a : areas)
          if (drop(rng)) a = 0;
        q = identifier_of(random_points(rng, n_colors), areas);
      }
      const PoseMatch brute = match_brute_force(lib, q);
      PoseMatch other;
      const PoseMatch fast = index.match(q, &other);
      ASSERT_TRUE(fast.valid());
      if (fast.entry != brute.entry) {
        // Only a float-rounding tie may differ: the distances must agree to float precision.
        EXPECT_NEAR(symmetric_distance(q, lib.entries[fast.entry]), brute.distance, 1e-5) << n_colors << " " << t;
      }
      EXPECT_NEAR(fast.distance, brute.distance, 1e-4 * (1 + brute.distance));
      // Runner-up of another pose = brute-force best among the other poses.
      double best_other = INFINITY;
      for (const auto& e : lib.entries)
        if (e.pose != lib.entries[fast.entry].pose) best_other = std::min(best_other, symmetric_distance(q, e));
      ASSERT_TRUE(other.valid());
      EXPECT_NEAR(other.distance, best_other, 1e-4 * (1 + best_other));
    }
  }
}

TEST(PoseIndex, KBestAndIgnoredPairsMatchBruteForce) {
  std::mt19937 rng(21);
  PoseLibrary lib = library_of(6);
  for (int k = 0; k < 500; ++k)
    lib.add(
        PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 6)), "p" + std::to_string(k), {0, 0, 0}));
  PoseIndex index;
  index.build(lib);
  const auto q = identifier_of(random_points(rng, 6));
  std::vector<PoseMatch> top;
  index.match_k(q, 10, top);
  std::vector<double> all;
  for (const auto& e : lib.entries) all.push_back(symmetric_distance(q, e));
  std::vector<double> sorted = all;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_EQ(top.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(top[i].distance, sorted[i], 1e-4);
  // Ignoring every pair of colour 2 = both sides without colour 2.
  uint64_t ignore = 0;
  for (int j = 0; j < 6; ++j)
    if (j != 2) ignore |= uint64_t{1} << PoseIdentifier::pair_index(std::min(j, 2), std::max(j, 2), 6);
  index.match_k(q, 1, top, ignore);
  PoseIdentifier q2 = q;
  q2.pair_mask &= ~ignore;
  q2.pairs_present = std::popcount(q2.pair_mask);
  double best = INFINITY;
  for (auto e : lib.entries) {
    for (int p = 0; p < 15; ++p)
      if ((ignore >> p) & 1u) e.angles[p] = NAN;
    e.update_mask();
    best = std::min(best, symmetric_distance(q2, e));
  }
  EXPECT_NEAR(top[0].distance, best, 1e-4);
}

TEST(PoseLibraryFile, RoundTripYamlAndJson) {
  std::mt19937 rng(5);
  PoseLibrary lib = library_of(5);
  for (int k = 0; k < 12; ++k) {
    std::vector<int64_t> areas(5, 100);
    areas[k % 5] = k % 3 == 0 ? 0 : 100;
    cv::Point2d c(300 + k, 200 - k);
    lib.add(PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 5), areas),
                                              "pose" + std::to_string(k % 4), {10.0 * k, -5.0, 2.5}, &c, 1.25));
  }
  const auto dir = temp_dir();
  for (const char* name : {"lib.yaml", "lib.json"}) {
    const std::string path = (dir / name).string();
    lib.save(path);
    const PoseLibrary back = PoseLibrary::load(path);
    ASSERT_EQ(back.color_names, lib.color_names);
    ASSERT_EQ(back.entries.size(), lib.entries.size());
    for (size_t i = 0; i < lib.entries.size(); ++i) {
      const auto &a = lib.entries[i], &b = back.entries[i];
      EXPECT_EQ(a.pose, b.pose);
      EXPECT_EQ(a.pair_mask, b.pair_mask);
      EXPECT_EQ(a.color_present, b.color_present);
      for (int r = 0; r < 3; ++r) EXPECT_DOUBLE_EQ(a.rotation[r], b.rotation[r]);
      for (size_t p = 0; p < a.angles.size(); ++p)
        if (!std::isnan(a.angles[p])) {
          EXPECT_NEAR(a.angles[p], b.angles[p], 1e-6);
        }
      EXPECT_NEAR(a.center.x, b.center.x, 1e-9);
      EXPECT_NEAR(a.scale, b.scale, 1e-12);
    }
  }
  fs::remove_all(dir);
}

TEST(PoseLibraryFile, MergeConcatenatesAndChecksColours) {
  std::mt19937 rng(9);
  PoseLibrary a = library_of(4), b = library_of(4);
  a.add(PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 4)), "fist", {0, 0, 0}));
  b.add(PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 4)), "open", {0, 0, 0}));
  b.add(PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 4)), "open", {0, 30, 0}));
  a.merge(b);
  ASSERT_EQ(a.entries.size(), 3u);
  EXPECT_EQ(a.entries[2].rotation[1], 30);
  EXPECT_EQ(a.pose_counts().size(), 2u);
  PoseLibrary c = library_of(5);
  EXPECT_THROW(a.merge(c), InputError);
}

TEST(PoseLibraryFile, BadFilesAreInputErrors) {
  const auto dir = temp_dir();
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  expect_load_error((dir / "missing.yaml").string(), "does not exist");
  expect_load_error(write("garbage.yaml", "%YAML:1.0\n---\n: : [ {\n"), "pose library");
  expect_load_error(write("notlib.yaml", "%YAML:1.0\n---\nfoo: 1\n"), "not a glove pose library");
  const std::string head = "%YAML:1.0\n---\nformat: handsight-glove-library\nversion: 1\ncolors: [a, b, c]\n";
  expect_load_error(write("count.yaml",
                          head + "entries:\n  - { pose: x, rotation: [0,0,0], center: [1,2], angles: [0.1, 0.2],"
                                 " present: [1,1,1], centroids: [0,0,1,1,2,2] }\n"),
                    "'angles' has 2 values");
  expect_load_error(write("range.yaml",
                          head + "entries:\n  - { pose: x, rotation: [0,0,0], center: [1,2], angles: [0.1, 0.2, 9],"
                                 " present: [1,1,1], centroids: [0,0,1,1,2,2] }\n"),
                    "outside");
  expect_load_error(write("rot.yaml",
                          head + "entries:\n  - { pose: x, rotation: [0,0], center: [1,2], angles: [0.1, 0.2, 0.3],"
                                 " present: [1,1,1], centroids: [0,0,1,1,2,2] }\n"),
                    "'rotation' needs 3");
  expect_load_error(
      write("json.json",
            "{ \"format\": \"handsight-glove-library\", \"colors\": [\"a\",\"b\"], \"entries\": [ {\"pose\": 3} ] }"),
      "'pose'");
  fs::remove_all(dir);
}

TEST(HandPlacement, RecoversAnExactSimilarityTransform) {
  std::mt19937 rng(13);
  const auto pts = random_points(rng, 7);
  const cv::Point2d center(260, 240);
  const auto e = PoseLibraryEntry::from_identifier(identifier_of(pts), "a", {0, 0, 0}, &center, 1.0);
  const double s = 0.8, th = 12.0 * M_PI / 180;
  const cv::Point2d t(40, -25);
  auto xf = [&](cv::Point2d p) {
    return cv::Point2d(s * (std::cos(th) * p.x - std::sin(th) * p.y) + t.x,
                       s * (std::sin(th) * p.x + std::cos(th) * p.y) + t.y);
  };
  std::vector<cv::Point2d> moved;
  for (const auto& p : pts) moved.push_back(xf(p));
  std::vector<int64_t> areas(7, 100);
  areas[2] = 0;  // one colour hidden: fit on the others
  const auto q = identifier_of(moved, areas);
  const HandPlacement h = place_hand(e, q);
  ASSERT_TRUE(h.valid);
  EXPECT_EQ(h.colors_used, 6);
  EXPECT_NEAR(h.scale, s, 1e-9);
  EXPECT_NEAR(h.angle_deg, 12.0, 1e-9);
  EXPECT_NEAR(h.center.x, xf(center).x, 1e-9);
  EXPECT_NEAR(h.center.y, xf(center).y, 1e-9);
  EXPECT_NEAR(h.rms_px, 0.0, 1e-9);
}

TEST(LayoutResidual, EqualsTheLeastSquaresSimilarityFitOverTheSpreadAndPrefersTheRightEntry) {
  std::mt19937 rng(21);
  const auto pts = random_points(rng, 8);
  const double s = 0.7, th = -25.0 * M_PI / 180;
  std::vector<cv::Point2d> moved;
  std::normal_distribution<double> noise(0, 2.0);
  for (const auto& p : pts)
    moved.emplace_back(s * (std::cos(th) * p.x - std::sin(th) * p.y) + 30 + noise(rng),
                       s * (std::sin(th) * p.x + std::cos(th) * p.y) - 15 + noise(rng));
  std::vector<int64_t> areas(8, 100);
  areas[5] = 0;
  const auto q = identifier_of(moved, areas);
  const auto right = PoseLibraryEntry::from_identifier(identifier_of(pts), "right", {0, 0, 0});
  // Oracle: the 2n x 4 linear least-squares problem [x -y 1 0; y x 0 1] (a b tx ty) = (u v)
  // solved by cv::solve (SVD), its residual sum over the observed points' spread about their mean.
  cv::Mat A(14, 4, CV_64F), rhs(14, 1, CV_64F);
  cv::Point2d mean(0, 0);
  int row = 0;
  for (int c = 0; c < 8; ++c) {
    if (c == 5) continue;
    const double x = pts[c].x, y = pts[c].y;
    double* a0 = A.ptr<double>(row);
    a0[0] = x, a0[1] = -y, a0[2] = 1, a0[3] = 0, rhs.at<double>(row++) = moved[c].x;
    double* a1 = A.ptr<double>(row);
    a1[0] = y, a1[1] = x, a1[2] = 0, a1[3] = 1, rhs.at<double>(row++) = moved[c].y;
    mean += moved[c];
  }
  mean *= 1.0 / 7;
  cv::Mat sol;
  ASSERT_TRUE(cv::solve(A, rhs, sol, cv::DECOMP_SVD));
  const double sse = cv::norm(A * sol - rhs, cv::NORM_L2SQR);
  double spread = 0;
  for (int c = 0; c < 8; ++c)
    if (c != 5) spread += (moved[c] - mean).dot(moved[c] - mean);
  const LayoutScore ls = layout_residual(right, q);
  EXPECT_EQ(ls.common, 7);
  EXPECT_EQ(ls.missing, 1);
  EXPECT_NEAR(ls.residual, sse / spread, 1e-9);
  EXPECT_GT(ls.residual, 0.0);
  // Noise-free: exactly 0; the residual ignores the skipped colour.
  std::vector<cv::Point2d> exact;
  for (const auto& p : pts) exact.emplace_back(2 * p.y + 5, -2 * p.x + 7);  // scale 2, rotation -90 deg
  EXPECT_NEAR(layout_residual(right, identifier_of(exact)).residual, 0.0, 1e-12);
  auto one_off = exact;
  one_off[3] += cv::Point2d(120, -80);
  EXPECT_GT(layout_residual(right, identifier_of(one_off)).residual, 0.01);
  EXPECT_NEAR(layout_residual(right, identifier_of(one_off), 3).residual, 0.0, 1e-12);
  // A different layout scores worse than the right one under the similarity.
  const auto wrong = PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 8)), "wrong", {0, 0, 0});
  EXPECT_GT(layout_residual(wrong, q).residual, 10 * ls.residual);
  // Fewer than 3 common colours: 1.
  std::vector<int64_t> two(8, 0);
  two[0] = two[1] = 100;
  EXPECT_EQ(layout_residual(right, identifier_of(moved, two)).residual, 1.0);
}

TEST(HandPlacement, DropsOneCentroidPulledByClutter) {
  std::mt19937 rng(17);
  const auto pts = random_points(rng, 7);
  const cv::Point2d center(250, 250);
  const auto e = PoseLibraryEntry::from_identifier(identifier_of(pts), "a", {0, 0, 0}, &center, 1.0);
  auto moved = pts;
  for (auto& p : moved) p += cv::Point2d(30, 10);
  moved[4] += cv::Point2d(60, -80);  // a wrong centroid
  const HandPlacement h = place_hand(e, identifier_of(moved));
  EXPECT_EQ(h.colors_used, 6);
  EXPECT_NEAR(h.center.x, 280, 1e-6);
  EXPECT_NEAR(h.center.y, 260, 1e-6);
}

TEST(SeedMatcher, IdentifierStringAndSelfKeysAsInAppendixA) {
  using namespace handsight::reference;
  std::vector<SeedColor> c = {{{10.7, 20.2}, 100}, {{30.1, 20.9}, 100}, {{0, 0}, 0}, {{5, 5}, 10}};
  const SeedAngleMap m = seed_identifier(c);
  // keys: {0},{0,1},{0,3},{1},{1,3},{3} -> 6 entries; -1000 wherever colour 3 (10 px) takes part.
  EXPECT_EQ(m.size(), 6u);
  EXPECT_DOUBLE_EQ(m.at({0, 1}), std::atan2(30 - 10, 20 - 20));
  EXPECT_DOUBLE_EQ(m.at({0, 3}), -1000.0);
  EXPECT_DOUBLE_EQ(m.at({3}), -1000.0);
  EXPECT_DOUBLE_EQ(m.at({0}), 0.0);
  EXPECT_EQ(seed_identifier_string(m).substr(0, 6), "0 0 0\n");
  // Appendix B divides by the map sizes including the self keys: identical maps -> 0,
  // one pair missing on one side -> pi^2 / size.
  EXPECT_DOUBLE_EQ(seed_distance(m, m), 0.0);
  SeedAngleMap less = m;
  less.erase({0, 1});
  EXPECT_NEAR(seed_distance(m, less), M_PI * M_PI / 6, 1e-12);
}

TEST(AreaLogSpread, IsTheVarianceOfTheLogAreaRatiosWrittenDirectly) {
  // Entry areas a, observed areas b over 5 colours, colour 3 absent from the query.
  const std::vector<cv::Point2d> pts = {{0, 0}, {100, 0}, {0, 100}, {100, 100}, {50, 160}};
  const std::vector<int64_t> a = {400, 250, 900, 120, 60}, b = {200, 250, 300, 0, 90};
  const auto e = PoseLibraryEntry::from_identifier(identifier_of(pts, a), "a", {0, 0, 0});
  ASSERT_EQ(e.areas.size(), 5u);
  EXPECT_DOUBLE_EQ(e.areas[2], 900.0);
  const auto q = identifier_of(pts, b);
  // Oracle: the definition, colour by colour.
  const double l[4] = {std::log(200.0 / 400), std::log(250.0 / 250), std::log(300.0 / 900), std::log(90.0 / 60)};
  const double mean = (l[0] + l[1] + l[2] + l[3]) / 4;
  double var = 0;
  for (double x : l) var += (x - mean) * (x - mean) / 4;
  EXPECT_NEAR(area_log_spread(e, q), var, 1e-12);
  const AreaLogStats stats = area_log_stats(e, q);
  EXPECT_EQ(stats.count, 4);
  EXPECT_NEAR(stats.mean, mean, 1e-12);
  EXPECT_NEAR(stats.spread, var, 1e-12);
  // Scale invariant: the same hand 2x further away shows a quarter of every area.
  std::vector<int64_t> quarter = b;
  for (auto& x : quarter) x *= 4;
  EXPECT_NEAR(area_log_spread(e, identifier_of(pts, quarter)), var, 1e-12);
  // The same proportions: 0. No areas recorded (an older library file): 0. One colour: 0.
  EXPECT_NEAR(area_log_spread(e, identifier_of(pts, {800, 500, 1800, 240, 120})), 0.0, 1e-12);
  PoseLibraryEntry old = e;
  old.areas.clear();
  EXPECT_EQ(area_log_spread(old, q), 0.0);
  EXPECT_EQ(area_log_spread(e, identifier_of(pts, {0, 0, 300, 0, 0})), 0.0);
}

namespace {
// A three-colour library file of one entry, open at its end (append keys, then " }\n").
const std::string kOneEntryFile =
    "%YAML:1.0\n---\nformat: handsight-glove-library\nversion: 1\ncolors: [a, b, c]\n"
    "entries:\n  - { pose: x, rotation: [0,0,0], center: [1,2], angles: [0.1, 0.2, 0.3],"
    " present: [1,1,1], centroids: [0,0,1,1,2,2]";
std::string write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path) << text;
  return path.string();
}
}  // namespace

TEST(PoseLibraryFile, AreasRoundTripAndOlderFilesLoadWithout) {
  std::mt19937 rng(9);
  PoseLibrary lib = library_of(4);
  lib.add(PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 4), {120, 0, 340, 75}), "p", {0, 0, 0}));
  const auto dir = temp_dir();
  const std::string path = (dir / "areas.yaml").string();
  lib.save(path);
  const PoseLibrary back = PoseLibrary::load(path);
  ASSERT_EQ(back.entries.size(), 1u);
  EXPECT_EQ(back.entries[0].areas, (std::vector<double>{120, 0, 340, 75}));
  const auto write = [&](const std::string& name, const std::string& text) { return write_text(dir / name, text); };
  EXPECT_TRUE(PoseLibrary::load(write("old.yaml", kOneEntryFile + " }\n")).entries[0].areas.empty());
  for (const auto& [name, areas, fragment] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"n.yaml", "[1, 2]", "one pixel count per colour"}, {"neg.yaml", "[1, -2, 3]", ">= 0"}}) {
    expect_load_error(write(name, kOneEntryFile + ", areas: " + areas + " }\n"), fragment);
  }
  PoseLibraryEntry bad = lib.entries[0];
  bad.areas.resize(2);
  EXPECT_THROW(lib.add(bad), InputError);
  fs::remove_all(dir);
}

namespace {
// Brute force: the distance with every pair of colour `drop` left out on both sides.
double distance_without_color(const PoseIdentifier& q, PoseLibraryEntry e, int drop) {
  const int n = q.num_colors;
  PoseIdentifier q2 = q;
  for (int j = 0; j < n; ++j) {
    if (j == drop) continue;
    const int p = PoseIdentifier::pair_index(std::min(j, drop), std::max(j, drop), n);
    e.angles[p] = NAN;
    q2.pair_mask &= ~(uint64_t{1} << p);
  }
  e.update_mask();
  q2.pairs_present = std::popcount(q2.pair_mask);
  return symmetric_distance(q2, e);
}
}  // namespace

TEST(PoseIndex, LargeKIsTheWholeSortedBruteForceList) {
  std::mt19937 rng(31);
  PoseLibrary lib = library_of(7);
  std::bernoulli_distribution drop(0.15);
  for (int k = 0; k < 700; ++k) {
    std::vector<int64_t> areas(7, 100);
    for (auto& a : areas)
      if (drop(rng)) a = 0;
    lib.add(PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, 7), areas), "p" + std::to_string(k % 9),
                                              {0, 0, 0}));
  }
  PoseIndex index;
  index.build(lib);
  const auto q = identifier_of(random_points(rng, 7), {100, 100, 0, 100, 100, 100, 100});
  std::vector<double> sorted;
  for (const auto& e : lib.entries) sorted.push_back(symmetric_distance(q, e));
  std::sort(sorted.begin(), sorted.end());
  std::vector<PoseMatch> top;
  for (int k : {65, 300, 700, 5000}) {
    index.match_k(q, k, top);
    ASSERT_EQ(static_cast<int>(top.size()), std::min(k, 700)) << k;
    std::vector<int> seen;
    for (size_t i = 0; i < top.size(); ++i) {
      EXPECT_NEAR(top[i].distance, sorted[i], 1e-4 * (1 + sorted[i])) << k << " " << i;
      EXPECT_NEAR(symmetric_distance(q, lib.entries[top[i].entry]), top[i].distance, 1e-4 * (1 + sorted[i]));
      if (i) {
        EXPECT_LE(top[i - 1].distance, top[i].distance);
      }
      seen.push_back(top[i].entry);
    }
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end()) << "an entry listed twice";
  }
  // Pose ids: equal exactly when the names are.
  for (int a = 0; a < 40; ++a)
    for (int b = 0; b < 40; ++b)
      EXPECT_EQ(index.pose_id(a) == index.pose_id(b), lib.entries[a].pose == lib.entries[b].pose) << a << " " << b;
}

TEST(PoseIndex, LeaveOneOutIsTheMinimumOverDroppedColoursWrittenDirectly) {
  std::mt19937 rng(41);
  const int n = 6;
  PoseLibrary lib = library_of(n);
  for (int k = 0; k < 400; ++k) {
    std::vector<int64_t> areas(n, 100);
    areas[k % n] = k % 4 == 0 ? 0 : 100;
    lib.add(PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, n), areas), "p" + std::to_string(k % 5),
                                              {0, 0, 0}));
  }
  PoseIndex index;
  index.build(lib);
  const double penalty = 0.05;
  for (int t = 0; t < 6; ++t) {
    // A library entry with one centroid moved far away (clutter), and random queries.
    std::vector<cv::Point2d> pts = t % 2 ? random_points(rng, n) : lib.entries[rng() % 400].centroids;
    std::vector<int64_t> areas(n, 100);
    if (t % 2 == 0) pts[t % n] += cv::Point2d(150, -90);
    if (t == 4) areas[1] = 0;
    const auto q = identifier_of(pts, areas);
    std::vector<double> oracle;
    for (const auto& e : lib.entries) {
      double d = symmetric_distance(q, e);
      for (int c = 0; c < n; ++c)
        if (q.color_present[c]) d = std::min(d, distance_without_color(q, e, c) + penalty);
      oracle.push_back(d);
    }
    std::vector<double> sorted = oracle;
    std::sort(sorted.begin(), sorted.end());
    std::vector<PoseMatch> top;
    for (int k : {1, 20, 400}) {
      index.match_k_leave_one_out(q, k, penalty, top);
      ASSERT_EQ(static_cast<int>(top.size()), k);
      for (int i = 0; i < k; ++i) {
        EXPECT_NEAR(top[i].distance, sorted[i], 1e-4 * (1 + sorted[i])) << t << " " << k << " " << i;
        EXPECT_NEAR(oracle[top[i].entry], top[i].distance, 1e-4 * (1 + sorted[i]));
      }
    }
    // A negative penalty is the plain distance.
    index.match_k_leave_one_out(q, 5, -1.0, top);
    std::vector<PoseMatch> plain;
    index.match_k(q, 5, plain);
    for (int i = 0; i < 5; ++i) EXPECT_EQ(top[i].entry, plain[i].entry);
  }
}

TEST(PoseIndex, LeaveOneOutHoldsWhenAnEntryLacksAPairBetweenTwoOfItsColours) {
  // A hand-edited file may drop one angle of two colours the entry shows; the one-pass query
  // assumes every pair of an entry's colours and must give way to the per-colour passes.
  std::mt19937 rng(43);
  const int n = 5;
  PoseLibrary lib = library_of(n);
  for (int k = 0; k < 300; ++k) {
    auto e =
        PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, n)), "p" + std::to_string(k % 4), {0, 0, 0});
    if (k % 3 == 0) {
      e.angles[static_cast<size_t>(k) % e.angles.size()] = NAN;
      e.update_mask();
    }
    lib.add(e);
  }
  PoseIndex index;
  index.build(lib);
  const double penalty = 0.05;
  for (int t = 0; t < 4; ++t) {
    const auto q = identifier_of(random_points(rng, n));
    std::vector<double> oracle;
    for (const auto& e : lib.entries) {
      double d = symmetric_distance(q, e);
      for (int c = 0; c < n; ++c) d = std::min(d, distance_without_color(q, e, c) + penalty);
      oracle.push_back(d);
    }
    std::vector<PoseMatch> top;
    index.match_k_leave_one_out(q, 300, penalty, top);
    ASSERT_EQ(top.size(), 300u);
    for (const auto& m : top) EXPECT_NEAR(m.distance, oracle[m.entry], 1e-4 * (1 + oracle[m.entry])) << t;
  }
}

TEST(PoseIndex, TheKBestAmongManyTiesAreTheLowestEntriesOfTheTiedDistance) {
  // 40 layouts, each 40 times: every distance is shared by 40 entries, so the 100th best falls
  // inside a tie; the k best must be the ties' lowest entry numbers, as a full sort by
  // (distance, entry) gives.
  std::mt19937 rng(47);
  const int n = 6;
  PoseLibrary lib = library_of(n);
  std::vector<PoseLibraryEntry> layouts;
  for (int k = 0; k < 40; ++k)
    layouts.push_back(
        PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, n)), "p" + std::to_string(k), {0, 0, 0}));
  for (int r = 0; r < 40; ++r)
    for (int k = 0; k < 40; ++k) lib.add(layouts[static_cast<size_t>((k * 7 + r) % 40)]);
  PoseIndex index;
  index.build(lib);
  for (int t = 0; t < 3; ++t) {
    const auto q = identifier_of(random_points(rng, n));
    std::vector<std::pair<double, int>> all;
    for (size_t i = 0; i < lib.entries.size(); ++i)
      all.push_back({symmetric_distance(q, lib.entries[i]), static_cast<int>(i)});
    std::sort(all.begin(), all.end());
    for (int k : {70, 100, 190}) {
      std::vector<PoseMatch> top;
      index.match_k(q, k, top);
      ASSERT_EQ(static_cast<int>(top.size()), k);
      for (int i = 0; i < k; ++i)
        EXPECT_EQ(top[i].entry, all[static_cast<size_t>(i)].second) << t << " " << k << " " << i;
    }
  }
}

TEST(PoseLibraryRegression, TheFileThatHungOpenCVsParserIsAClearError) {
  // fuzz/known-hangs/pose_library-timeout-2528da83.yaml spun inside cv::FileStorage for minutes.
  const std::string path =
      std::string(handsight_test_source_dir()) + "/fuzz/known-hangs/pose_library-timeout-2528da83.yaml";
  try {
    handsight::PoseLibrary::load(path);
    ADD_FAILURE() << "loaded";
  } catch (const handsight::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(LayoutResidual, TheBestDropIsTheMinimumOverEachColourLeftOut) {
  // layout_residual_best_drop against layout_residual(e, q, c) for every c, on random layouts
  // with colours missing on either side (fewer than 4 common: 1).
  std::mt19937 rng(53);
  std::bernoulli_distribution gone(0.2);
  const int n = 8;
  for (int t = 0; t < 300; ++t) {
    std::vector<int64_t> ea(n, 100), qa(n, 100);
    for (int c = 0; c < n; ++c) {
      if (gone(rng)) ea[c] = 0;
      if (gone(rng)) qa[c] = 0;
    }
    const auto e = PoseLibraryEntry::from_identifier(identifier_of(random_points(rng, n), ea), "p", {0, 0, 0});
    const auto q = identifier_of(random_points(rng, n), qa);
    double oracle = 1.0;
    int common = 0;
    for (int c = 0; c < n; ++c) common += e.color_present[c] && q.color_present[c];
    if (common > 3)
      for (int c = 0; c < n; ++c)
        if (e.color_present[c] && q.color_present[c]) oracle = std::min(oracle, layout_residual(e, q, c).residual);
    EXPECT_NEAR(layout_residual_best_drop(e, q), oracle, 1e-9) << t;
  }
}

namespace {
// The identifier of `pts` whose colour c has the covariance cov[c] (area 400 each).
PoseIdentifier shaped(const std::vector<cv::Point2d>& pts, const std::vector<cv::Vec3d>& cov) {
  std::vector<ColorObservation> obs(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) obs[i] = {pts[i], 400, cov[i]};
  PoseIdentifier id;
  compute_identifier(obs, 50, id);
  return id;
}
// A covariance of the ellipse with variances a (long axis) and b at angle phi (radians).
cv::Vec3d ellipse(double a, double b, double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  return {a * c * c + b * s * s, (a - b) * c * s, a * s * s + b * c * c};
}
}  // namespace

TEST(ShapeDistance, IsTheMeanSquaredEllipticityDifferenceWrittenDirectly) {
  // The entry: a disc, an ellipse along x, an ellipse at 30 degrees, a disc; the query: a disc
  // flattened to 0.82 of its width (a palm turned 35 degrees), the others as the entry.
  const std::vector<cv::Point2d> pts = {{0, 0}, {100, 0}, {0, 100}, {100, 100}};
  const std::vector<cv::Vec3d> e_cov = {ellipse(30, 30, 0), ellipse(40, 10, 0), ellipse(50, 20, CV_PI / 6),
                                        ellipse(25, 25, 0)};
  std::vector<cv::Vec3d> q_cov = e_cov;
  q_cov[0] = {30 * 0.82 * 0.82, 0, 30};
  const auto e = PoseLibraryEntry::from_identifier(shaped(pts, e_cov), "a", {0, 0, 0});
  ASSERT_EQ(e.covariances.size(), 4u);
  // Oracle: |eps| of the flattened disc is (1 - 0.82^2) / (1 + 0.82^2) along -x; the others 0.
  const double eps = (30 * 0.82 * 0.82 - 30) / (30 * 0.82 * 0.82 + 30);
  EXPECT_NEAR(shape_distance(e, shaped(pts, q_cov), 1, 0), eps * eps / 4, 1e-12);
  EXPECT_NEAR(shape_distance(e, shaped(pts, e_cov), 1, 0), 0.0, 1e-12);
  // Invariant to scale (the hand twice as near: every covariance x4) ...
  std::vector<cv::Vec3d> near = e_cov;
  for (auto& v : near) v *= 4;
  EXPECT_NEAR(shape_distance(e, shaped(pts, near), 1, 0), 0.0, 1e-12);
  // ... and to an in-plane turn by phi when the fit says so: every ellipse turned by phi.
  const double phi = 0.4;
  std::vector<cv::Vec3d> turned = {ellipse(30, 30, phi), ellipse(40, 10, phi), ellipse(50, 20, CV_PI / 6 + phi),
                                   ellipse(25, 25, phi)};
  EXPECT_NEAR(shape_distance(e, shaped(pts, turned), std::cos(phi), std::sin(phi)), 0.0, 1e-12);
  EXPECT_GT(shape_distance(e, shaped(pts, turned), 1, 0), 0.05);  // unturned, the ellipses differ
  // Unknown shapes (a zero covariance on either side, an older file without any) are left out.
  std::vector<cv::Vec3d> unknown = q_cov;
  unknown[0] = {0, 0, 0};
  EXPECT_NEAR(shape_distance(e, shaped(pts, unknown), 1, 0), 0.0, 1e-12);
  PoseLibraryEntry old = e;
  old.covariances.clear();
  EXPECT_EQ(shape_distance(old, shaped(pts, q_cov), 1, 0), 0.0);
}

TEST(PoseLibraryFile, CovariancesRoundTripAndBadOnesAreClearErrors) {
  const std::vector<cv::Point2d> pts = {{0, 0}, {100, 0}, {0, 100}};
  PoseLibrary lib = library_of(3);
  lib.add(PoseLibraryEntry::from_identifier(shaped(pts, {{30.25, -4.5, 12}, {8, 0, 8}, {0, 0, 0}}), "p", {0, 0, 0}));
  const auto dir = temp_dir();
  const std::string path = (dir / "cov.yaml").string();
  lib.save(path);
  const PoseLibrary back = PoseLibrary::load(path);
  ASSERT_EQ(back.entries.size(), 1u);
  EXPECT_EQ(back.entries[0].covariances, (std::vector<cv::Vec3d>{{30.25, -4.5, 12}, {8, 0, 8}, {0, 0, 0}}));
  const auto write = [&](const std::string& name, const std::string& text) { return write_text(dir / name, text); };
  EXPECT_TRUE(PoseLibrary::load(write("old.yaml", kOneEntryFile + " }\n")).entries[0].covariances.empty());
  for (const auto& [name, cov, fragment] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"n.yaml", "[1, 0, 1, 2, 0]", "xx, xy, yy per colour"},
           {"neg.yaml", "[1, 0, 1, -2, 0, 2, 1, 0, 1]", "xx >= 0 and yy >= 0 (colour 1)"}}) {
    expect_load_error(write(name, kOneEntryFile + ", covariances: " + cov + " }\n"), fragment);
  }
  PoseLibraryEntry bad = lib.entries[0];
  bad.covariances.resize(2);
  EXPECT_THROW(lib.add(bad), InputError);
  fs::remove_all(dir);
}
