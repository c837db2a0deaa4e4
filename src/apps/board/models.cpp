// The board's features, networks, gesture map, debounce and IR spot (apps/board/board.hpp).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <unistd.h>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#include "handsight/apps/board/board.hpp"
#include "handsight/core/error.hpp"
#include "handsight/core/filestorage_guard.hpp"
#include "handsight/core/fs.hpp"
#include "handsight/core/progress.hpp"

namespace handsight::board {

std::vector<float> rowcol_features(const cv::Mat& m) {
  if (m.rows != 100 || m.cols != 100 || m.type() != CV_8UC1)
    throw InputError(fmt::format("board: row/column features need a 100x100 8-bit crop, got {}x{}", m.cols, m.rows));
  std::vector<float> f(200, 0.f);
  for (int y = 0; y < 100; ++y) {
    const uchar* p = m.ptr<uchar>(y);
    for (int x = 0; x < 100; ++x)
      if (p[x]) f[static_cast<size_t>(y)] += 1, f[static_cast<size_t>(100 + x)] += 1;
  }
  for (auto& v : f) v /= 100.f;
  return f;
}

namespace {
const cv::HOGDescriptor& hog() {
  static const cv::HOGDescriptor h({48, 48}, {16, 16}, {8, 8}, {8, 8}, 9);
  return h;
}
}  // namespace

std::vector<float> hog_features(const cv::Mat& g) {
  if (g.rows != 48 || g.cols != 48 || g.type() != CV_8UC1)
    throw InputError(fmt::format("board: HOG features need a 48x48 grey crop, got {}x{}", g.cols, g.rows));
  std::vector<float> f;
  hog().compute(g, f);
  return f;
}

Region make_region(const cv::Mat& bgr, const cv::Mat& labels, int id, const cv::Rect& box, int area,
                   const cv::Point2d& centroid) {
  Region r;
  r.box = box, r.area = area, r.centroid = centroid;
  // Topmost point: mean x of the component's pixels in its top 3 rows.
  double sx = 0;
  int n = 0;
  for (int y = box.y; y < std::min(box.y + 3, box.y + box.height); ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = box.x; x < box.x + box.width; ++x)
      if (l[x] == id) sx += x, ++n;
  }
  r.tip = {n ? sx / n : box.x + box.width / 2.0, static_cast<double>(box.y)};
  const int side = static_cast<int>(std::max(box.width, box.height) * 1.1) + 2;
  const cv::Point c(box.x + box.width / 2, box.y + box.height / 2);
  const cv::Rect sq(c.x - side / 2, c.y - side / 2, side, side);
  const cv::Rect in = sq & cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat m(side, side, CV_8UC1, cv::Scalar(0)), g(side, side, CV_8UC1, cv::Scalar(0));
  for (int y = in.y; y < in.y + in.height; ++y) {
    const int* l = labels.ptr<int>(y);
    const auto* p = bgr.ptr<cv::Vec3b>(y);
    uchar* mr = m.ptr<uchar>(y - sq.y);
    uchar* gr = g.ptr<uchar>(y - sq.y);
    for (int x = in.x; x < in.x + in.width; ++x) {
      mr[x - sq.x] = l[x] == id ? 255 : 0;
      gr[x - sq.x] = static_cast<uchar>((p[x][0] * 29 + p[x][1] * 150 + p[x][2] * 77) >> 8);
    }
  }
  cv::resize(m, r.mask, {100, 100}, 0, 0, cv::INTER_NEAREST);
  cv::resize(g, r.grey, {48, 48}, 0, 0, cv::INTER_AREA);
  return r;
}

const char* to_string(ModelKind k) { return k == ModelKind::Seed ? "seed" : "default"; }

std::vector<float> Models::features(const Region& r) const {
  if (kind == ModelKind::Seed) return rowcol_features(r.mask);
  // Default: the grey crop's HOG (shading of the fingers), the mask's HOG (the silhouette's
  // edges) and the seed's row/column sums (its mass), 900 + 900 + 200.
  std::vector<float> f = hog_features(r.grey);
  cv::Mat m48;
  cv::resize(r.mask, m48, {48, 48}, 0, 0, cv::INTER_AREA);
  const auto fm = hog_features(m48);
  const auto rc = rowcol_features(r.mask);
  f.insert(f.end(), fm.begin(), fm.end());
  f.insert(f.end(), rc.begin(), rc.end());
  return f;
}

double Models::hand_score(const std::vector<float>& f) const {
  const cv::Mat row(1, static_cast<int>(f.size()), CV_32F, const_cast<float*>(f.data()));
  if (kind == ModelKind::Default) {
    // The SVM's signed decision value (0 at the margin's middle) squashed to 0..1.
    cv::Mat raw;
    hand_svm->predict(pca.project(row), raw, cv::ml::StatModel::RAW_OUTPUT);
    return 1.0 / (1.0 + std::exp(-2.0 * hand_sign * raw.at<float>(0)));
  }
  cv::Mat out;
  hand->predict(row, out);
  const double a = out.at<float>(0, 0), b = out.at<float>(0, 1);
  // Outputs are trained to +-1 (symmetric sigmoid): a soft-max of the two gives a 0..1 score.
  return 1.0 / (1.0 + std::exp(2.0 * (b - a)));
}

int Models::digit(const std::vector<float>& f) const {
  const cv::Mat row(1, static_cast<int>(f.size()), CV_32F, const_cast<float*>(f.data()));
  if (kind == ModelKind::Default) return static_cast<int>(digit_svm->predict(pca.project(row)));
  cv::Mat out;
  gesture->predict(row, out);
  cv::Point best;
  cv::minMaxLoc(out, nullptr, nullptr, nullptr, &best);
  return best.x;
}

void Models::save(const std::string& path) const {
  namespace fs = std::filesystem;
  const fs::path p(path);
  if (!p.parent_path().empty()) fs::create_directories(p.parent_path());
  // FileStorage picks compression from the name: the temporary keeps the final extension.
  const std::string ext = path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0 ? ".yml.gz" : ".yml";
  const fs::path tmp = temp_sibling(p).string() + ext;
  {
    cv::FileStorage f(tmp.string(), cv::FileStorage::WRITE);
    if (!f.isOpened()) throw Error("board: cannot write '" + tmp.string() + "'");
    f << "kind"
      << "handsight.board_models";
    f << "model" << to_string(kind);
    f << "made_by" << made_by;
    f << "feature" << (kind == ModelKind::Seed ? "rowcol200" : "hog900_grey+hog900_mask+rowcol200");
    if (kind == ModelKind::Seed) {
      f << "hand"
        << "{";
      hand->write(f);
      f << "}";
      f << "gesture"
        << "{";
      gesture->write(f);
      f << "}";
    } else {
      f << "pca"
        << "{";
      pca.write(f);
      f << "}";
      f << "hand_svm"
        << "{";
      hand_svm->write(f);
      f << "}";
      f << "hand_sign" << hand_sign;
      f << "digit_svm"
        << "{";
      digit_svm->write(f);
      f << "}";
    }
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) {
    fs::remove(tmp);
    throw Error("board: cannot write '" + path + "': " + ec.message());
  }
}

namespace {
cv::Ptr<cv::ml::ANN_MLP> read_net(const cv::FileNode& n, const std::string& name, int inputs, int outputs,
                                  const std::string& what) {
  if (n.empty() || !n.isMap()) throw InputError(what + ": the '" + name + "' network is missing");
  cv::Ptr<cv::ml::ANN_MLP> net = cv::ml::ANN_MLP::create();
  try {
    net->read(n);
  } catch (const cv::Exception& e) {
    throw InputError(what + ": the '" + name + "' network is malformed (" + e.msg + ")");
  }
  const cv::Mat ls = net->getLayerSizes();
  if (ls.total() < 2 || !net->isTrained())
    throw InputError(what + ": the '" + name + "' network is malformed (no layers or weights)");
  cv::Mat l;
  ls.convertTo(l, CV_32S);
  const int in = l.at<int>(0), out = l.at<int>(static_cast<int>(l.total()) - 1);
  if (in != inputs || out != outputs)
    throw InputError(fmt::format("{}: the '{}' network is {} -> {} but the feature needs {} -> {}", what, name, in, out,
                                 inputs, outputs));
  for (int i = 0; i < static_cast<int>(l.total()) + 1; ++i) {
    const cv::Mat w = net->getWeights(i);
    if (w.empty()) throw InputError(what + ": the '" + name + "' network has missing weights (truncated file?)");
    if (!cv::checkRange(w)) throw InputError(what + ": the '" + name + "' network has weights that are not numbers");
  }
  return net;
}

cv::PCA read_pca(const cv::FileNode& n, int inputs, const std::string& what) {
  if (n.empty() || !n.isMap()) throw InputError(what + ": the 'pca' projection is missing");
  cv::PCA pca;
  pca.read(n);
  if (pca.mean.cols != inputs || pca.mean.rows != 1 || pca.eigenvectors.cols != inputs || pca.eigenvectors.rows < 1)
    throw InputError(fmt::format("{}: the 'pca' projection is {}x{} over {} values, the feature has {}", what,
                                 pca.eigenvectors.rows, pca.eigenvectors.cols, pca.mean.cols, inputs));
  if (pca.mean.type() != CV_32F || pca.eigenvectors.type() != CV_32F || !cv::checkRange(pca.mean) ||
      !cv::checkRange(pca.eigenvectors))
    throw InputError(what + ": the 'pca' projection holds values that are not 32-bit numbers");
  return pca;
}

cv::Ptr<cv::ml::SVM> read_svm(const cv::FileNode& n, const std::string& name, int inputs, const std::string& what) {
  if (n.empty() || !n.isMap()) throw InputError(what + ": the '" + name + "' classifier is missing");
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  try {
    svm->read(n);
  } catch (const cv::Exception& e) {
    throw InputError(what + ": the '" + name + "' classifier is malformed (" + e.msg + ")");
  }
  if (!svm->isTrained()) throw InputError(what + ": the '" + name + "' classifier has no support vectors");
  if (svm->getVarCount() != inputs)
    throw InputError(fmt::format("{}: the '{}' classifier takes {} values, the projection gives {}", what, name,
                                 svm->getVarCount(), inputs));
  const cv::Mat sv = svm->getSupportVectors();
  if (!cv::checkRange(sv)) throw InputError(what + ": the '" + name + "' support vectors are not numbers");
  return svm;
}
}  // namespace

Models Models::load(const std::string& path) {
  try {
    return load_unchecked(path);
  } catch (const cv::Exception& e) {
    throw InputError("board model '" + path + "': malformed (truncated? " + e.msg + ")");
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    // OpenCV's FileStorage throws std::length_error (and others) on some malformed input
    // (fuzz board_models-crash-c0e1e728).
    throw InputError("board model '" + path + "': malformed (" + e.what() + ")");
  }
}

Models Models::load_unchecked(const std::string& path) {
  const std::string what = "board model '" + path + "'";
  const cv::FileStorage f = open_filestorage_file(path, "board model");
  std::string kind, model;
  f["kind"] >> kind;
  if (kind != "handsight.board_models")
    throw InputError(what + ": kind is '" + kind +
                     "', expected 'handsight.board_models' (make one with 'handsight board train')");
  f["model"] >> model;
  Models m;
  if (model == "seed")
    m.kind = ModelKind::Seed;
  else if (model == "default")
    m.kind = ModelKind::Default;
  else
    throw InputError(what + ": 'model' is '" + model + "', expected seed or default");
  f["made_by"] >> m.made_by;
  if (m.kind == ModelKind::Seed) {
    m.hand = read_net(f["hand"], "hand", m.feature_size(), 2, what);
    m.gesture = read_net(f["gesture"], "gesture", m.feature_size(), kDigits, what);
  } else {
    if (!f["gesture"].empty())
      throw InputError(what +
                       ": a default model set of networks, from before the SVMs; make it again with "
                       "'handsight board train'");
    m.pca = read_pca(f["pca"], m.feature_size(), what);
    m.hand_svm = read_svm(f["hand_svm"], "hand_svm", m.pca.eigenvectors.rows, what);
    m.digit_svm = read_svm(f["digit_svm"], "digit_svm", m.pca.eigenvectors.rows, what);
    f["hand_sign"] >> m.hand_sign;
    if (m.hand_sign != 1 && m.hand_sign != -1) throw InputError(what + ": 'hand_sign' must be 1 or -1");
  }
  return m;
}

namespace {

// The seed's two networks: fs-400-2 and fs-400-10, symmetric sigmoid, back-propagation.
void train_seed_networks(Models& m, const std::vector<TrainSample>& samples, int digits, const TrainOptions& opt) {
  const int fs = m.feature_size();
  cv::theRNG().state = opt.seed * 0x9E3779B97F4A7C15ull + 1;
  const int hidden = opt.hidden > 0 ? opt.hidden : 400;
  auto build = [&](int outputs) {
    auto net = cv::ml::ANN_MLP::create();
    net->setLayerSizes(std::vector<int>{fs, hidden, outputs});
    net->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1, 1);
    net->setTrainMethod(cv::ml::ANN_MLP::BACKPROP, 0.01, 0.1);
    return net;
  };
  auto fit = [&](cv::Ptr<cv::ml::ANN_MLP>& net, const cv::Mat& X, const cv::Mat& Y, const std::string& label) {
    Progress p("train " + label, opt.iterations, opt.progress);
    constexpr int kChunk = 10;
    auto data = cv::ml::TrainData::create(X, cv::ml::ROW_SAMPLE, Y);
    for (int done = 0; done < opt.iterations; done += kChunk) {
      net->setTermCriteria({cv::TermCriteria::MAX_ITER, std::min(kChunk, opt.iterations - done), 0});
      net->train(data, done == 0 ? 0 : cv::ml::ANN_MLP::UPDATE_WEIGHTS);
      p.update(std::min(done + kChunk, opt.iterations));
    }
    p.finish();
  };
  cv::Mat Xh(static_cast<int>(samples.size()), fs, CV_32F), Yh(static_cast<int>(samples.size()), 2, CV_32F);
  cv::Mat Xg(digits, fs, CV_32F), Yg(digits, kDigits, CV_32F, cv::Scalar(-1));
  int gi = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    std::copy(s.features.begin(), s.features.end(), Xh.ptr<float>(static_cast<int>(i)));
    Yh.at<float>(static_cast<int>(i), 0) = s.hand ? 1.f : -1.f;
    Yh.at<float>(static_cast<int>(i), 1) = s.hand ? -1.f : 1.f;
    if (s.digit >= 0) {
      std::copy(s.features.begin(), s.features.end(), Xg.ptr<float>(gi));
      Yg.at<float>(gi, s.digit) = 1.f;
      ++gi;
    }
  }
  m.hand = build(2);
  fit(m.hand, Xh, Yh, "seed hand");
  m.gesture = build(kDigits);
  fit(m.gesture, Xg, Yg, "seed gesture");
}

cv::Ptr<cv::ml::SVM> rbf_svm(const TrainOptions& opt, int dims) {
  auto svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::RBF);
  svm->setC(opt.svm_c);
  svm->setGamma(opt.svm_gamma / dims);
  return svm;
}

// The default model: the digit-labelled hands' first principal components, and over them an
// RBF SVM for the digit and one for hand / not hand (docs/experiments/board.md: 0.97 on
// held-out people against 0.85 for networks; the projection makes the file ~10x smaller than
// SVMs over all 2000 values).
void train_default_svms(Models& m, const std::vector<TrainSample>& samples, int digits, const TrainOptions& opt) {
  const int fs = m.feature_size(), n = static_cast<int>(samples.size());
  std::set<int> classes;
  for (const auto& s : samples)
    if (s.digit >= 0) classes.insert(s.digit);
  if (classes.size() < 2) throw InputError("board train: the digit classifier needs at least two digits");
  Progress p("train default (PCA + 2 SVMs)", 3, opt.progress);
  cv::Mat X(n, fs, CV_32F), Xg(digits, fs, CV_32F), hand(n, 1, CV_32S), digit(digits, 1, CV_32S);
  for (int i = 0, j = 0; i < n; ++i) {
    const auto& s = samples[static_cast<size_t>(i)];
    std::copy(s.features.begin(), s.features.end(), X.ptr<float>(i));
    hand.at<int>(i) = s.hand ? 1 : 0;
    if (s.digit >= 0) X.row(i).copyTo(Xg.row(j)), digit.at<int>(j++) = s.digit;
  }
  const int k = std::clamp(opt.components, 1, std::min(fs, digits));
  m.pca = cv::PCA(Xg, cv::noArray(), cv::PCA::DATA_AS_ROW, k);
  p.update(1);
  m.digit_svm = rbf_svm(opt, k);
  m.digit_svm->train(m.pca.project(Xg), cv::ml::ROW_SAMPLE, digit);
  p.update(2);
  const cv::Mat P = m.pca.project(X);
  m.hand_svm = rbf_svm(opt, k);
  m.hand_svm->train(P, cv::ml::ROW_SAMPLE, hand);
  // OpenCV's raw decision value has no fixed sign per label: take the hands' side.
  double on_hands = 0;
  cv::Mat raw;
  m.hand_svm->predict(P, raw, cv::ml::StatModel::RAW_OUTPUT);
  for (int i = 0; i < n; ++i) on_hands += hand.at<int>(i) ? raw.at<float>(i) : -raw.at<float>(i);
  m.hand_sign = on_hands >= 0 ? 1.0 : -1.0;
  p.finish();
}

}  // namespace

Models train_models(const std::vector<TrainSample>& samples, const TrainOptions& opt) {
  Models m;
  m.kind = opt.kind;
  const int fs = m.feature_size();
  int hands = 0, others = 0, digits = 0;
  for (const auto& s : samples) {
    if (static_cast<int>(s.features.size()) != fs)
      throw InputError(fmt::format("board train: a sample has {} features, the {} model needs {}", s.features.size(),
                                   to_string(opt.kind), fs));
    (s.hand ? hands : others) += 1;
    digits += s.digit >= 0;
  }
  if (hands == 0 || others == 0 || digits == 0)
    throw InputError(fmt::format("board train: need hands ({}), non-hands ({}) and digit-labelled hands ({})", hands,
                                 others, digits));
  if (opt.kind == ModelKind::Seed) {
    train_seed_networks(m, samples, digits, opt);
    m.made_by = fmt::format("handsight board train --model seed (seed {}, {} iterations, {} hands, {} others)",
                            opt.seed, opt.iterations, hands, others);
  } else {
    train_default_svms(m, samples, digits, opt);
    m.made_by = fmt::format(
        "handsight board train --model default ({} hands, {} others; {} principal components, "
        "RBF SVMs C {} gamma {}/{})",
        hands, others, m.pca.eigenvectors.rows, opt.svm_c, opt.svm_gamma, m.pca.eigenvectors.rows);
  }
  return m;
}

const char* to_string(Action a) {
  switch (a) {
    case Action::Move: return "move";
    case Action::LeftClick: return "left_click";
    case Action::RightClick: return "right_click";
    default: return "none";
  }
}

GestureMap GestureMap::parse(const std::string& move, const std::string& left, const std::string& right) {
  GestureMap g;
  g.of.fill(Action::None);
  auto put = [&](const std::string& list, Action a, const char* name) {
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (item.empty()) continue;
      if (item.size() != 1 || item[0] < '0' || item[0] > '9')
        throw InputError(fmt::format("board: gesture_{} '{}': expected digits 0-9 separated by commas", name, list));
      const int d = item[0] - '0';
      if (g.of[static_cast<size_t>(d)] != Action::None)
        throw InputError(fmt::format("board: digit {} is mapped to two actions", d));
      g.of[static_cast<size_t>(d)] = a;
    }
  };
  put(move, Action::Move, "move");
  put(left, Action::LeftClick, "left");
  put(right, Action::RightClick, "right");
  return g;
}

Action Debounce::update(Action raw, bool* changed) {
  if (changed) *changed = false;
  if (raw == stable_) {
    candidate_ = raw, count_ = 0;
    return stable_;
  }
  if (raw != candidate_) candidate_ = raw, count_ = 0;
  if (++count_ >= frames_) {
    stable_ = raw, count_ = 0;
    if (changed) *changed = true;
  }
  return stable_;
}

std::optional<cv::Point2d> ir_spot(const cv::Mat& image, int threshold, int min_area, cv::Mat& scratch) {
  cv::Mat grey;
  if (image.channels() == 3)
    cv::extractChannel(image, grey, 1);  // the IR camera's image is grey in all three channels
  else
    grey = image;
  cv::threshold(grey, scratch, threshold - 1, 255, cv::THRESH_BINARY);
  cv::Mat labels, stats, cents;
  const int n = cv::connectedComponentsWithStats(scratch, labels, stats, cents, 8, CV_32S);
  int best = -1, best_area = 0;
  for (int i = 1; i < n; ++i) {
    const int a = stats.at<int>(i, cv::CC_STAT_AREA);
    if (a >= min_area && a > best_area) best = i, best_area = a;
  }
  if (best < 0) return std::nullopt;
  const cv::Rect box(stats.at<int>(best, 0), stats.at<int>(best, 1), stats.at<int>(best, 2), stats.at<int>(best, 3));
  // Intensity-weighted centroid over the box grown by 2 px (the glow's rim adds sub-pixel detail).
  const cv::Rect g = (box + cv::Size(4, 4) - cv::Point(2, 2)) & cv::Rect(0, 0, grey.cols, grey.rows);
  double sw = 0, sx = 0, sy = 0;
  for (int y = g.y; y < g.y + g.height; ++y) {
    const uchar* p = grey.ptr<uchar>(y);
    for (int x = g.x; x < g.x + g.width; ++x) {
      const double w = std::max(0, p[x] - threshold / 2);
      sw += w, sx += w * x, sy += w * y;
    }
  }
  if (sw <= 0) return cv::Point2d(cents.at<double>(best, 0), cents.at<double>(best, 1));
  return cv::Point2d(sx / sw, sy / sw);
}

}  // namespace handsight::board

namespace handsight::board {

std::vector<DatasetImage> list_digit_dataset(const std::string& dir) {
  namespace fs = std::filesystem;
  require_dir(dir, "data set");
  std::vector<DatasetImage> out;
  for (int d = 0; d < kDigits; ++d) {
    const fs::path sub = fs::path(dir) / std::to_string(d);
    if (!fs::is_directory(sub)) continue;
    for (const auto& e : fs::directory_iterator(sub)) {
      std::string ext = e.path().extension().string();
      for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (ext != ".jpg" && ext != ".jpeg" && ext != ".png") continue;
      DatasetImage im;
      im.path = e.path().string(), im.digit = d;
      const std::string stem = e.path().stem().string();
      const auto pos = stem.find_first_of("0123456789");
      if (pos != std::string::npos) {
        try {
          im.number = std::stoi(stem.substr(pos));
        } catch (const std::exception&) {
          im.number = -1;
        }
      }
      out.push_back(std::move(im));
    }
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.path < b.path; });
  if (out.empty()) throw InputError("data set '" + dir + "': no images in " + dir + "/0 .. " + dir + "/9");
  return out;
}

bool held_out(const DatasetImage& im, int folds, int fold) {
  if (im.number < 0) return false;
  return (im.number / 100) % folds == fold;
}

std::optional<Region> photo_region(const cv::Mat& bgr, const SkinLut& skin, int min_area) {
  cv::Mat mask, labels, stats, cents;
  skin.classify(bgr, mask);
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, cents, 8, CV_32S);
  int best = -1, area = 0;
  for (int i = 1; i < n; ++i)
    if (stats.at<int>(i, cv::CC_STAT_AREA) > area) best = i, area = stats.at<int>(i, cv::CC_STAT_AREA);
  if (best < 0 || area < min_area) return std::nullopt;
  const cv::Rect box(stats.at<int>(best, 0), stats.at<int>(best, 1), stats.at<int>(best, 2), stats.at<int>(best, 3));
  return make_region(bgr, labels, best, box, area, {cents.at<double>(best, 0), cents.at<double>(best, 1)});
}

}  // namespace handsight::board
