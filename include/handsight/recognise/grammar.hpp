#pragma once
// The visual grammar of seed 004 §4.3-4.4: hand-joint locations as 16-bit patterns over a
// 4x4 grid adjacent to the hand, relations between joints by bit masks (Fig. 10, Fig. 12),
// and gestures described by sentences (Fig. 11):
//   {nameG:"OK", min_fingers:1, HJs:"thumb, fist", beginning_relation:"above",
//    beginning_HJs:"thumb, fist", ending_relation:"above", ending_HJs:"thumb, fist", runtime:1000}
// read from a YAML file users edit (docs/apps/gestures.md). Static gestures have the same
// beginning and ending; dynamic ones differ and must go from one to the other within runtime.
//
// Bit layout (the seed's worked example, Fig. 10): bit = (3 - row) * 4 + col, row 0 = the top
// of the hand box, col 0 = its left. So the top row is bits 12-15 (HJL >= 4096; the seed's
// "HJL1 >= 16384" test of an up-positioned joint is cols 2-3 of it), and the mask of the two
// bottom rows is 255 ("mask above").
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

namespace handsight::grammar {

/// The cell bit of point p inside box (points outside are clamped to the border cells).
uint16_t location_bit(const cv::Point2d& p, const cv::Rect2d& box);
/// Bits of the 4 cells of `row` (0 = top) / of `col` (0 = left).
constexpr uint16_t row_mask(int row) { return static_cast<uint16_t>(0xFu << ((3 - row) * 4)); }
constexpr uint16_t col_mask(int col) { return static_cast<uint16_t>(0x1111u << col); }
/// Cells below row r / right of col c, as masks (mask_below(1) = 255 = the seed's "mask above").
uint16_t mask_below(int row);
uint16_t mask_above(int row);
uint16_t mask_right_of(int col);
uint16_t mask_left_of(int col);

enum class Relation { Any, Above, Below, LeftOf, RightOf, AboveAndLeft, AboveAndRight, BelowAndLeft, BelowAndRight };
/// "above", "leftOf", "aboveAndRight", ... (the seed's JointRelationship names). nullopt = unknown.
std::optional<Relation> relation_from_string(const std::string& s);
const char* to_string(Relation r);
/// Does joint 1 at HJL1 stand in relation r to joint 2 at HJL2? By masks: "above" = some cell
/// of HJL2 lies in a row below HJL1's topmost row, and so on.
bool holds(Relation r, uint16_t hjl1, uint16_t hjl2);
/// The seed's Fig. 12 pseudo code, literally: HJL1 >= 16384, then bit 2 of HJL2 & 255.
bool seed_relation_above(uint16_t hjl1, uint16_t hjl2);

/// One pose of a sentence: the joints that must be present, a relation between the first two
/// (Any when there are fewer), and optionally the pose class the frame classifier must report.
struct PoseSpec {
  std::vector<std::string> joints;
  Relation relation = Relation::Any;
  std::string pose;  ///< "" = any
  bool operator==(const PoseSpec& o) const { return joints == o.joints && relation == o.relation && pose == o.pose; }
};

struct GestureSentence {
  std::string name;
  int min_fingers = 0;
  std::vector<std::string> joints;  ///< the HJs the gesture involves (the seed's "HJs")
  PoseSpec begin, end;
  double runtime_ms = 1000;  ///< dynamic: the most time from beginning to ending; static: the longest one event lasts
  int line = 0;              ///< where it was declared (for messages)
  bool dynamic() const { return !(begin == end); }
};

struct Grammar {
  std::vector<GestureSentence> gestures;
  std::string origin;
};

/// Parses grammar YAML (see docs/apps/gestures.md). Throws InputError naming `origin`, the line
/// and the key for every mistake (unknown key, bad relation, missing name, wrong type).
Grammar parse_grammar(const std::string& yaml_text, const std::string& origin);
Grammar load_grammar(const std::string& path);

/// One recognised joint in a frame.
struct JointObservation {
  std::string type;
  uint16_t location = 0;
  double score = 0;
};
/// What the recogniser saw in one frame.
struct PoseObservation {
  bool hand = false;
  std::string pose;  ///< the frame classifier's class ("" = none)
  std::vector<JointObservation> joints;
  int fingers = 0;
};
/// Does the frame satisfy this pose (joints present, relation, pose class, min fingers)?
bool matches(const PoseSpec& spec, int min_fingers, const PoseObservation& obs);

/// A gesture that happened: [begin_t, end_t] seconds and frames.
struct GestureHit {
  std::string name;
  bool dynamic = false;
  double begin_t = 0, end_t = 0;
  int64_t begin_frame = 0, end_frame = 0;
};

/// Runs the sentences over frames in time order. A static gesture is reported when its pose
/// stops holding (or at finish), [first, last] frame of the run; a pose held longer than
/// runtime_ms is reported every runtime_ms. A dynamic one is reported when its ending pose
/// follows its beginning pose within runtime_ms, [last beginning frame, ending frame].
class GrammarRunner {
 public:
  explicit GrammarRunner(Grammar g);
  /// Feeds one frame; returns the gestures completed by it.
  std::vector<GestureHit> update(const PoseObservation& obs, int64_t frame, double t);
  std::vector<GestureHit> finish();
  const Grammar& grammar() const { return g_; }

 private:
  struct State {
    bool active = false;
    double t0 = 0, t_last = 0;
    int64_t f0 = 0, f_last = 0;
  };
  Grammar g_;
  std::vector<State> st_;
};

}  // namespace handsight::grammar
