// Sources that read files: video:PATH, images:DIR, depth:DIR.
#include "handsight/io/file_sources.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "handsight/core/error.hpp"
#include "handsight/core/fs.hpp"

namespace fs = std::filesystem;

namespace handsight {
namespace {

bool has_image_extension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), ::tolower);
  return e == ".png" || e == ".jpg" || e == ".jpeg" || e == ".bmp" || e == ".tif" || e == ".tiff" || e == ".ppm" ||
         e == ".pgm" || e == ".webp";
}

std::vector<fs::path> sorted_images(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && has_image_extension(entry.path())) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

class VideoSource final : public Source {
 public:
  explicit VideoSource(const SourceSpec& spec) : spec_(spec) {
    require_file(spec.arg, "video");
    // FFmpeg, then GStreamer: the backends that read files. CAP_ANY also asked libgphoto2 to
    // look for cameras on USB for every file it could not open (slow, and it leaked its device
    // lists: LeakSanitizer in check-sanitize).
    const bool opened = cap_.open(spec.arg, cv::CAP_FFMPEG) || cap_.open(spec.arg, cv::CAP_GSTREAMER);
    if (!opened || !cap_.isOpened())
      throw SourceError("video '" + spec.arg + "': cannot be decoded (not a video, or corrupt)");
    fps_ = cap_.get(cv::CAP_PROP_FPS);
    if (!(fps_ > 0 && fps_ < 1000)) fps_ = 30;
    count_ = static_cast<int64_t>(cap_.get(cv::CAP_PROP_FRAME_COUNT));
    size_ = {static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_WIDTH)),
             static_cast<int>(cap_.get(cv::CAP_PROP_FRAME_HEIGHT))};
  }
  bool read(Frame& out) override {
    if (ended_) return false;
    cv::Mat img;
    std::string why;
    try {
      if (!cap_.read(img)) img.release();
    } catch (const cv::Exception& e) {  // a decoder failing on a corrupt packet
      img.release();
      why = std::string(": ") + e.what();
    }
    if (img.empty()) {
      if (index_ == 0) throw SourceError("video '" + spec_.arg + "': no frame could be decoded" + why);
      ended_ = true;
      // The container said how long it is: ending well short of that is a truncated or
      // corrupt file, not the end. A frame or 1 % short is the slack of estimated lengths.
      const int64_t missing = count_ - index_;
      if (count_ > 0 && missing > std::max<int64_t>(1, count_ / 100))
        warnings_.add("video_truncated",
                      fmt::format("video '{}': frame {} of {} could not be decoded (truncated or corrupt){}; the "
                                  "stream ends here with the {} frames before it",
                                  spec_.arg, index_, count_, why, index_),
                      index_);
      return false;
    }
    out = Frame{};
    out.kind = FrameKind::Color;
    out.index = index_;
    out.timestamp = index_ / fps_;
    out.color = img.channels() == 3 ? img : to_bgr(img);
    ++index_;
    return true;
  }
  SourceInfo info() const override {
    return {spec_.arg.empty() ? "" : "video:" + spec_.arg,
            "video",
            size_,
            fps_,
            false,
            count_ > 0 ? count_ : -1,
            "video file",
            {}};
  }
  std::vector<SourceWarning> take_warnings() override { return warnings_.take(); }

 private:
  static cv::Mat to_bgr(const cv::Mat& m);
  SourceSpec spec_;
  SourceWarningBuffer warnings_;
  bool ended_ = false;
  cv::VideoCapture cap_;
  double fps_ = 30;
  int64_t count_ = -1, index_ = 0;
  cv::Size size_;
};

cv::Mat VideoSource::to_bgr(const cv::Mat& m) {
  cv::Mat out;
  cv::cvtColor(m, out, m.channels() == 1 ? cv::COLOR_GRAY2BGR : cv::COLOR_BGRA2BGR);
  return out;
}

class ImagesSource final : public Source {
 public:
  explicit ImagesSource(const SourceSpec& spec) : spec_(spec) {
    require_dir(spec.arg, "image folder");
    files_ = sorted_images(spec.arg);
    if (files_.empty()) throw SourceError("image folder '" + spec.arg + "': holds no image files");
    fps_ = spec.option_number("fps", 30);
    if (fps_ <= 0) throw InputError("images: fps must be positive");
    const cv::Mat first = cv::imread(files_[0].string(), cv::IMREAD_COLOR);
    if (first.empty()) throw SourceError("image '" + files_[0].string() + "': cannot be decoded (corrupt?)");
    size_ = first.size();
  }
  bool read(Frame& out) override {
    cv::Mat img;
    for (;;) {  // a corrupt image after the first is skipped with a warning
      if (index_ >= static_cast<int64_t>(files_.size())) return false;
      const auto& f = files_[index_];
      img = cv::imread(f.string(), cv::IMREAD_COLOR);
      if (!img.empty()) break;
      if (index_ == 0) throw SourceError("image '" + f.string() + "': cannot be decoded (corrupt?)");
      warnings_.add("image_corrupt", "image '" + f.string() + "': cannot be decoded (corrupt?); skipped", index_);
      ++index_;
    }
    out = Frame{};
    out.kind = FrameKind::Color;
    out.index = index_;
    out.timestamp = index_ / fps_;
    out.color = img;
    ++index_;
    return true;
  }
  SourceInfo info() const override {
    return {"images:" + spec_.arg,
            "images",
            size_,
            fps_,
            false,
            static_cast<int64_t>(files_.size()),
            std::to_string(files_.size()) + " images",
            {}};
  }
  std::vector<SourceWarning> take_warnings() override { return warnings_.take(); }

 private:
  SourceSpec spec_;
  SourceWarningBuffer warnings_;
  std::vector<fs::path> files_;
  double fps_;
  int64_t index_ = 0;
  cv::Size size_;
};

/// depth:DIR — 16-bit PNG depth maps in millimetres (0 = no reading). Files whose name
/// contains "depth" are depth maps; the registered colour image, when present, has the
/// same name with "depth" replaced by "color" (.png or .jpg). If no name contains
/// "depth", every PNG in DIR is a depth map.
class DepthSource final : public Source {
 public:
  explicit DepthSource(const SourceSpec& spec) : spec_(spec) {
    require_dir(spec.arg, "depth folder");
    const std::string format = spec.option("format", "png");
    if (format != "png" && format != "text")
      throw InputError("depth: format must be png or text, got '" + format + "'");
    text_ = format == "text";
    const char* ext = text_ ? ".txt" : ".png";
    std::vector<fs::path> all, named;
    if (text_) {
      for (const auto& e : fs::directory_iterator(spec.arg))
        if (e.is_regular_file() && e.path().extension() == ".txt") all.push_back(e.path());
      std::sort(all.begin(), all.end());
    } else {
      all = sorted_images(spec.arg);
    }
    for (const auto& p : all)
      if (p.extension() == ext && p.filename().string().find("depth") != std::string::npos) named.push_back(p);
    if (named.empty())
      for (const auto& p : all)
        if (p.extension() == ext) named.push_back(p);
    files_ = named;
    if (files_.empty())
      throw SourceError("depth folder '" + spec.arg + "': holds no " +
                        (text_ ? "text depth maps (*.txt)" : "PNG depth maps"));
    fps_ = spec.option_number("fps", 30);
    if (fps_ <= 0) throw InputError("depth: fps must be positive");
    number_files();
  }
  /// A missing number in the files' numbering (a gap) or a file that cannot be read after
  /// the first is a warning and skipped; the frame index and time step over the gap.
  bool read(Frame& out) override {
    for (;;) {
      if (pos_ >= files_.size()) return false;
      if (numbered_ && pos_ > 0) {
        const int64_t step = numbers_[pos_] - numbers_[pos_ - 1];
        if (step > 1 && gap_checked_ != pos_) {
          warnings_.add("depth_frame_missing",
                        fmt::format("depth folder '{}': {} frame{} missing before '{}' (numbers {} to {})", spec_.arg,
                                    step - 1, step == 2 ? "" : "s", files_[pos_].filename().string(),
                                    numbers_[pos_ - 1] + 1, numbers_[pos_] - 1),
                        static_cast<int64_t>(pos_) + missing_);
          missing_ += step - 1;
        }
        gap_checked_ = pos_;
      }
      const int64_t index = static_cast<int64_t>(pos_) + missing_;
      try {
        out = load(files_[pos_], index);  // `out` untouched by a frame that fails
      } catch (const SourceError& e) {
        if (pos_ == 0) throw;  // a folder whose first frame is bad is the wrong folder
        warnings_.add("depth_frame_corrupt", std::string(e.what()) + "; skipped", index);
        ++pos_;
        continue;
      }
      ++pos_;
      return true;
    }
  }
  std::vector<SourceWarning> take_warnings() override { return warnings_.take(); }
  /// Depth map `f` (and its colour image) as frame `index`; throws SourceError.
  Frame load(const fs::path& f, int64_t index) const {
    cv::Mat d;
    if (text_) {
      try {
        d = parse_depth_text(read_file(f), f.string());
      } catch (const InputError& e) {
        throw SourceError(e.what());
      }
    } else {
      d = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
      if (d.empty()) throw SourceError("depth map '" + f.string() + "': cannot be decoded (corrupt?)");
      if (d.type() != CV_16UC1)
        throw SourceError("depth map '" + f.string() + "': expected a 16-bit single-channel PNG (mm)");
    }
    Frame out;
    out.kind = FrameKind::Depth;
    out.index = index;
    out.timestamp = static_cast<double>(index) / fps_;
    out.depth = d;
    std::string name = f.filename().string();
    const auto pos = name.find("depth");
    if (pos != std::string::npos) {
      const std::string stem = name.substr(0, pos) + "color" + name.substr(pos + 5);
      for (const char* ext : {".png", ".jpg"}) {
        fs::path c = f.parent_path() / fs::path(stem).replace_extension(ext);
        if (fs::exists(c)) {
          out.color = cv::imread(c.string(), cv::IMREAD_COLOR);
          if (out.color.empty()) throw SourceError("colour image '" + c.string() + "': cannot be decoded");
          if (out.color.size() != d.size())
            throw SourceError("colour image '" + c.string() + "': size differs from its depth map");
          break;
        }
      }
    }
    return out;
  }
  SourceInfo info() const override {
    return {"depth:" + spec_.arg,
            "depth",
            {},
            fps_,
            false,
            static_cast<int64_t>(files_.size()),
            std::to_string(files_.size()) + " depth maps",
            {}};
  }

 private:
  /// Finds the files' frame numbers (the last run of digits in each name). Gaps are looked
  /// for only when every name has one, they increase, and the commonest step is 1: names
  /// carrying a timestamp in ms would otherwise be one long gap.
  void number_files() {
    std::vector<int64_t> n;
    for (const auto& f : files_) {
      const std::string stem = f.stem().string();
      const auto last = stem.find_last_of("0123456789");
      if (last == std::string::npos) return;
      auto first = stem.find_last_not_of("0123456789", last);
      first = first == std::string::npos ? 0 : first + 1;
      if (last - first + 1 > 15) return;  // not a frame number
      n.push_back(std::stoll(stem.substr(first, last - first + 1)));
    }
    std::map<int64_t, size_t> steps;
    for (size_t i = 1; i < n.size(); ++i) {
      if (n[i] <= n[i - 1]) return;
      ++steps[n[i] - n[i - 1]];
    }
    if (steps.empty()) return;
    const auto common = std::max_element(steps.begin(), steps.end(), [](auto& a, auto& b) { return a.second < b.second; });
    if (common->first != 1) return;
    numbers_ = std::move(n);
    numbered_ = true;
  }

  SourceSpec spec_;
  std::vector<fs::path> files_;
  std::vector<int64_t> numbers_;  ///< frame number of each file, when numbered_
  bool numbered_ = false;
  double fps_;
  size_t pos_ = 0;           ///< next file to read
  size_t gap_checked_ = 0;   ///< the file whose gap before it has been looked at
  int64_t missing_ = 0;      ///< frames missing from the numbering so far
  bool text_ = false;
  SourceWarningBuffer warnings_;
};

}  // namespace

cv::Mat parse_depth_text(const std::string& text, const std::string& origin) {
  // Seed 004 Fig. 14: lines are rows (height), values split by commas are columns (width), mm.
  std::vector<uint16_t> values;
  int cols = -1, rows = 0;
  size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string l = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    if (l.find_first_not_of(" \t,") == std::string::npos) continue;  // blank line
    int n = 0;
    size_t p = 0;
    while (p <= l.size()) {
      size_t q = l.find(',', p);
      if (q == std::string::npos) q = l.size();
      std::string tok = l.substr(p, q - p);
      const size_t a = tok.find_first_not_of(" \t"), b = tok.find_last_not_of(" \t");
      tok = a == std::string::npos ? "" : tok.substr(a, b - a + 1);
      if (tok.empty() && q == l.size() && n > 0) break;  // a trailing comma
      char* e = nullptr;
      const double v = std::strtod(tok.c_str(), &e);
      if (tok.empty() || *e != '\0' || !(v >= 0 && v <= 65535))
        throw InputError("depth text '" + origin + "' line " + std::to_string(line) + " value " + std::to_string(n + 1) +
                         ": '" + tok + "' is not a depth in mm (0-65535)");
      values.push_back(static_cast<uint16_t>(std::lround(v)));
      ++n;
      p = q + 1;
    }
    if (cols < 0) cols = n;
    if (n != cols)
      throw InputError("depth text '" + origin + "' line " + std::to_string(line) + ": " + std::to_string(n) +
                       " values, the first row has " + std::to_string(cols));
    ++rows;
  }
  if (rows == 0 || cols <= 0) throw InputError("depth text '" + origin + "': holds no depth values");
  return cv::Mat(rows, cols, CV_16UC1, values.data()).clone();
}

std::unique_ptr<Source> open_video_source(const SourceSpec& s) { return std::make_unique<VideoSource>(s); }
std::unique_ptr<Source> open_images_source(const SourceSpec& s) { return std::make_unique<ImagesSource>(s); }
std::unique_ptr<Source> open_depth_source(const SourceSpec& s) { return std::make_unique<DepthSource>(s); }

}  // namespace handsight
