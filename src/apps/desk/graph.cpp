// Interactive graph drawing on the desk (seed 003 §5): Eades' (1984) spring embedder and the
// grab / drag / release interaction (see include/handsight/apps/desk/graph.hpp).
#include "handsight/apps/desk/graph.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace handsight::graph {

void Graph::finalize(const std::string& what) {
  const int n = static_cast<int>(ids.size());
  if (pos.size() != ids.size()) throw InputError(what + ": every node needs a position");
  adjacent.assign(ids.size(), std::vector<uint8_t>(ids.size(), 0));
  for (const auto& [u, v] : edges) {
    if (u < 0 || v < 0 || u >= n || v >= n) throw InputError(what + ": an edge names a node that does not exist");
    if (u == v) throw InputError(fmt::format("{}: edge {}-{} is a loop", what, ids[u], ids[u]));
    if (adjacent[u][v]) throw InputError(fmt::format("{}: edge {}-{} is given twice", what, ids[u], ids[v]));
    adjacent[u][v] = adjacent[v][u] = 1;
  }
}

void spring_forces(const Graph& g, const SpringOptions& o, std::vector<cv::Point2d>& force) {
  const size_t n = g.size();
  force.assign(n, {0, 0});
  for (size_t u = 0; u < n; ++u)
    for (size_t v = u + 1; v < n; ++v) {
      cv::Point2d d = (g.pos[v] - g.pos[u]) * (1.0 / o.unit_px);  // u -> v, in units
      double len = std::hypot(d.x, d.y);
      if (len < 1e-6) {  // coincident: push apart along a fixed, index-dependent direction
        const double a = 2.399963 * static_cast<double>(u * n + v);
        d = {std::cos(a) * 1e-6, std::sin(a) * 1e-6};
        len = 1e-6;
      }
      const cv::Point2d dir = d * (1.0 / len);
      // Positive f pulls u towards v (attraction); negative pushes it away.
      const double f = g.adjacent[u][v] ? o.c1 * std::log(len / o.c2) : -o.c3 / (len * len);
      force[u] += dir * f;
      force[v] -= dir * f;
    }
}

double spring_step(Graph& g, const SpringOptions& o, const std::vector<uint8_t>& pinned, const cv::Rect2d& bounds,
                   std::vector<cv::Point2d>& scratch) {
  spring_forces(g, o, scratch);
  double largest = 0;
  for (size_t i = 0; i < g.size(); ++i) {
    if (i < pinned.size() && pinned[i]) continue;
    cv::Point2d m = scratch[i] * (o.c4 * o.unit_px);
    const double len = std::hypot(m.x, m.y);
    if (len > o.max_move_px) m *= o.max_move_px / len;
    const cv::Point2d before = g.pos[i];
    g.pos[i] += m;
    g.pos[i].x = std::clamp(g.pos[i].x, bounds.x, bounds.x + bounds.width);
    g.pos[i].y = std::clamp(g.pos[i].y, bounds.y, bounds.y + bounds.height);
    largest = std::max(largest, cv::norm(g.pos[i] - before));
  }
  return largest;
}

namespace {
cv::Rect2d inner_bounds(cv::Size screen) {
  const double m = 0.05 * std::min(screen.width, screen.height);
  return {m, m, screen.width - 2 * m, screen.height - 2 * m};
}
}  // namespace

Graph graph_from_json(const nlohmann::json& j, cv::Size screen, const SpringOptions& o, const std::string& what) {
  if (!j.is_object() || !j.contains("nodes") || !j["nodes"].is_array())
    throw InputError(what + ": expected an object with a \"nodes\" array (and an \"edges\" array)");
  if (j.contains("edges") && !j["edges"].is_array()) throw InputError(what + ": \"edges\" must be an array");
  Graph g;
  std::map<std::string, int> index;
  std::vector<bool> placed;
  for (const auto& n : j["nodes"]) {
    std::string id;
    bool has_xy = false;
    cv::Point2d p(0, 0);
    if (n.is_string()) {
      id = n.get<std::string>();
    } else if (n.is_object() && n.contains("id") && (n["id"].is_string() || n["id"].is_number_integer())) {
      id = n["id"].is_string() ? n["id"].get<std::string>() : std::to_string(n["id"].get<long long>());
      if (n.contains("x") || n.contains("y")) {
        if (!n.contains("x") || !n.contains("y") || !n["x"].is_number() || !n["y"].is_number())
          throw InputError(fmt::format("{}: node '{}' needs both \"x\" and \"y\" as numbers", what, id));
        p = {n["x"].get<double>(), n["y"].get<double>()};
        has_xy = true;
      }
    } else {
      throw InputError(what + ": a node must be a name or an object with \"id\" (and \"x\", \"y\")");
    }
    if (id.empty()) throw InputError(what + ": a node has an empty id");
    if (index.count(id)) throw InputError(fmt::format("{}: node '{}' is given twice", what, id));
    index[id] = static_cast<int>(g.ids.size());
    g.ids.push_back(id);
    g.pos.push_back(p);
    placed.push_back(has_xy);
  }
  if (g.ids.empty()) throw InputError(what + ": the graph has no nodes");
  for (const auto& e : j.value("edges", nlohmann::json::array())) {
    if (!e.is_array() || e.size() != 2) throw InputError(what + ": an edge must be a pair [\"a\", \"b\"]");
    int uv[2];
    for (int k = 0; k < 2; ++k) {
      const auto& x = e[static_cast<size_t>(k)];
      const std::string id = x.is_string()           ? x.get<std::string>()
                             : x.is_number_integer() ? std::to_string(x.get<long long>())
                                                     : "";
      const auto it = index.find(id);
      if (it == index.end()) throw InputError(fmt::format("{}: edge {} names an unknown node", what, e.dump()));
      uv[k] = it->second;
    }
    g.edges.emplace_back(uv[0], uv[1]);
  }
  // Unplaced nodes: evenly on a circle around the screen centre.
  const cv::Point2d c(screen.width / 2.0, screen.height / 2.0);
  const double r = 0.3 * std::min(screen.width, screen.height);
  const size_t n = g.size();
  bool any_placed = false;
  for (size_t i = 0; i < n; ++i) {
    any_placed = any_placed || placed[i];
    if (!placed[i]) {
      const double a = 2 * CV_PI * static_cast<double>(i) / static_cast<double>(n);
      g.pos[i] = c + cv::Point2d(std::cos(a), std::sin(a)) * r;
    }
  }
  g.finalize(what);
  if (!any_placed) {  // Eades' initial layout: M steps from the circle
    std::vector<cv::Point2d> scratch;
    const std::vector<uint8_t> none(n, 0);
    for (int s = 0; s < o.initial_steps; ++s) spring_step(g, o, none, inner_bounds(screen), scratch);
  }
  return g;
}

Graph load_graph(const std::string& path, cv::Size screen, const SpringOptions& o) {
  const std::string what = "graph '" + path + "'";
  const std::string text = read_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": not JSON (" + e.what() + ")");
  }
  return graph_from_json(j, screen, o, what);
}

nlohmann::json layout_json(const Graph& g, cv::Size screen, const nlohmann::json& extra) {
  nlohmann::json nodes = nlohmann::json::array(), edges = nlohmann::json::array();
  for (size_t i = 0; i < g.size(); ++i) nodes.push_back({{"id", g.ids[i]}, {"x", g.pos[i].x}, {"y", g.pos[i].y}});
  for (const auto& [u, v] : g.edges) edges.push_back({g.ids[u], g.ids[v]});
  nlohmann::json j = {{"screen_size", {screen.width, screen.height}}, {"nodes", nodes}, {"edges", edges}};
  for (const auto& [k, v] : extra.items()) j[k] = v;
  return j;
}

// ----------------------------------------------------------------------------- session

GraphSession::GraphSession(Graph g, cv::Size screen, SpringOptions o, double grab_radius_px, int steps_per_frame,
                           double drag_slop_px)
    : g_(std::move(g)),
      screen_(screen),
      opt_(o),
      grab_radius_(grab_radius_px),
      steps_(steps_per_frame),
      pinned_(g_.size(), 0),
      drag_slop_px_(drag_slop_px) {}

int GraphSession::hold_index(int touch) const {
  for (size_t i = 0; i < holds_.size(); ++i)
    if (holds_[i].touch == touch) return static_cast<int>(i);
  return -1;
}

int GraphSession::held_by(int touch) const {
  const int i = hold_index(touch);
  return i < 0 ? -1 : holds_[static_cast<size_t>(i)].node;
}

int GraphSession::touch_down(int touch, const cv::Point2d& s) {
  if (const int n = held_by(touch); n >= 0) return n;
  int best = -1;
  double best_d = grab_radius_;
  for (size_t i = 0; i < g_.size(); ++i) {
    const double d = cv::norm(g_.pos[i] - s);
    if (!pinned_[i] && d <= best_d) best_d = d, best = static_cast<int>(i);
  }
  if (best < 0) return -1;
  pinned_[static_cast<size_t>(best)] = 1;
  holds_.push_back({touch, best, s, g_.pos[static_cast<size_t>(best)], false});
  ++drags_;
  grabbed_.push_back(g_.ids[static_cast<size_t>(best)]);
  return best;
}

void GraphSession::touch_move(int touch, const cv::Point2d& s) {
  const int i = hold_index(touch);
  if (i < 0) return;
  Hold& h = holds_[static_cast<size_t>(i)];
  if (!h.dragging && cv::norm(s - h.pressed) <= drag_slop_px_) return;
  h.dragging = true;
  const cv::Point2d p = h.node_start + (s - h.pressed);
  g_.pos[static_cast<size_t>(h.node)] = {std::clamp(p.x, 0.0, double(screen_.width)),
                                         std::clamp(p.y, 0.0, double(screen_.height))};
}

void GraphSession::touch_up(int touch, const cv::Point2d& s) {
  const int i = hold_index(touch);
  if (i < 0) return;
  touch_move(touch, s);
  pinned_[static_cast<size_t>(holds_[static_cast<size_t>(i)].node)] = 0;
  holds_.erase(holds_.begin() + i);
}

double GraphSession::relax() {
  double largest = 0;
  for (int s = 0; s < steps_; ++s)
    largest = std::max(largest, spring_step(g_, opt_, pinned_, inner_bounds(screen_), scratch_));
  return largest;
}

void GraphSession::draw(cv::Mat& img, const std::function<cv::Point2d(const cv::Point2d&)>& to_image) const {
  std::vector<cv::Point2d> p(g_.size());
  for (size_t i = 0; i < g_.size(); ++i) p[i] = to_image(g_.pos[i]);
  for (const auto& [u, v] : g_.edges) cv::line(img, p[u], p[v], {90, 60, 40}, 2, cv::LINE_AA);
  for (size_t i = 0; i < g_.size(); ++i) {
    const cv::Scalar fill = pinned_[i] ? cv::Scalar(60, 60, 255) : cv::Scalar(60, 160, 230);
    cv::circle(img, p[i], 7, fill, cv::FILLED, cv::LINE_AA);
    cv::circle(img, p[i], 7, {40, 80, 120}, 1, cv::LINE_AA);
    cv::putText(img, g_.ids[i], p[i] + cv::Point2d(8, -6), cv::FONT_HERSHEY_SIMPLEX, 0.35, {30, 30, 30}, 1,
                cv::LINE_AA);
  }
}

}  // namespace handsight::graph
