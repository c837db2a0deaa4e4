#include "handsight/core/control.hpp"

#include "handsight/core/error.hpp"

namespace handsight {

void ControlChannel::add_handler(const std::string& name, Handler handler) {
  std::lock_guard<std::mutex> lock(mutex_);
  handlers_[name] = std::move(handler);
}

std::vector<std::string> ControlChannel::commands() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> out;
  for (const auto& [name, h] : handlers_) out.push_back(name);
  return out;
}

std::string ControlChannel::handle(const std::string& line) {
  auto fail = [](const std::string& why, const char* ack = nullptr) {
    nlohmann::json r = {{"ok", false}, {"error", why}};
    if (ack) r["ack"] = ack;
    return r.dump();
  };
  nlohmann::json cmd;
  try {
    cmd = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception&) {
    return fail("command is not JSON (expected one JSON object per line)");
  }
  if (!cmd.is_object()) return fail("command must be a JSON object");
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = cmd.begin(); it != cmd.end(); ++it) {
    auto h = handlers_.find(it.key());
    if (h == handlers_.end()) continue;
    try {
      return h->second(cmd, line).dump();
    } catch (const std::exception& e) {
      return fail(e.what(), h->first.c_str());
    }
  }
  std::string known;
  for (const auto& [name, h] : handlers_) known += (known.empty() ? "" : ", ") + name;
  return fail(known.empty() ? "this app takes no commands" : "unknown command (this app handles: " + known + ")");
}

}  // namespace handsight
