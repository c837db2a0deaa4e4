#include "handsight/geometry/disparity.hpp"

#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "handsight/core/error.hpp"

namespace handsight::geometry {

namespace {

int parse_int(const std::string& key, const std::string& v) {
  try {
    size_t used = 0;
    const int x = std::stoi(v, &used);
    if (used != v.size()) throw std::invalid_argument("trailing");
    return x;
  } catch (const std::exception&) {
    throw InputError("disparity parameter '" + key + "': '" + v + "' is not an integer");
  }
}

int sgbm_mode_of(const std::string& m) {
  if (m == "sgbm") return cv::StereoSGBM::MODE_SGBM;
  if (m == "hh") return cv::StereoSGBM::MODE_HH;
  if (m == "3way") return cv::StereoSGBM::MODE_SGBM_3WAY;
  if (m == "hh4") return cv::StereoSGBM::MODE_HH4;
  throw InputError("disparity parameter 'sgbm_mode': '" + m + "' (expected sgbm, hh, 3way or hh4)");
}

}  // namespace

void DisparityParams::set(const std::string& key, const std::string& v) {
  if (key == "algorithm")
    algorithm = v;
  else if (key == "min_disparity")
    min_disparity = parse_int(key, v);
  else if (key == "num_disparities")
    num_disparities = parse_int(key, v);
  else if (key == "block_size")
    block_size = parse_int(key, v);
  else if (key == "p1")
    p1 = parse_int(key, v);
  else if (key == "p2")
    p2 = parse_int(key, v);
  else if (key == "lr_max_diff")
    lr_max_diff = parse_int(key, v);
  else if (key == "pre_filter_cap")
    pre_filter_cap = parse_int(key, v);
  else if (key == "uniqueness")
    uniqueness = parse_int(key, v);
  else if (key == "speckle_window")
    speckle_window = parse_int(key, v);
  else if (key == "speckle_range")
    speckle_range = parse_int(key, v);
  else if (key == "sgbm_mode")
    sgbm_mode = v;
  else if (key == "bm_pre_filter_size")
    bm_pre_filter_size = parse_int(key, v);
  else if (key == "bm_texture_threshold")
    bm_texture_threshold = parse_int(key, v);
  else if (key == "pad_left")
    pad_left = parse_int(key, v) != 0;
  else
    throw InputError(
        "unknown disparity parameter '" + key +
        "' (known: algorithm min_disparity num_disparities block_size p1 p2 lr_max_diff pre_filter_cap "
        "uniqueness speckle_window speckle_range sgbm_mode bm_pre_filter_size bm_texture_threshold pad_left)");
}

void DisparityParams::set_all(const std::map<std::string, std::string>& kv) {
  for (const auto& [k, v] : kv) set(k, v);
  validate();
}

void DisparityParams::validate() const {
  if (algorithm != "sgbm" && algorithm != "bm")
    throw InputError("disparity parameter 'algorithm': '" + algorithm + "' (expected sgbm or bm)");
  if (num_disparities <= 0 || num_disparities % 16 != 0)
    throw InputError("disparity parameter 'num_disparities': " + std::to_string(num_disparities) +
                     " must be a positive multiple of 16");
  if (block_size < 1 || block_size % 2 == 0)
    throw InputError("disparity parameter 'block_size': " + std::to_string(block_size) + " must be odd and positive");
  if (algorithm == "bm" && (block_size < 5 || block_size > 255))
    throw InputError("disparity parameter 'block_size': block matching needs 5..255");
  if (algorithm == "bm" && (bm_pre_filter_size < 5 || bm_pre_filter_size > 255 || bm_pre_filter_size % 2 == 0))
    throw InputError("disparity parameter 'bm_pre_filter_size': must be odd, 5..255");
  if (pre_filter_cap < (algorithm == "bm" ? 1 : 0) || pre_filter_cap > 63)
    throw InputError("disparity parameter 'pre_filter_cap': must be 1..63 (0..63 for sgbm)");
  if (uniqueness < 0) throw InputError("disparity parameter 'uniqueness': must be >= 0");
  if (speckle_window < 0 || speckle_range < 0) throw InputError("disparity parameters 'speckle_*': must be >= 0");
  if (p1 < -1 || p2 < -1 || (p2 >= 0 && p1 >= 0 && p2 < p1))
    throw InputError("disparity parameters 'p1'/'p2': need p1 <= p2 (-1 = automatic)");
  if (algorithm == "sgbm") sgbm_mode_of(sgbm_mode);
}

void DisparityParams::write(cv::FileStorage& fs) const {
  fs << "disparity"
     << "{";
  fs << "algorithm" << algorithm << "min_disparity" << min_disparity << "num_disparities" << num_disparities
     << "block_size" << block_size << "p1" << p1 << "p2" << p2 << "lr_max_diff" << lr_max_diff << "pre_filter_cap"
     << pre_filter_cap << "uniqueness" << uniqueness << "speckle_window" << speckle_window << "speckle_range"
     << speckle_range << "sgbm_mode" << sgbm_mode << "bm_pre_filter_size" << bm_pre_filter_size
     << "bm_texture_threshold" << bm_texture_threshold << "pad_left" << static_cast<int>(pad_left);
  fs << "}";
}

DisparityParams DisparityParams::read(const cv::FileNode& root, const std::string& what) {
  const cv::FileNode n = root["disparity"];
  if (n.empty() || !n.isMap()) throw InputError(what + ": map 'disparity' is missing");
  DisparityParams p;
  for (const auto& child : n) {
    const std::string key = child.name();
    std::string value;
    if (child.isString())
      value = static_cast<std::string>(child);
    else if (child.isInt())
      value = std::to_string(static_cast<int>(child));
    else
      throw InputError(what + ": disparity key '" + key + "' must be a number or a word");
    try {
      p.set(key, value);
    } catch (const InputError& e) {
      throw InputError(what + ": " + e.what());
    }
  }
  try {
    p.validate();
  } catch (const InputError& e) {
    throw InputError(what + ": " + e.what());
  }
  return p;
}

DisparityMatcher::DisparityMatcher(const DisparityParams& p) : params_(p) {
  params_.validate();
  if (p.algorithm == "bm") {
    auto bm = cv::StereoBM::create(p.num_disparities, p.block_size);
    bm->setMinDisparity(p.min_disparity);
    bm->setPreFilterCap(p.pre_filter_cap);
    bm->setPreFilterSize(p.bm_pre_filter_size);
    bm->setTextureThreshold(p.bm_texture_threshold);
    bm->setUniquenessRatio(p.uniqueness);
    bm->setSpeckleWindowSize(p.speckle_window);
    bm->setSpeckleRange(p.speckle_range);
    bm->setDisp12MaxDiff(p.lr_max_diff);
    matcher_ = bm;
  } else {
    matcher_ = cv::StereoSGBM::create(p.min_disparity, p.num_disparities, p.block_size, std::max(p.p1, 0),
                                      std::max(p.p2, 0), p.lr_max_diff, p.pre_filter_cap, p.uniqueness,
                                      p.speckle_window, p.speckle_range, sgbm_mode_of(p.sgbm_mode));
  }
}

void DisparityMatcher::compute(const cv::Mat& left, const cv::Mat& right, cv::Mat& disparity) {
  if (left.empty() || right.empty()) throw InputError("disparity: empty image");
  if (left.size() != right.size() || left.type() != right.type())
    throw InputError("disparity: left and right images differ in size or type");
  const bool bm = params_.algorithm == "bm";
  const cv::Mat* l = &left;
  const cv::Mat* r = &right;
  if (bm && left.channels() != 1) {
    cv::cvtColor(left, left_in_, cv::COLOR_BGR2GRAY);
    cv::cvtColor(right, right_in_, cv::COLOR_BGR2GRAY);
    l = &left_in_;
    r = &right_in_;
  }
  if (!bm && (params_.p1 < 0 || params_.p2 < 0)) {  // automatic penalties for this many channels
    auto sg = matcher_.dynamicCast<cv::StereoSGBM>();
    const int cn = l->channels(), b2 = params_.block_size * params_.block_size;
    if (params_.p1 < 0) sg->setP1(8 * cn * b2);
    if (params_.p2 < 0) sg->setP2(32 * cn * b2);
  }
  const int pad = params_.pad_left ? params_.min_disparity + params_.num_disparities : 0;
  if (pad > 0) {
    cv::copyMakeBorder(*l, left_pad_, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    cv::copyMakeBorder(*r, right_pad_, 0, 0, pad, 0, cv::BORDER_CONSTANT, cv::Scalar::all(0));
    matcher_->compute(left_pad_, right_pad_, raw_padded_);
    raw_ = raw_padded_.colRange(pad, raw_padded_.cols);  // a view: no copy
  } else {
    matcher_->compute(*l, *r, raw_padded_);
    raw_ = raw_padded_;
  }
  // Fixed point (4 fractional bits) -> pixels; OpenCV marks misses with (min - 1) * 16.
  disparity.create(left.size(), CV_32FC1);
  const short invalid_below = static_cast<short>(params_.min_disparity * 16);
  for (int y = 0; y < raw_.rows; ++y) {
    const short* s = raw_.ptr<short>(y);
    float* d = disparity.ptr<float>(y);
    for (int x = 0; x < raw_.cols; ++x) d[x] = s[x] < invalid_below ? -1.f : s[x] * (1.f / 16.f);
  }
}

void reproject_to_3d(const cv::Mat& disparity, const cv::Matx44d& Q, cv::Mat& xyz) {
  CV_Assert(disparity.type() == CV_32FC1);
  xyz.create(disparity.size(), CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    auto* o = xyz.ptr<cv::Vec3f>(y);
    for (int x = 0; x < disparity.cols; ++x) {
      if (!(d[x] > 0)) {
        o[x] = {nan, nan, nan};
        continue;
      }
      const cv::Vec4d h = Q * cv::Vec4d(x, y, d[x], 1.0);
      const double w = 1.0 / h[3];
      o[x] = cv::Vec3f(static_cast<float>(h[0] * w), static_cast<float>(h[1] * w), static_cast<float>(h[2] * w));
    }
  }
}

DisparityScore score_disparity(const cv::Mat& disparity, const cv::Mat& truth) {
  CV_Assert(disparity.type() == CV_32FC1 && truth.type() == CV_32FC1 && disparity.size() == truth.size());
  int64_t known = 0, estimated = 0, bad1 = 0, bad2 = 0;
  for (int y = 0; y < truth.rows; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* d = disparity.ptr<float>(y);
    for (int x = 0; x < truth.cols; ++x) {
      if (!(t[x] > 0)) continue;
      ++known;
      if (!(d[x] >= 0)) continue;
      ++estimated;
      const float e = std::fabs(d[x] - t[x]);
      bad1 += e > 1.f;
      bad2 += e > 2.f;
    }
  }
  DisparityScore s;
  if (known > 0) s.density = static_cast<double>(estimated) / known;
  if (estimated > 0) {
    s.bad1 = static_cast<double>(bad1) / estimated;
    s.bad2 = static_cast<double>(bad2) / estimated;
  }
  return s;
}

cv::Mat colorize_disparity(const cv::Mat& disparity, double max_disparity) {
  cv::Mat u8(disparity.size(), CV_8UC1), out;
  const double s = 255.0 / std::max(1.0, max_disparity);
  for (int y = 0; y < disparity.rows; ++y) {
    const float* d = disparity.ptr<float>(y);
    uchar* o = u8.ptr<uchar>(y);
    for (int x = 0; x < disparity.cols; ++x) o[x] = d[x] < 0 ? 0 : cv::saturate_cast<uchar>(d[x] * s);
  }
  cv::applyColorMap(u8, out, cv::COLORMAP_TURBO);
  out.setTo(cv::Scalar::all(0), u8 == 0);
  return out;
}

}  // namespace handsight::geometry
