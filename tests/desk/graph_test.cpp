// The desk's graph drawing (seed 003 §5): Eades' (1984) spring embedder against its formulas
// written out here, its equilibrium, the graph file's errors, and grab / drag / release.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "handsight/apps/desk/graph.hpp"
#include "handsight/core/error.hpp"

using namespace handsight;
using namespace handsight::graph;
namespace fs = std::filesystem;

namespace {

Graph make(std::vector<cv::Point2d> pos, std::vector<std::pair<int, int>> edges) {
  Graph g;
  for (size_t i = 0; i < pos.size(); ++i) g.ids.push_back(std::string(1, static_cast<char>('a' + i)));
  g.pos = std::move(pos);
  g.edges = std::move(edges);
  g.finalize("test");
  return g;
}

std::string error_of(const std::string& text) {
  try {
    graph_from_json(nlohmann::json::parse(text), {1024, 768}, {}, "graph 'g.json'");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SpringEmbedder, ForcesAreEadesFormulas) {
  // a-b adjacent, c adjacent to nobody: a-b attract by c1 log(d/c2), c repels both by c3/d².
  SpringOptions o;
  o.c1 = 2, o.c2 = 1, o.c3 = 1, o.unit_px = 100;
  const Graph g = make({{100, 100}, {400, 100}, {100, 500}}, {{0, 1}});
  std::vector<cv::Point2d> f;
  spring_forces(g, o, f);
  ASSERT_EQ(f.size(), 3u);
  const double d_ab = 3.0, d_ac = 4.0, d_bc = 5.0;  // units (px / 100)
  const double attract = 2 * std::log(d_ab / 1.0);
  // a: pulled towards b (+x), pushed away from c (-y).
  EXPECT_NEAR(f[0].x, attract, 1e-12);
  EXPECT_NEAR(f[0].y, -1.0 / (d_ac * d_ac), 1e-12);
  // b: pulled towards a (-x), pushed away from c along (b - c) / |b - c| = (3, -4) / 5.
  EXPECT_NEAR(f[1].x, -attract + 3.0 / 5 / (d_bc * d_bc), 1e-12);
  EXPECT_NEAR(f[1].y, -4.0 / 5 / (d_bc * d_bc), 1e-12);
  // c: pushed away from a (+y) and from b along (c - b) / |c - b| = (-3, 4) / 5.
  EXPECT_NEAR(f[2].x, -3.0 / 5 / (d_bc * d_bc), 1e-12);
  EXPECT_NEAR(f[2].y, 1.0 / (d_ac * d_ac) + 4.0 / 5 / (d_bc * d_bc), 1e-12);
  // Closer than the natural length, adjacent nodes push apart (log < 0).
  const Graph close = make({{0, 0}, {50, 0}}, {{0, 1}});
  spring_forces(close, o, f);
  EXPECT_NEAR(f[0].x, 2 * std::log(0.5), 1e-12);
  EXPECT_NEAR(f[1].x, -2 * std::log(0.5), 1e-12);
}

TEST(SpringEmbedder, StepMovesByC4TimesForceAndRespectsPins) {
  SpringOptions o;
  o.unit_px = 100;
  o.max_move_px = 1e9;
  Graph g = make({{100, 100}, {400, 100}}, {{0, 1}});
  std::vector<cv::Point2d> scratch;
  const double f = 2 * std::log(3.0);
  const double moved = spring_step(g, o, {0, 1}, {0, 0, 1024, 768}, scratch);  // b pinned
  EXPECT_NEAR(g.pos[0].x, 100 + 0.1 * f * 100, 1e-9);
  EXPECT_NEAR(g.pos[1].x, 400, 1e-12);
  EXPECT_NEAR(moved, 0.1 * f * 100, 1e-9);
}

TEST(SpringEmbedder, AnEdgeSettlesAtTheNaturalLengthAndAPathStraightens) {
  SpringOptions o;
  o.unit_px = 120;
  Graph g = make({{300, 300}, {700, 420}}, {{0, 1}});
  std::vector<cv::Point2d> scratch;
  for (int i = 0; i < 300; ++i) spring_step(g, o, {}, {0, 0, 1024, 768}, scratch);
  EXPECT_NEAR(cv::norm(g.pos[0] - g.pos[1]), 120, 0.5);
  // a-b-c: the ends repel, the springs pull: a straight line (angle at b near 180 degrees).
  Graph p = make({{400, 400}, {500, 400}, {500, 500}}, {{0, 1}, {1, 2}});
  for (int i = 0; i < 2000; ++i) spring_step(p, o, {}, {0, 0, 1024, 768}, scratch);
  const cv::Point2d u = p.pos[0] - p.pos[1], v = p.pos[2] - p.pos[1];
  EXPECT_LT(u.dot(v) / (cv::norm(u) * cv::norm(v)), -0.95);
}

TEST(GraphSession, GrabDragReleaseAndSettle) {
  SpringOptions o;
  o.unit_px = 100;
  GraphSession s(make({{300, 300}, {400, 300}, {350, 390}}, {{0, 1}, {1, 2}, {2, 0}}), {1024, 768}, o, 30, 1);
  EXPECT_EQ(s.touch_down(7, {600, 600}), -1);  // nowhere near a node
  EXPECT_EQ(s.touch_down(7, {305, 298}), 0);
  EXPECT_EQ(s.held_by(7), 0);
  EXPECT_EQ(s.touch_down(8, {302, 300}), -1);  // a second touch cannot take a held node
  // Within the slop (20 px from where the touch went down) the node stays; past it, the node
  // follows the finger and keeps its offset to it (-5, +2 px here).
  for (int i = 1; i <= 20; ++i) {
    s.touch_move(7, {305 + 10.0 * i, 298});
    s.relax();
    const cv::Point2d expected = i * 10.0 <= 20 ? cv::Point2d(300, 300) : cv::Point2d(300 + 10.0 * i, 300);
    EXPECT_EQ(s.graph().pos[0], expected) << "a held node follows the finger only, past the slop; step " << i;
  }
  s.touch_up(7, {505, 298});
  EXPECT_EQ(s.graph().pos[0], cv::Point2d(500, 300));
  EXPECT_FALSE(s.held(0));
  EXPECT_EQ(s.drags(), 1);
  EXPECT_EQ(s.grabbed(), std::vector<std::string>{s.graph().ids[0]});
  for (int i = 0; i < 400; ++i) s.relax();
  // A triangle of springs settles with every side at the natural length.
  const auto& q = s.graph().pos;
  EXPECT_NEAR(cv::norm(q[0] - q[1]), 100, 1.0);
  EXPECT_NEAR(cv::norm(q[1] - q[2]), 100, 1.0);
  EXPECT_NEAR(cv::norm(q[2] - q[0]), 100, 1.0);
}

TEST(GraphSession, ATapHoldsTheNodeAndLeavesItWhereItWas) {
  // A fingertip resting on the glass wanders while the filter settles: a touch that never
  // leaves the slop does not move the node it holds, and once it has left it, coming back
  // near the press point does not freeze the drag again.
  GraphSession s(make({{300, 300}, {400, 300}}, {{0, 1}}), {1024, 768}, SpringOptions{}, 40, 1, 20);
  ASSERT_EQ(s.touch_down(1, {310, 305}), 0);
  for (const cv::Point2d p : {cv::Point2d(312, 310), {318, 318}, {322, 316}}) {
    s.touch_move(1, p);
    EXPECT_EQ(s.graph().pos[0], cv::Point2d(300, 300));
  }
  s.touch_up(1, {321, 317});  // 19.4 px from the press
  EXPECT_EQ(s.graph().pos[0], cv::Point2d(300, 300));
  ASSERT_EQ(s.touch_down(2, {300, 300}), 0);
  s.touch_move(2, {340, 300});
  EXPECT_EQ(s.graph().pos[0], cv::Point2d(340, 300));
  s.touch_move(2, {305, 300});
  EXPECT_EQ(s.graph().pos[0], cv::Point2d(305, 300)) << "a drag under way follows inside the slop too";
  s.touch_up(2, {305, 300});
}

TEST(GraphFile, NamesNodesEdgesAndTheirErrors) {
  const Graph g = graph_from_json(nlohmann::json::parse(R"({"nodes":["a","b","c"],"edges":[["a","b"],["b","c"]]})"),
                                  {1024, 768}, {}, "g");
  ASSERT_EQ(g.size(), 3u);
  for (const auto& p : g.pos) EXPECT_TRUE(cv::Rect2d(0, 0, 1024, 768).contains(p));
  const Graph placed = graph_from_json(
      nlohmann::json::parse(R"({"nodes":[{"id":"a","x":10,"y":20},{"id":"b","x":30,"y":40}],"edges":[]})"), {1024, 768},
      {}, "g");
  EXPECT_EQ(placed.pos[1], cv::Point2d(30, 40));  // given positions are kept
  EXPECT_NE(error_of(R"([1,2])").find("graph 'g.json': expected an object"), std::string::npos);
  EXPECT_NE(error_of(R"({"nodes":[]})").find("no nodes"), std::string::npos);
  EXPECT_NE(error_of(R"({"nodes":["a","a"]})").find("'a' is given twice"), std::string::npos);
  EXPECT_NE(error_of(R"({"nodes":["a"],"edges":[["a","z"]]})").find("unknown node"), std::string::npos);
  EXPECT_NE(error_of(R"({"nodes":["a"],"edges":[["a","a"]]})").find("loop"), std::string::npos);
  EXPECT_NE(error_of(R"({"nodes":["a","b"],"edges":[["a","b"],["b","a"]]})").find("twice"), std::string::npos);
  EXPECT_NE(error_of(R"({"nodes":[{"id":"a","x":1}]})").find("both \"x\" and \"y\""), std::string::npos);
  const fs::path bad = fs::temp_directory_path() / ("handsight_graph_" + std::to_string(::getpid()) + ".json");
  std::ofstream(bad) << "{nodes";
  try {
    load_graph(bad.string(), {1024, 768}, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not JSON"), std::string::npos) << e.what();
  }
  fs::remove(bad);
  EXPECT_THROW(load_graph("/nonexistent/graph.json", {1024, 768}, {}), InputError);
}
