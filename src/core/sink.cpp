#include "handsight/core/sink.hpp"

namespace handsight {

void SinkSet::write(const FrameEvents& f) {
  for (auto& s : sinks_) s->write(f);
}
void SinkSet::flush() {
  for (auto& s : sinks_) s->flush();
}
void SinkSet::close() {
  for (auto& s : sinks_) s->close();
}
void SinkSet::abort() {
  for (auto& s : sinks_) s->abort();
}

}  // namespace handsight
