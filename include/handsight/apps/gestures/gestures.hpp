#pragma once
// `handsight run gestures`: seed 004's depth + colour gesture recognition by signal
// cross-correlation.
//   frame -> segment (nearest-depth band with adaptive D_thr, or HSV skin; segment/depth_band)
//   -> edges (Sobel |Gx| + |Gy| on the grey of the segmented hand, Fig. 17)
//   -> clusters (LCFC over (x, y, V) of the edge pixels, eq. (1)-(2))
//   -> joints (19x9 neighbourhood mask: > 4 overlapping clusters with V >= 0.1, §3.4)
//   -> profiles (S(t), eq. (4), 42 samples) -> classify (the model: the seed's two-stage
//      cross-correlation per joint, or the default shape classifier over the same segment)
//   -> grammar (joint locations on the 4x4 grid, relations by bit masks, static and dynamic
//      sentences from a YAML file) -> `pose` and `gesture` events.
// Event contract: `pose` per frame with a hand: label = the class, score, image = the hand's
// COG, data.joints [{type, location, image}], data.box, data.model. `gesture`: label = the
// sentence's name, data.begin_t / data.end_t (seconds), data.begin_frame / data.end_frame,
// data.dynamic.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "handsight/core/app.hpp"
#include "handsight/core/options.hpp"
#include "handsight/recognise/grammar.hpp"
#include "handsight/recognise/lcfc.hpp"
#include "handsight/recognise/profiles.hpp"
#include "handsight/segment/depth_band.hpp"

namespace handsight {

AppSpec gestures_app_spec();

enum class GestureModelKind { Shape, Seed };

struct GestureOptions {
  HandSegmentOptions segment;
  int edge_min = 40;  ///< Sobel |G| below this is not an edge (the seed: non-zero)
  /// Seed §3.3.2: M_thr 0.08-0.12 on colour (30-40 clusters); §5.1.3 used 0.07 (40-55). At our
  /// hand sizes 0.07 gives 220-256 clusters and 12 crowded joints; 0.12 gives fewer and is 2x faster.
  double lcfc_color_m = 0.12;
  double lcfc_depth_m = 0.06;  ///< seed §3.3.2: M_thr 0.05-0.07 on depth
  double md_thr = 0.4;         ///< seed: Md_thr 0.4
  int samples = 42;            ///< seed §5.1.4
  double t1 = 0.5;
  lcfc::Options lcfc_color{0.4, 0.07, 2.0, 256};  ///< filled by finish_options()
  lcfc::Options lcfc_depth{0.4, 0.06, 2.0, 256};
  int mask_w = 19, mask_h = 9;  ///< neighbourhood mask (seed §4.1)
  int min_overlap = 5;          ///< "more than four clusters"
  double min_v = 0.1;           ///< clusters darker than this are ignored
  int max_joints = 12;
  profiles::Options profile;
  GestureModelKind model = GestureModelKind::Shape;
  int knn = 3;  ///< shape classifier: neighbours that vote
  std::string model_path = "config/gestures/sim_model.db";
  std::string grammar_path = "config/gestures/grammar.yaml";
  bool annotate = true;
};
const OptionSchema<GestureOptions>& gestures_schema();
/// Copies the flat option fields into the nested structs (after schema().read()).
GestureOptions finish_options(GestureOptions o);
/// gestures_schema().read(config) + finish_options.
inline GestureOptions read_gesture_options(const Config& c) { return finish_options(gestures_schema().read(c)); }

/// One LCFC cluster in image pixels.
struct GestureCluster {
  cv::Point2d center;
  double v = 0;
  int count = 0;
  double radius_px = 0;
};

/// One hand-joint candidate (> 4 clusters in the mask) and its profile.
struct HandJoint {
  cv::Point2d image;                        ///< mean of its clusters, px
  std::vector<profiles::Feature> features;  ///< format2, clusters ordered by x
  std::vector<float> wave;                  ///< format1
  uint16_t location = 0;                    ///< 4x4 grid bit over the hand box
  std::string type;                         ///< from the model's best profile ("" = unknown)
  double score = 0;
};

/// What the recogniser found in one frame.
struct GestureFrame {
  HandSegment segment;
  int edge_pixels = 0;
  std::vector<GestureCluster> clusters;
  std::vector<HandJoint> joints;
  std::vector<float> shape;  ///< the shape descriptor (empty when no hand)
  std::string label;         ///< the class ("" = none)
  double score = 0;
};

/// A stored profile: format2 (+ format1 synthesised on load) with its joint and gesture labels.
struct StoredProfile {
  uint16_t joint = 0, gesture = 0;
  std::vector<profiles::Feature> features;
};

/// The database `gestures train` writes: profiles (the seed's model) and shape descriptors
/// (the default classifier). A binary file, checked on load (bad magic, truncation, bad ids).
class GestureModel {
 public:
  GestureModel() = default;
  explicit GestureModel(profiles::Options o) : popt_(o) {}
  uint16_t label_id(const std::string& s);
  const std::string& label(uint16_t id) const { return labels_.at(id); }
  /// Adds a profile unless one of the same joint and gesture correlates with it at >= dedupe
  /// (self-correlation, seed §5.2). Returns whether it was added.
  bool add_profile(const std::string& joint, const std::string& gesture, const std::vector<profiles::Feature>& f,
                   double dedupe = 0.999);
  void add_shape(const std::string& gesture, const std::vector<float>& d);
  size_t profiles() const { return prof_.size(); }
  size_t shapes() const { return shape_label_.size(); }
  /// The seed's Fig. 20 over every profile: the best one's index and grade (-1 = none passed).
  int query(const std::vector<float>& wave, double* score) const;
  const StoredProfile& profile(size_t i) const { return prof_[i]; }
  /// The shape classifier: k nearest descriptors vote (weights 1 / (d + eps)).
  std::string classify_shape(const std::vector<float>& d, int k, double* score) const;
  /// The seed's frame decision: every joint's best profile votes for its gesture, weighted by
  /// its grade. Also sets each joint's type and score.
  std::string classify_seed(std::vector<HandJoint>& joints, double* score) const;
  /// Fills each joint's type and score from its best profile.
  void label_joints(std::vector<HandJoint>& joints) const;
  std::vector<std::string> gestures() const;
  const profiles::Options& profile_options() const { return popt_; }

  void save(const std::string& path, const std::string& made_by) const;
  /// Throws InputError naming the file and what is wrong (not a database, truncated, corrupt).
  static GestureModel load(const std::string& path);
  static GestureModel parse(const std::string& bytes, const std::string& origin);

 private:
  profiles::Options popt_;
  std::vector<std::string> labels_;
  std::vector<StoredProfile> prof_;
  void push_wave(const std::vector<float>& w);
  std::vector<float> waves_;                          ///< prof_.size() x samples, format1
  std::vector<double> wave_mean_, wave_sxx_;          ///< per profile: mean and centred sum of squares (eq. 6)
  std::map<uint32_t, std::vector<size_t>> by_label_;  ///< (joint << 16 | gesture) -> profiles, for dedupe
  size_t shape_dim_ = 0;
  std::vector<float> shapes_;
  std::vector<uint16_t> shape_label_;
  std::string made_by_;
};

/// The pipeline without the App wrapper (train, eval and bench drive it).
class GestureRecogniser {
 public:
  explicit GestureRecogniser(GestureOptions o = {});
  ~GestureRecogniser();
  GestureRecogniser(GestureRecogniser&&) noexcept;
  GestureRecogniser& operator=(GestureRecogniser&&) noexcept;
  /// depth CV_16UC1 mm (may be empty), colour BGR (may be empty). The model may be null
  /// (segmentation, joints and the shape descriptor only).
  const GestureFrame& process(const cv::Mat& depth, const cv::Mat& color, const GestureModel* model);
  const GestureFrame& last() const;
  std::vector<const Stage*> stages() const;
  const GestureOptions& options() const;
  /// The frame with the hand box, band / skin mask, clusters (circles), joints (crosses, type).
  void draw(const cv::Mat& depth, const cv::Mat& color, cv::Mat& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Joint types used for grammar fingers.
bool is_finger_joint(const std::string& type);
/// The grammar's view of a recognised frame.
grammar::PoseObservation observation_of(const GestureFrame& f);

}  // namespace handsight
