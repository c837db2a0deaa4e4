#pragma once
// An Xvfb server for the tests that drive the real pointer (tests/output, tests/desk, tests/board).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>

#include <X11/Xlib.h>

namespace handsight::testing {

/// An Xvfb server, 1024x768, killed at the end. Xvfb picks a free display number itself and
/// writes it to a pipe (-displayfd), so tests running in parallel never share one.
class Xvfb {
 public:
  Xvfb() {
    int fds[2];
    if (::pipe(fds) != 0) return;
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::close(fds[0]);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::dup2(null, 2);
      const std::string fd = std::to_string(fds[1]);
      ::execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1024x768x24", "-nolisten", "tcp", nullptr);
      ::_exit(127);
    }
    ::close(fds[1]);
    // Bounded wait for "N\n"; end of file means it did not start.
    std::string number;
    for (int i = 0; i < 100 && pid > 0; ++i) {
      pollfd p{fds[0], POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char c;
      if (::read(fds[0], &c, 1) != 1) break;
      if (c == '\n') {
        pid_ = pid;
        display_ = ":" + number;
        break;
      }
      number += c;
    }
    ::close(fds[0]);
    if (pid_ <= 0) stop(pid);
  }
  ~Xvfb() { stop(pid_); }
  bool running() const { return pid_ > 0; }
  const std::string& display() const { return display_; }
  /// Kills the server now (the sink must notice, not exit).
  void kill() {
    stop(pid_);
    pid_ = -1;
  }

 private:
  static void stop(pid_t pid) {
    if (pid <= 0) return;
    ::kill(pid, SIGTERM);
    int st = 0;
    for (int i = 0; i < 250 && ::waitpid(pid, &st, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (::waitpid(pid, &st, WNOHANG) == 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
    }
  }
  pid_t pid_ = -1;
  std::string display_;
};

/// A client of the server that receives the root window's button presses and releases (read
/// them with XCheckMaskEvent); null when it cannot connect. Close it with XCloseDisplay.
inline Display* open_button_watcher(const Xvfb& x) {
  Display* d = XOpenDisplay(x.display().c_str());
  if (!d) return nullptr;
  XSelectInput(d, DefaultRootWindow(d), ButtonPressMask | ButtonReleaseMask);
  XSync(d, False);
  return d;
}

inline bool have_xvfb() { return std::system("command -v Xvfb >/dev/null 2>&1") == 0; }

}  // namespace handsight::testing
