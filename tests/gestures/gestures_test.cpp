// Seed 004 (gestures): LCFC, profiles, cross-correlation, the bit-mask grammar, depth text,
// the database file, segmentation — each against the seed's formula or worked example.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "handsight/apps/gestures/gestures.hpp"
#include "handsight/core/error.hpp"
#include "handsight/io/file_sources.hpp"
#include "handsight/io/sources.hpp"
#include "handsight/recognise/grammar.hpp"
#include "handsight/recognise/lcfc.hpp"
#include "handsight/recognise/profiles.hpp"
#include "handsight/recognise/xcorr.hpp"
#include "run_cli.hpp"
#include "source_dir.hpp"
#include "temp_dir.hpp"

namespace fs = std::filesystem;
using namespace handsight;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

// ----------------------------------------------------------------------------- LCFC

TEST(Lcfc, MembershipIsEquationTwoWithMTwo) {
  // One cluster: 1 - d1^2. Two: min(1 - d1^2, 1 / (1 + (d1/d2)^2)).
  EXPECT_NEAR(lcfc::membership(0.1, -1), 0.99, 1e-12);
  EXPECT_NEAR(lcfc::membership(0.1, 0.3), 0.9, 1e-12);
  EXPECT_NEAR(lcfc::membership(0.2, 0.2), 0.5, 1e-12);
  EXPECT_NEAR(lcfc::membership(0, 0.5), 1.0, 1e-12);
}

TEST(Lcfc, TwoSeparateGroupsGiveTwoClustersAtTheirMeans) {
  const std::vector<cv::Vec3d> xs = {
      {0.10, 0.10, 0.2}, {0.12, 0.10, 0.2}, {0.10, 0.13, 0.2}, {0.60, 0.60, 0.8}, {0.62, 0.61, 0.8}};
  const auto c = lcfc::cluster(xs, {0.4, 0.07, 2.0, 256});
  ASSERT_EQ(c.size(), 2u);
  // Eq. (1): the centre is the mean of the inputs assigned.
  EXPECT_NEAR(c[0].center[0], (0.10 + 0.12 + 0.10) / 3, 1e-12);
  EXPECT_NEAR(c[0].center[1], (0.10 + 0.10 + 0.13) / 3, 1e-12);
  EXPECT_NEAR(c[1].center[0], 0.61, 1e-12);
  EXPECT_NEAR(c[1].center[1], 0.605, 1e-12);
  EXPECT_EQ(c[0].count, 3);
  EXPECT_EQ(c[1].count, 2);
  EXPECT_GT(c[0].radius, 0);
}

TEST(Lcfc, FarInputStartsANewClusterAndMdThresholdSplitsTies) {
  // d1 > M_thr: a new cluster.
  EXPECT_EQ(lcfc::cluster({{0, 0, 0}, {0.2, 0, 0}}, {0.4, 0.07, 2, 256}).size(), 2u);
  EXPECT_EQ(lcfc::cluster({{0, 0, 0}, {0.05, 0, 0}}, {0.4, 0.07, 2, 256}).size(), 1u);
  // An input half-way between two clusters has Md = 0.5: below Md_thr = 0.6 it starts a third.
  const std::vector<cv::Vec3d> xs = {{0, 0, 0}, {0.1, 0, 0}, {0.05, 0, 0}};
  EXPECT_EQ(lcfc::cluster(xs, {0.6, 0.06, 2, 256}).size(), 3u);
  EXPECT_EQ(lcfc::cluster(xs, {0.4, 0.06, 2, 256}).size(), 2u);
}

TEST(Lcfc, DeterministicForAnOrder) {
  cv::RNG rng(3);
  std::vector<cv::Vec3d> xs;
  for (int i = 0; i < 500; ++i) xs.emplace_back(rng.uniform(0., 1.), rng.uniform(0., 1.), rng.uniform(0., 1.));
  const auto a = lcfc::cluster(xs), b = lcfc::cluster(xs);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].center, b[i].center);
}

// ----------------------------------------------------------------------------- profiles

TEST(Profiles, PhasesAreTheSeedsList) {
  const double want[] = {0, M_PI / 6, M_PI / 4, M_PI / 3, M_PI / 2, 2 * M_PI / 3, 3 * M_PI / 4, 5 * M_PI / 6};
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(profiles::phase(i), want[i], 1e-12) << i;
}

TEST(Profiles, SynthesisIsEquationFour) {
  // Fig. 8 (d): the pointing finger's format2.
  const std::vector<profiles::Feature> f = {{0.1, 0.7}, {0.09, 0.96}, {0.15, 0.1}, {0.13, 0.2},
                                            {0.1, 0.3}, {0.06, 0.4},  {0.03, 0.5}};
  std::vector<float> w;
  profiles::synthesize(f, {}, w);
  ASSERT_EQ(w.size(), 42u);  // t1 = 0.5, 42 samples
  const double ph[] = {0, M_PI / 6, M_PI / 4, M_PI / 3, M_PI / 2, 2 * M_PI / 3, 3 * M_PI / 4};
  for (int n = 0; n < 42; ++n) {
    double s = 0;
    for (int i = 0; i < 7; ++i) s += f[i].amplitude * std::sin(2 * M_PI * f[i].frequency * (n * 0.5) + ph[i]);
    EXPECT_NEAR(w[n], s, 1e-6) << n;
  }
}

// ----------------------------------------------------------------------------- cross-correlation

TEST(Xcorr, SelfCorrelationIsOneAndShiftsFollowTheFormula) {
  std::vector<float> x;
  profiles::synthesize({{0.1, 0.7}, {0.09, 0.96}, {0.15, 0.1}}, {}, x);
  EXPECT_NEAR(xcorr::ccoef(x.data(), x.data(), x.size()), 1.0, 1e-9);
  std::vector<float> shifted = x, scaled = x, neg = x, noisy = x;
  cv::RNG rng(5);
  for (size_t i = 0; i < x.size(); ++i) {
    shifted[i] += 0.3f, scaled[i] *= 2.5f, neg[i] = -neg[i];
    noisy[i] += static_cast<float>(rng.gaussian(0.05));
  }
  EXPECT_NEAR(xcorr::ccoef(x.data(), shifted.data(), x.size()), 1.0, 1e-6);  // eq. (6) removes the mean
  EXPECT_NEAR(xcorr::ccoef(x.data(), scaled.data(), x.size()), 1.0, 1e-6);
  EXPECT_NEAR(xcorr::ccoef(x.data(), neg.data(), x.size()), -1.0, 1e-6);
  // Noisy: eq. (6) written out here.
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += x[i], my += noisy[i];
  mx /= x.size(), my /= x.size();
  double num = 0, dx = 0, dy = 0;
  for (size_t i = 0; i < x.size(); ++i)
    num += (x[i] - mx) * (noisy[i] - my), dx += (x[i] - mx) * (x[i] - mx), dy += (noisy[i] - my) * (noisy[i] - my);
  EXPECT_NEAR(xcorr::ccoef(x.data(), noisy.data(), x.size()), num / std::sqrt(dx * dy), 1e-9);
  // The seed's grade of a profile against itself: CC = x^2 >= 0, so eq. (6) = 1.
  const auto g = xcorr::seed_grade(x.data(), x.data(), x.size());
  EXPECT_EQ(g.negatives, 0);
  EXPECT_NEAR(g.score, 1.0, 1e-9);
  // Against its negation every non-zero sample is negative: rejected.
  EXPECT_EQ(xcorr::seed_grade(x.data(), neg.data(), x.size()).score, 0.0);
}

TEST(Xcorr, DatabaseQueryAgreesWithTheDirectGrade) {
  GestureModel m;
  cv::RNG rng(9);
  std::vector<std::vector<profiles::Feature>> fs;
  for (int i = 0; i < 200; ++i) {
    std::vector<profiles::Feature> f;
    for (int k = 0; k < 6; ++k) f.push_back({rng.uniform(0.01, 0.2), rng.uniform(0.05, 1.0)});
    fs.push_back(f);
    m.add_profile("j", "g" + std::to_string(i % 3), f, 2.0);
  }
  std::vector<float> obs;
  profiles::synthesize(fs[17], {}, obs);
  double score = 0;
  const int best = m.query(obs, &score);
  double direct = 0;
  for (int i = 0; i < 200; ++i) {
    std::vector<float> w;
    profiles::synthesize(fs[i], {}, w);
    direct = std::max(direct, xcorr::seed_grade(w.data(), obs.data(), w.size()).score);
  }
  EXPECT_NEAR(score, direct, 1e-4);
  EXPECT_NEAR(score, 1.0, 1e-4);
  EXPECT_GE(best, 0);
}

// ----------------------------------------------------------------------------- grammar

TEST(Grammar, SeedWorkedExampleBitMasks) {
  using namespace grammar;
  const cv::Rect2d box(0, 0, 100, 100);
  // Fig. 10: HJL1 has bits 12 and 14 (top row, columns 0 and 2) = 20480; HJL2 = bit 2 = 4.
  const uint16_t hjl1 = location_bit({10, 10}, box) | location_bit({60, 10}, box);
  const uint16_t hjl2 = location_bit({60, 90}, box);
  EXPECT_EQ(hjl1, 20480);
  EXPECT_EQ(hjl2, 4);
  EXPECT_EQ(mask_below(1), 255);  // the seed's "mask above"
  EXPECT_EQ(row_mask(1), 3840);
  EXPECT_TRUE(seed_relation_above(hjl1, hjl2));
  EXPECT_TRUE(holds(Relation::Above, hjl1, hjl2));
  EXPECT_FALSE(holds(Relation::Below, hjl1, hjl2));
  EXPECT_FALSE(holds(Relation::Above, hjl2, hjl1));
  EXPECT_TRUE(holds(Relation::Below, hjl2, hjl1));
  EXPECT_TRUE(holds(Relation::AboveAndLeft, location_bit({10, 10}, box), hjl2));
  EXPECT_FALSE(holds(Relation::AboveAndRight, location_bit({10, 10}, box), hjl2));
  EXPECT_TRUE(holds(Relation::LeftOf, location_bit({10, 50}, box), location_bit({90, 50}, box)));
  EXPECT_FALSE(holds(Relation::Above, 0, hjl2));
}

TEST(Grammar, ParsesTheSeedsSentenceAndTheShippedFile) {
  const auto g = grammar::parse_grammar(R"(gestures:
  - nameG: OK
    min_fingers: 1
    HJs: "thumb, fist"
    beginning_relation: above
    beginning_HJs: "thumb, fist"
    ending_relation: above
    ending_HJs: "thumb, fist"
    runtime: 1000
  - name: grab
    beginning_pose: hi
    ending_pose: fist
    runtime: 1500
)",
                                        "t");
  ASSERT_EQ(g.gestures.size(), 2u);
  EXPECT_EQ(g.gestures[0].name, "OK");
  EXPECT_EQ(g.gestures[0].begin.joints, (std::vector<std::string>{"thumb", "fist"}));
  EXPECT_EQ(g.gestures[0].begin.relation, grammar::Relation::Above);
  EXPECT_FALSE(g.gestures[0].dynamic());
  EXPECT_TRUE(g.gestures[1].dynamic());
  EXPECT_EQ(g.gestures[1].line, 10);
  EXPECT_GT(
      grammar::load_grammar(std::string(handsight_test_source_dir()) + "/config/gestures/grammar.yaml").gestures.size(),
      5u);
}

TEST(Grammar, ErrorsNameTheLineAndTheKey) {
  auto err = [](const std::string& y) { return error_of([&] { grammar::parse_grammar(y, "g.yaml"); }); };
  std::string e = err("gestures:\n  - name: a\n    pose: hi\n    colour: red\n");
  EXPECT_NE(e.find("g.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  EXPECT_NE(e.find("'colour'"), std::string::npos) << e;
  e = err("gestures:\n  - name: a\n    HJs: thumb, fist\n    beginning_relation: over\n");
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  EXPECT_NE(e.find("beginning_relation"), std::string::npos) << e;
  EXPECT_NE(e.find("'over'"), std::string::npos) << e;
  e = err("gestures:\n  - pose: hi\n");
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  EXPECT_NE(e.find("'name'"), std::string::npos) << e;
  e = err("gestures:\n  - name: a\n    pose: hi\n    runtime: soon\n");
  EXPECT_NE(e.find("line 4"), std::string::npos) << e;
  EXPECT_NE(e.find("'runtime'"), std::string::npos) << e;
  e = err("gestures:\n  - name: a\n    HJs: thumb\n    beginning_relation: above\n");
  EXPECT_NE(e.find("two joints"), std::string::npos) << e;
  e = err("gestures: [\n  {name: a\n");
  EXPECT_NE(e.find("line"), std::string::npos) << e;
  EXPECT_NE(e.find("YAML"), std::string::npos) << e;
  EXPECT_NE(err("gestures:\n  - {name: a, pose: hi}\n  - {name: a, pose: fist}\n").find("twice"), std::string::npos);
  EXPECT_NE(err("poses: []\n").find("'poses'"), std::string::npos);
}

TEST(Grammar, RunnerReportsStaticRunsAndDynamicChanges) {
  auto g = grammar::parse_grammar(
      "gestures:\n  - {name: fist, pose: fist, runtime: 10000}\n  - {name: grab, beginning_pose: hi, ending_pose: "
      "fist, "
      "runtime: 500}\n",
      "t");
  grammar::GrammarRunner r(g);
  auto obs = [](const char* pose) {
    grammar::PoseObservation o;
    o.hand = true, o.pose = pose;
    return o;
  };
  std::vector<grammar::GestureHit> hits;
  const char* seq[] = {"hi", "hi", "fist", "fist", "fist", "hi"};
  for (int i = 0; i < 6; ++i)
    for (auto& h : r.update(obs(seq[i]), i, i * 0.1)) hits.push_back(h);
  ASSERT_EQ(hits.size(), 2u);
  EXPECT_EQ(hits[0].name, "grab");
  EXPECT_TRUE(hits[0].dynamic);
  EXPECT_EQ(hits[0].begin_frame, 1);
  EXPECT_EQ(hits[0].end_frame, 2);
  EXPECT_EQ(hits[1].name, "fist");
  EXPECT_EQ(hits[1].begin_frame, 2);
  EXPECT_EQ(hits[1].end_frame, 4);
  EXPECT_NEAR(hits[1].end_t, 0.4, 1e-12);
  // Too slow for runtime: no grab.
  grammar::GrammarRunner slow(g);
  int grabs = 0;
  for (int i = 0; i < 3; ++i)
    for (auto& h : slow.update(obs(i == 0 ? "hi" : i == 1 ? "none" : "fist"), i, i * 0.4)) grabs += h.name == "grab";
  EXPECT_EQ(grabs, 0);
}

// ----------------------------------------------------------------------------- depth text

TEST(DepthText, ParsesRowsAndRejectsBadInput) {
  const cv::Mat d = parse_depth_text("800,801,0\r\n 802 , 803,65535\n\n", "t.txt");
  ASSERT_EQ(d.rows, 2);
  ASSERT_EQ(d.cols, 3);
  EXPECT_EQ(d.type(), CV_16UC1);
  EXPECT_EQ(d.at<uint16_t>(0, 1), 801);
  EXPECT_EQ(d.at<uint16_t>(1, 2), 65535);
  EXPECT_EQ(parse_depth_text("1,2,\n3,4,\n", "t").cols, 2);  // trailing commas
  std::string e = error_of([] { parse_depth_text("1,2,3\n4,5\n", "t.txt"); });
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  e = error_of([] { parse_depth_text("1,x,3\n", "t.txt"); });
  EXPECT_NE(e.find("line 1 value 2"), std::string::npos) << e;
  EXPECT_NE(error_of([] { parse_depth_text("1,-4\n", "t"); }), "");
  EXPECT_NE(error_of([] { parse_depth_text("70000\n", "t"); }), "");
  EXPECT_NE(error_of([] { parse_depth_text("\n\n", "t"); }).find("no depth"), std::string::npos);
}

TEST(DepthText, SourceReadsTextFolders) {
  const fs::path dir = handsight::testing::temp_dir("gestures") / "text_depth";
  fs::create_directories(dir);
  std::ofstream(dir / "a_depth.txt") << "900,900,900,900\n900,700,700,900\n900,900,900,900\n";
  auto src = open_source("depth:" + dir.string() + "?format=text");
  Frame f;
  ASSERT_TRUE(src->read(f));
  EXPECT_EQ(f.kind, FrameKind::Depth);
  EXPECT_EQ(f.depth.size(), cv::Size(4, 3));
  EXPECT_EQ(f.depth.at<uint16_t>(1, 1), 700);
  EXPECT_FALSE(src->read(f));
  std::ofstream(dir / "b_depth.txt") << "1,2\n3\n";
  auto bad = open_source("depth:" + dir.string() + "?format=text");
  ASSERT_TRUE(bad->read(f));
  // A ragged file after the first is skipped with a warning naming it and the line (issue 17).
  EXPECT_FALSE(bad->read(f));
  const auto w = bad->take_warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].kind, "depth_frame_corrupt");
  EXPECT_NE(w[0].message.find("b_depth.txt' line 2"), std::string::npos) << w[0].message;
  fs::remove(dir / "a_depth.txt");  // ragged and first: the wrong folder, an error
  auto worst = open_source("depth:" + dir.string() + "?format=text");
  EXPECT_THROW(worst->read(f), SourceError);
  EXPECT_THROW(open_source("depth:" + dir.string() + "?format=csv"), InputError);
}

// ----------------------------------------------------------------------------- database

TEST(GestureDb, RoundTripAndBadOrTruncatedFiles) {
  GestureModel m;
  m.add_profile("thumb", "ok", {{0.1, 0.7}, {0.09, 0.96}});
  m.add_profile("thumb", "ok", {{0.1, 0.7}, {0.09, 0.96}});  // a duplicate: removed
  m.add_profile("index", "pointing", {{0.2, 0.3}, {0.05, 0.5}, {0.1, 0.9}});
  m.add_shape("ok", std::vector<float>(10, 0.5f));
  m.add_shape("pointing", std::vector<float>(10, 0.1f));
  EXPECT_EQ(m.profiles(), 2u);
  const fs::path dir = handsight::testing::temp_dir("gestures");
  const std::string path = (dir / "m.db").string();
  m.save(path, "test");
  const GestureModel r = GestureModel::load(path);
  EXPECT_EQ(r.profiles(), 2u);
  EXPECT_EQ(r.shapes(), 2u);
  EXPECT_EQ(r.label(r.profile(1).joint), "index");
  double s = 0;
  EXPECT_EQ(r.classify_shape(std::vector<float>(10, 0.45f), 1, &s), "ok");
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // Every truncation is an error naming the file, never a crash.
  for (size_t n = 0; n < bytes.size(); n += 7) {
    const std::string e = error_of([&] { GestureModel::parse(bytes.substr(0, n), "cut.db"); });
    EXPECT_NE(e.find("cut.db"), std::string::npos) << n;
  }
  EXPECT_NE(error_of([&] { GestureModel::parse(bytes.substr(0, bytes.size() - 2), "x"); }).find("truncated"),
            std::string::npos);
  EXPECT_NE(error_of([] { GestureModel::parse("hello world, not a db", "x"); }).find("not a gestures database"),
            std::string::npos);
  EXPECT_NE(error_of([&] { GestureModel::parse(bytes + "zz", "x"); }).find("trailing"), std::string::npos);
  std::string bad = bytes;
  bad[8] = 9;  // version
  EXPECT_NE(error_of([&] { GestureModel::parse(bad, "x"); }).find("version"), std::string::npos);
  cv::RNG rng(1);
  for (int i = 0; i < 200; ++i) {  // random corruption: an error or a model, never a crash
    std::string c = bytes;
    c[static_cast<size_t>(rng.uniform(12, static_cast<int>(c.size())))] = static_cast<char>(rng.uniform(0, 256));
    try {
      GestureModel::parse(c, "x");
    } catch (const InputError&) {
    }
  }
  EXPECT_NE(error_of([&] { GestureModel::load((dir / "missing.db").string()); }), "");
}

// ----------------------------------------------------------------------------- segmentation

TEST(Segment, SkinTableAgreesWithTheSeedsRule) {
  HandSegmenter s;
  int agree = 0, n = 0;
  for (int b = 4; b < 256; b += 8)
    for (int g = 2; g < 256; g += 4)
      for (int r = 4; r < 256; r += 8) {
        const cv::Vec3b p(static_cast<uchar>(b), static_cast<uchar>(g), static_cast<uchar>(r));
        agree += s.skin(p) == HandSegmenter::skin_direct(p, SkinHsv{});
        ++n;
      }
  EXPECT_EQ(agree, n);                                                  // at the cell centres the table is the rule
  EXPECT_TRUE(HandSegmenter::skin_direct({120, 150, 210}, SkinHsv{}));  // a light skin tone
  EXPECT_FALSE(HandSegmenter::skin_direct({200, 120, 40}, SkinHsv{}));  // blue
}

TEST(Segment, NearestBandFindsTheHandAndColourAlone) {
  cv::Mat depth(240, 320, CV_16UC1, cv::Scalar(1500));
  cv::rectangle(depth, cv::Rect(100, 60, 40, 70), cv::Scalar(800), cv::FILLED);
  cv::rectangle(depth, cv::Rect(110, 130, 20, 60), cv::Scalar(950), cv::FILLED);  // the forearm, farther
  depth.at<uint16_t>(5, 5) = 300;                                                 // one near noise reading
  HandSegmenter s;
  HandSegment h;
  s.segment(depth, cv::Mat(), h);
  ASSERT_TRUE(h.found);
  EXPECT_EQ(h.d_min, 800);
  EXPECT_EQ(h.box, cv::Rect(100, 60, 40, 70));
  EXPECT_NEAR(h.cog_d.x, 119.5, 1e-9);
  cv::Mat color(240, 320, CV_8UC3, cv::Scalar(200, 120, 40));
  cv::circle(color, {200, 120}, 30, cv::Scalar(120, 150, 210), cv::FILLED);
  s.segment(cv::Mat(), color, h);
  ASSERT_TRUE(h.found);
  EXPECT_TRUE(h.from_color);
  EXPECT_NEAR(h.cog_rgb.x, 200, 1.0);
  s.segment(cv::Mat(), cv::Mat(), h);
  EXPECT_FALSE(h.found);
}

TEST(Recogniser, JointsAndProfilesOnARenderedFrame) {
  auto src = open_source("sim:depth?frames=1&gesture=5");
  Frame f;
  ASSERT_TRUE(src->read(f));
  GestureRecogniser rec;
  const GestureFrame& g = rec.process(f.depth, f.color, nullptr);
  ASSERT_TRUE(g.segment.found);
  EXPECT_GT(g.clusters.size(), 5u);
  ASSERT_FALSE(g.joints.empty());
  for (const auto& j : g.joints) {
    EXPECT_GE(j.features.size(), 5u);  // more than four clusters in the 19x9 mask
    ASSERT_EQ(j.wave.size(), 42u);
    EXPECT_NEAR(j.wave[3], profiles::sample(j.features, 1.5), 1e-5);
    EXPECT_NE(j.location, 0);
  }
  EXPECT_FALSE(g.shape.empty());
  EXPECT_THROW(rec.process(cv::Mat(10, 10, CV_8UC1), cv::Mat(), nullptr), InputError);
}

// ----------------------------------------------------------------------------- CLI

TEST(GesturesCli, TrainEvalAndBadDatabase) {
  const fs::path dir = handsight::testing::temp_dir("gestures") / "ds";
  // Two "gestures": a skin disc and a skin bar on a blue background, three images each.
  for (int label = 0; label < 2; ++label) {
    fs::create_directories(dir / std::to_string(label));
    for (int i = 0; i < 3; ++i) {
      cv::Mat img(100, 100, CV_8UC3, cv::Scalar(200, 120, 40));
      if (label == 0)
        cv::circle(img, {50 + i, 50}, 25, cv::Scalar(120, 150, 210), cv::FILLED);
      else
        cv::rectangle(img, cv::Rect(40 + i, 10, 18, 80), cv::Scalar(120, 150, 210), cv::FILLED);
      cv::imwrite((dir / std::to_string(label) / ("img" + std::to_string(i) + ".png")).string(), img);
    }
  }
  const std::string db = (dir.parent_path() / "ds.db").string();
  auto r = handsight::testing::run_cli("gestures train --dataset " + dir.string() + " --out " + db + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string js = (dir.parent_path() / "ds.json").string();
  r = handsight::testing::run_cli("eval gestures --dataset " + dir.string() + " --model " + db + " -q --json " + js);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"accuracy\": 1.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"hand_found_rate\": 1.0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"images\": 6"), std::string::npos) << r.out;
  std::ofstream(dir.parent_path() / "bad.db") << "garbage";
  r = handsight::testing::run_cli("eval gestures --dataset " + dir.string() + " --model " +
                                  (dir.parent_path() / "bad.db").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("not a gestures database"), std::string::npos) << r.out;
  r = handsight::testing::run_cli("run gestures --source 'sim:depth?frames=2' --set grammar=" +
                                  (dir.parent_path() / "bad.db").string());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.out.find("grammar"), std::string::npos) << r.out;
}

TEST(GesturesCli, EvalRefusesAMisspeltOptionKey) {
  const auto r = handsight::testing::run_cli("eval gestures -q --frames 2 --set no_such_key=1");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("unknown option 'no_such_key'"), std::string::npos) << r.out;
}
