#pragma once
// `board` (seed 002): the virtual smart board. A hand (mono, stereo) or an IR LED on a glove
// (ir) over a projected picture drives the real pointer.
//   mono:   skin (Bayes H x S look-up table) -> connected components -> area filter -> each
//           region cropped -> hand / not-hand classifier -> digit classifier (a Sign-Language
//           digit) -> gesture map (move / left click / right click) -> debounce; the fingertip
//           (the region's topmost point) through the corner homography is the cursor.
//   stereo: the same regions in both views; the fingertip triangulated; it acts only while it
//           touches the picture's plane.
//   ir:     the brightest spot (intensity-weighted centroid); clicks from the glove's switches
//           (evdev device, control-channel command {"switch":"left|right","state":"down|up"},
//           or the simulator's truth).
// Two model sets, same files and the same interface, both made by `board train`: `seed` (the
// seed's 200 row + column sums of the 100 x 100 binary crop into MLPs 200-400-2 and 200-400-10)
// and `default` (HOG of the 48 x 48 grey and mask crops plus the row/column sums, projected on
// their first principal components, into two RBF SVMs: hand / not hand and the digit; on
// ~1,100 photos they generalise to unseen people far better than networks do;
// docs/experiments/board.md).
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include "handsight/core/app.hpp"
#include "handsight/core/options.hpp"
#include "handsight/geometry/camera_model.hpp"
#include "handsight/geometry/corners.hpp"
#include "handsight/segment/skin.hpp"

namespace handsight {

namespace board {

constexpr int kDigits = 10;

/// One candidate region: its component's box, binary crop and colour crop.
struct Region {
  cv::Rect box;          ///< component bounding box (image px)
  int area = 0;          ///< pixels
  cv::Point2d tip;       ///< topmost point (mean x of the top rows), image px
  cv::Point2d centroid;  ///< image px
  cv::Mat mask;          ///< 100 x 100 CV_8U 0/255: this component only, square crop
  cv::Mat grey;          ///< 48 x 48 CV_8U grey square crop
};

/// The seed's feature: 100 row sums then 100 column sums of a 100 x 100 binary crop, each
/// divided by 100 (0..1). Throws InputError for another size/type.
std::vector<float> rowcol_features(const cv::Mat& mask100);
/// HOG of a 48 x 48 crop (window 48, block 16, stride 8, cell 8, 9 bins: 900 values). The
/// default model's feature is HOG(grey) + HOG(mask) + the row/column sums (2000 values).
std::vector<float> hog_features(const cv::Mat& grey48);

/// Square crops of one component (label `id` in `labels`) around its box, margin 10 %.
Region make_region(const cv::Mat& bgr, const cv::Mat& labels, int id, const cv::Rect& box, int area,
                   const cv::Point2d& centroid);

/// Skin regions of one view the way the tracker sees them: skin on every `scale`-th pixel of
/// the ROI, 8-connected components largest first (area >= min_area full-resolution px, at
/// most max_regions), each cropped by make_region and mapped back to full-resolution image
/// pixels. `board train` takes the simulator's hands through the same finder, so the model
/// learns the crops it will be shown.
class RegionFinder {
 public:
  RegionFinder(std::shared_ptr<const SkinLut> skin, int min_area, int max_regions);
  /// The scale the tracker uses for a ROI `width` px wide when the option is 0 (auto).
  static int auto_scale(int option, int width) { return option > 0 ? option : (width >= 360 ? 2 : 1); }
  const std::vector<Region>& find(const cv::Mat& bgr, const cv::Rect& roi, int scale);
  const std::vector<Region>& regions() const { return regions_; }
  /// The last skin mask: the ROI's, at 1/scale resolution.
  const cv::Mat& mask() const { return mask_; }

 private:
  std::shared_ptr<const SkinLut> skin_;
  int min_area_, max_regions_;
  cv::Mat small_, mask_, hsv_, labels_, stats_, cents_;
  std::vector<int> ids_;
  std::vector<Region> regions_;
};

enum class ModelKind { Seed, Default };
const char* to_string(ModelKind k);

/// A hand/not-hand and a ten-digit classifier over one feature.
class Models {
 public:
  ModelKind kind = ModelKind::Default;
  cv::Ptr<cv::ml::ANN_MLP> hand, gesture;  ///< seed: the two networks
  cv::PCA pca;                             ///< default: the feature's first principal components...
  cv::Ptr<cv::ml::SVM> hand_svm, digit_svm;  ///< ...and the two RBF SVMs over them
  double hand_sign = 1;  ///< default: +1 when hand_svm's raw output is positive for hands
  std::string made_by;

  std::vector<float> features(const Region& r) const;
  /// Probability-like hand score (network output for "hand", 0..1 after clamping).
  double hand_score(const std::vector<float>& f) const;
  /// The digit 0..9.
  int digit(const std::vector<float>& f) const;
  int feature_size() const { return kind == ModelKind::Seed ? 200 : 2000; }

  /// One file, OpenCV YAML (".yml" or ".yml.gz"), kind "handsight.board_models", written
  /// atomically.
  void save(const std::string& path) const;
  /// Throws InputError naming the file and the reason (missing, truncated, not YAML, wrong
  /// kind, network layer sizes that do not match the feature).
  static Models load(const std::string& path);

 private:
  static Models load_unchecked(const std::string& path);
};

struct TrainSample {
  std::vector<float> features;
  int hand = 0;    ///< 1 = hand
  int digit = -1;  ///< 0..9 for hands with a known digit, -1 otherwise
};

struct TrainOptions {
  ModelKind kind = ModelKind::Default;
  int hidden = 0;         ///< seed: hidden units (0 = the seed's 400)
  int iterations = 300;   ///< seed: epochs of back-propagation
  int components = 150;   ///< default: principal components kept
  double svm_c = 30;      ///< default: the SVMs' C
  double svm_gamma = 10;  ///< default: the SVMs' RBF gamma x components
  uint64_t seed = 1;      ///< weights' initialisation (cv::theRNG)
  bool progress = true;
};
/// Trains both networks. Throws InputError when a class is missing.
Models train_models(const std::vector<TrainSample>& samples, const TrainOptions& opt);

/// The gesture map: which digits mean which action.
enum class Action { None, Move, LeftClick, RightClick };
const char* to_string(Action a);
struct GestureMap {
  std::array<Action, kDigits> of{};
  /// "move=1,2,3,4,6,7,8,9;left=0;right=5" style: three comma lists. Throws InputError.
  static GestureMap parse(const std::string& move, const std::string& left, const std::string& right);
};

/// An action changes only after it was seen `frames` frames in a row (1 = at once).
class Debounce {
 public:
  explicit Debounce(int frames = 3) : frames_(std::max(1, frames)) {}
  /// Returns the debounced action after this frame's raw one; `changed` says it just changed.
  Action update(Action raw, bool* changed = nullptr);
  Action current() const { return stable_; }
  void reset() { stable_ = Action::None, candidate_ = Action::None, count_ = 0; }

 private:
  int frames_;
  Action stable_ = Action::None, candidate_ = Action::None;
  int count_ = 0;
};

/// A photo of a labelled hand data set in the Sign-Language-Digits layout (DIR/<digit>/*.JPG).
struct DatasetImage {
  std::string path;
  int digit = 0;
  int number = -1;  ///< the file's number (IMG_1234 -> 1234), -1 when it has none
};
/// Every image of DIR/0 .. DIR/9 (jpg, jpeg, png, any case), sorted. Throws InputError when
/// DIR is missing or holds none.
std::vector<DatasetImage> list_digit_dataset(const std::string& dir);
/// The split by people used to estimate accuracy on unseen people: the photos are numbered in
/// the order they were taken, one person after another, so blocks of 100 numbers (about ten
/// people) go together; one block in `folds` is held out (fold 0: numbers 0-99, 500-599, ...).
bool held_out(const DatasetImage& im, int folds = 5, int fold = 0);

/// The hand region of a single-hand photo: the largest skin component (>= min_area) of the
/// whole photo; nullopt when there is none.
std::optional<Region> photo_region(const cv::Mat& bgr, const SkinLut& skin, int min_area);

/// The IR spot: the largest component above `threshold`, its intensity-weighted centroid.
std::optional<cv::Point2d> ir_spot(const cv::Mat& image, int threshold, int min_area, cv::Mat& scratch);

}  // namespace board

enum class BoardMode { Mono, Stereo, Ir };

struct BoardAppOptions {
  BoardMode mode = BoardMode::Mono;
  std::string corners;  ///< corner calibration when --calibration is the camera's
  std::string skin = "config/board/skin.yml";
  std::string model = "default";  ///< seed | default | a file
  std::string model_dir = "config/board";
  int min_area = 400;
  int max_regions = 3;
  double hand_threshold = 0.5;
  int debounce_frames = 3;
  std::string gesture_move = "1,2,3,4,6,7,8,9";
  std::string gesture_left = "0";
  std::string gesture_right = "5";
  double touch_mm = 20;
  int ir_threshold = 200;
  int ir_min_area = 3;
  std::string switches = "sim";  ///< sim | none | /dev/input/eventN
  int control_port = 0;          ///< >0: serve the control channel (switch commands) on 127.0.0.1:PORT
  bool roi = true;               ///< look only inside the calibrated picture (plus a margin)
  int scale = 0;                 ///< skin on every N-th pixel (0 = 2 when the picture is >= 360 px wide)
  bool annotate = true;
};
const OptionSchema<BoardAppOptions>& board_app_schema();

/// One frame's result.
struct BoardResult {
  bool hand = false;           ///< a hand (or the LED) was found
  cv::Point2d image;           ///< fingertip / LED, left image px
  cv::Point2d screen;          ///< its screen point
  int digit = -1;              ///< recognised digit (mono/stereo)
  board::Action raw = board::Action::None, action = board::Action::None;  ///< before / after debounce
  bool action_changed = false;
  std::optional<double> distance_mm;  ///< stereo: fingertip to the picture plane
  std::optional<cv::Point3d> world;   ///< stereo: fingertip, left camera mm
  bool touching = true;               ///< stereo: within touch_mm of the plane (mono/ir: always)
};

/// The board's per-frame path without the app shell (eval and bench use it directly).
class BoardTracker {
 public:
  /// `rig` is needed for stereo (its right camera and baseline), `camera` size otherwise.
  BoardTracker(const BoardAppOptions& opt, geometry::CornerCalibration corners, std::optional<StereoRig> rig,
               std::shared_ptr<const SkinLut> skin, std::shared_ptr<const board::Models> models);
  ~BoardTracker();
  BoardTracker(BoardTracker&&) noexcept;
  BoardTracker& operator=(BoardTracker&&) noexcept;
  const BoardResult& process(const cv::Mat& left, const cv::Mat& right = cv::Mat());
  /// The skin mask of the last frame: the ROI's, at 1/scale resolution.
  const cv::Mat& skin_mask(int view = 0) const;
  /// Where the tracker looks (image px).
  cv::Rect roi() const;
  const std::vector<board::Region>& regions() const;
  const geometry::CornerCalibration& corners() const;
  void draw(const cv::Mat& left, cv::Mat& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The model set named by `opt.model` ("seed", "default" or a path), resolved under model_dir.
std::shared_ptr<const board::Models> load_board_models(const BoardAppOptions& opt);
std::shared_ptr<const SkinLut> load_board_skin(const BoardAppOptions& opt);

AppSpec board_app_spec();

}  // namespace handsight
