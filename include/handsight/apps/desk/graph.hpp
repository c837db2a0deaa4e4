#pragma once
// The desk's application (seed 003 §5): interactive graph drawing (do Nascimento and Eades
// 2001) with the spring embedder of Eades (1984) as the layout method. A touch on a node grabs
// it, a drag moves it, a release lets the layout settle again from where the user left it.
//
// Eades' spring embedder, in units of the natural spring length L (`unit_px` screen pixels):
//   adjacent nodes attract:        f_a(d) = c1 · log(d / c2)   (towards each other; d < c2 pushes)
//   non-adjacent nodes repel:      f_r(d) = c3 / d²            (away from each other)
//   each step moves every free node by c4 · (sum of its forces), in units (× L for pixels).
// Eades' constants: c1 = 2, c2 = 1, c3 = 1, c4 = 0.1, M = 100 steps for the initial layout.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

namespace handsight::graph {

struct Graph {
  std::vector<std::string> ids;                ///< node names
  std::vector<cv::Point2d> pos;                ///< screen px
  std::vector<std::pair<int, int>> edges;      ///< node indices, u != v, each pair once
  std::vector<std::vector<uint8_t>> adjacent;  ///< n x n, filled by finalize()
  /// Checks the edges (in range, no loops, no duplicates) and builds `adjacent`. Throws InputError.
  void finalize(const std::string& what);
  size_t size() const { return ids.size(); }
};

struct SpringOptions {
  double c1 = 2, c2 = 1, c3 = 1, c4 = 0.1;  ///< Eades (1984)
  double unit_px = 110;                     ///< L: screen px per unit length
  int initial_steps = 100;                  ///< M
  double max_move_px = 40;                  ///< a step never moves a node farther (keeps near-coincident nodes sane)
};

/// The force on every node (in Eades' units) for the current positions: the formulas above,
/// summed over all other nodes. `force` is resized to the node count.
void spring_forces(const Graph& g, const SpringOptions& o, std::vector<cv::Point2d>& force);

/// One step: each node not pinned moves by c4 · force · L px (at most max_move_px), then is kept
/// inside `bounds` (screen px). Returns the largest move in px. `scratch` holds the forces.
double spring_step(Graph& g, const SpringOptions& o, const std::vector<uint8_t>& pinned, const cv::Rect2d& bounds,
                   std::vector<cv::Point2d>& scratch);

/// Reads {"nodes": ["a", ...] or [{"id": "a", "x": 10, "y": 20}, ...], "edges": [["a", "b"], ...]}.
/// Nodes without x/y start on a circle around the screen centre; when none has a position the
/// initial layout is M spring steps from there. Throws InputError naming the file and the reason.
Graph load_graph(const std::string& path, cv::Size screen, const SpringOptions& o);
Graph graph_from_json(const nlohmann::json& j, cv::Size screen, const SpringOptions& o, const std::string& what);

/// {"screen_size": [W, H], "nodes": [{"id", "x", "y"}], "edges": [["a", "b"]]} plus `extra`'s keys.
nlohmann::json layout_json(const Graph& g, cv::Size screen, const nlohmann::json& extra = nlohmann::json::object());

/// The interaction: touches grab, drag and release nodes; the layout relaxes every frame.
/// A grabbed node keeps its offset to the finger, and it moves only once the touch has moved
/// more than `drag_slop_px` from where it went down: a tap (a touch that stays within the slop)
/// holds the node and lets it go where it was. A triangulated fingertip resting on the glass
/// wanders by 10-15 screen px while the filter settles; without the slop each tap would move
/// the node by that much and the layout would reorganise around it.
class GraphSession {
 public:
  GraphSession(Graph g, cv::Size screen, SpringOptions o = {}, double grab_radius_px = 40, int steps_per_frame = 1,
               double drag_slop_px = 20);
  /// A touch went down at `s` (screen px): grabs the nearest node within the grab radius that no
  /// other touch holds. Returns the node index or -1.
  int touch_down(int touch, const cv::Point2d& s);
  void touch_move(int touch, const cv::Point2d& s);
  void touch_up(int touch, const cv::Point2d& s);
  /// Runs steps_per_frame spring steps with the grabbed nodes held; returns the largest move (px).
  double relax();
  const Graph& graph() const { return g_; }
  /// Node held by `touch`, or -1.
  int held_by(int touch) const;
  bool held(int node) const { return pinned_[static_cast<size_t>(node)] != 0; }
  int drags() const { return drags_; }
  /// The ids of the nodes grabbed, in the order they were grabbed.
  const std::vector<std::string>& grabbed() const { return grabbed_; }
  /// Draws edges and nodes; `to_image` maps a screen point to the picture (e.g. onto the
  /// screen as a camera sees it).
  void draw(cv::Mat& img, const std::function<cv::Point2d(const cv::Point2d&)>& to_image) const;

 private:
  Graph g_;
  cv::Size screen_;
  SpringOptions opt_;
  double grab_radius_;
  int steps_;
  std::vector<uint8_t> pinned_;
  double drag_slop_px_;
  struct Hold {
    int touch = -1, node = -1;
    cv::Point2d pressed, node_start;  ///< the touch's first point, the node's place then
    bool dragging = false;            ///< the touch has left the slop
  };
  std::vector<Hold> holds_;
  int hold_index(int touch) const;  ///< index into holds_, -1 when the touch holds nothing
  std::vector<cv::Point2d> scratch_;
  int drags_ = 0;
  std::vector<std::string> grabbed_;
};

}  // namespace handsight::graph
