#pragma once
// A progress bar on stderr for long work (files, training, evaluation). Silent when
// stderr is not a terminal unless forced, so logs and CI output stay readable.
#include <chrono>
#include <cstdint>
#include <string>

namespace handsight {

class Progress {
 public:
  /// total < 0: unknown length (shows a counter).
  Progress(std::string label, int64_t total, bool enabled = true);
  ~Progress();
  void update(int64_t done);
  void tick() { update(done_ + 1); }
  void finish();

 private:
  void draw(bool final);
  std::string label_;
  int64_t total_, done_ = 0;
  bool enabled_, finished_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

/// True when stderr is a terminal (progress bars are drawn by default then).
bool stderr_is_terminal();

}  // namespace handsight
