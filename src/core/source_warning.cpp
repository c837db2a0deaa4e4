#include "handsight/core/source_warning.hpp"

#include <utility>

namespace handsight {

void SourceWarningBuffer::add(std::string kind, std::string message, int64_t frame) {
  add(SourceWarning{std::move(kind), std::move(message), frame});
}

void SourceWarningBuffer::add(SourceWarning w) {
  if (pending_.size() >= capacity_) {
    ++overflow_;
    return;
  }
  pending_.push_back(std::move(w));
}

void SourceWarningBuffer::take_into(std::vector<SourceWarning>& out) {
  for (auto& w : pending_) out.push_back(std::move(w));
  pending_.clear();
  if (overflow_ > 0) {
    out.push_back({"warnings_lost", std::to_string(overflow_) + " more source warnings were raised while nobody read them (buffer of " +
                                        std::to_string(capacity_) + ")",
                   -1});
    overflow_ = 0;
  }
}

std::vector<SourceWarning> SourceWarningBuffer::take() {
  std::vector<SourceWarning> out;
  take_into(out);
  return out;
}

bool WarningTally::count(const std::string& kind) {
  ++total_;
  const int64_t n = ++by_kind_[kind];
  if (n <= limit_.first) return true;
  return limit_.every > 0 && (n - limit_.first) % limit_.every == 0;
}

int64_t WarningTally::of(const std::string& kind) const {
  const auto it = by_kind_.find(kind);
  return it == by_kind_.end() ? 0 : it->second;
}

}  // namespace handsight
