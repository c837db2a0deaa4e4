#include "handsight/io/video_writer.hpp"

#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "handsight/core/error.hpp"

namespace fs = std::filesystem;

namespace handsight {

struct AnnotatedVideoWriter::Impl {
  fs::path path, tmp;
  double fps;
  cv::VideoWriter writer;
  cv::Size size;
  cv::Mat resized, bgr;
  bool done = false;
};

AnnotatedVideoWriter::AnnotatedVideoWriter(fs::path path, double fps) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  // Keep the extension last so OpenCV picks the container from it.
  impl_->tmp = (path.has_parent_path() ? path.parent_path() : fs::path(".")) /
               (".tmp-" + std::to_string(::getpid()) + "-" + path.filename().string());
  impl_->fps = fps > 0 ? fps : 30;
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw SinkError("video '" + path.string() + "': cannot create folder (" + ec.message() + ")");
}

AnnotatedVideoWriter::~AnnotatedVideoWriter() { abort(); }

void AnnotatedVideoWriter::write(const cv::Mat& img) {
  if (img.empty() || impl_->done) return;
  const cv::Mat* f = &img;
  if (img.channels() == 1) {
    cv::cvtColor(img, impl_->bgr, cv::COLOR_GRAY2BGR);
    f = &impl_->bgr;
  }
  if (!impl_->writer.isOpened()) {
    impl_->size = f->size();
    if (!impl_->writer.open(impl_->tmp.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), impl_->fps, impl_->size,
                            true))
      throw SinkError("video '" + impl_->path.string() + "': cannot be created (codec or folder)");
  }
  if (f->size() != impl_->size) {
    cv::resize(*f, impl_->resized, impl_->size);
    f = &impl_->resized;
  }
  impl_->writer.write(*f);
  ++frames_;
}

void AnnotatedVideoWriter::close() {
  if (impl_->done) return;
  impl_->done = true;
  if (!impl_->writer.isOpened()) return;
  impl_->writer.release();
  std::error_code ec;
  fs::rename(impl_->tmp, impl_->path, ec);
  if (ec) throw SinkError("video '" + impl_->path.string() + "': " + ec.message());
}

void AnnotatedVideoWriter::abort() {
  if (impl_->done) return;
  impl_->done = true;
  if (impl_->writer.isOpened()) impl_->writer.release();
  std::error_code ec;
  fs::remove(impl_->tmp, ec);
}

}  // namespace handsight
