// A virtual absolute pointer through Linux uinput, made with libevdev: ABS_X/ABS_Y over the given
// range, BTN_LEFT/RIGHT/MIDDLE and BTN_TOUCH (sent with the left button). udev classes a device
// with absolute axes and mouse buttons as an absolute mouse (like a VM's tablet), so the desktop
// maps the range onto the whole screen. Each action is one SYN_REPORT, so a press lands after the
// move that precedes it.
#include <fcntl.h>
#include <libevdev/libevdev-uinput.h>
#include <libevdev/libevdev.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "handsight/core/error.hpp"
#include "handsight/output/pointer.hpp"

namespace handsight {
namespace {

std::string open_hint(int err) {
  if (err == ENOENT || err == ENODEV) return " (load the module: sudo modprobe uinput)";
  if (err == EACCES || err == EPERM)
    return " (needs write access: run as root or add a udev rule giving your group access, see docs/outputs.md)";
  return "";
}

class UinputPointer final : public PointerBackend {
 public:
  UinputPointer(cv::Size range, const std::string& path) : range_(range), path_(path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    if (fd_ < 0) {
      const int err = errno;
      throw SinkError("mouse 'uinput': cannot open " + path + ": " + std::strerror(err) + open_hint(err));
    }
    dev_ = libevdev_new();
    libevdev_set_name(dev_, "Handsight pointer");
    libevdev_set_id_bustype(dev_, BUS_VIRTUAL);
    libevdev_set_id_vendor(dev_, 0x1209);  // pid.codes' open-source vendor id
    libevdev_set_id_product(dev_, 0x4853);
    input_absinfo ax{};
    ax.maximum = range.width - 1;
    libevdev_enable_event_code(dev_, EV_ABS, ABS_X, &ax);
    input_absinfo ay{};
    ay.maximum = range.height - 1;
    libevdev_enable_event_code(dev_, EV_ABS, ABS_Y, &ay);
    for (unsigned code : {BTN_LEFT, BTN_RIGHT, BTN_MIDDLE, BTN_TOUCH})
      libevdev_enable_event_code(dev_, EV_KEY, code, nullptr);
    libevdev_enable_event_code(dev_, EV_SYN, SYN_REPORT, nullptr);
    const int rc = libevdev_uinput_create_from_device(dev_, fd_, &uidev_);
    if (rc < 0) {
      libevdev_free(dev_);
      ::close(fd_);
      throw SinkError("mouse 'uinput': cannot create a device through " + path + ": " + std::strerror(-rc) +
                      open_hint(-rc));
    }
    const char* node = libevdev_uinput_get_devnode(uidev_);
    node_ = node ? node : path;
  }
  ~UinputPointer() override {
    libevdev_uinput_destroy(uidev_);
    libevdev_free(dev_);
    ::close(fd_);
  }
  cv::Size size() const override { return range_; }
  void move_to(int x, int y) override {
    emit(EV_ABS, ABS_X, x);
    emit(EV_ABS, ABS_Y, y);
    emit(EV_SYN, SYN_REPORT, 0);
  }
  void press(PointerButton b) override { button(b, 1); }
  void release(PointerButton b) override { button(b, 0); }
  std::string describe() const override { return "uinput " + node_; }

 private:
  void button(PointerButton b, int value) {
    const unsigned code = b == PointerButton::Left ? BTN_LEFT : b == PointerButton::Right ? BTN_RIGHT : BTN_MIDDLE;
    emit(EV_KEY, code, value);
    if (b == PointerButton::Left) emit(EV_KEY, BTN_TOUCH, value);
    emit(EV_SYN, SYN_REPORT, 0);
  }
  void emit(unsigned type, unsigned code, int value) {
    const int rc = libevdev_uinput_write_event(uidev_, type, code, value);
    if (rc < 0) throw SinkError("mouse 'uinput': write to " + node_ + " failed: " + std::strerror(-rc));
  }

  cv::Size range_;
  std::string path_, node_;
  int fd_ = -1;
  libevdev* dev_ = nullptr;
  libevdev_uinput* uidev_ = nullptr;
};

}  // namespace

std::unique_ptr<PointerBackend> make_uinput_pointer(cv::Size range, const std::string& uinput_path) {
  if (range.width < 2 || range.height < 2)
    throw InputError("mouse 'uinput': the axis range must be at least 2x2, got " + std::to_string(range.width) + "x" +
                     std::to_string(range.height));
  return std::make_unique<UinputPointer>(range, uinput_path);
}

}  // namespace handsight
