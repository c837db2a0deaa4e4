#pragma once
// Lines that clients send back on a `--events tcp:PORT` connection (the glove's "dedicated
// haptic control channel", seed 000 §3.6). An app installs one handler before the sinks are
// opened; every tcp sink opened afterwards passes each received line to it and sends the
// returned reply (if not empty) back to that client only. Thread safety: the handler runs on
// the TCP server's thread.
#include <functional>
#include <string>

namespace handsight {

using TcpControlHandler = std::function<std::string(const std::string& line)>;

/// Installs (or, with an empty function, removes) the handler for tcp sinks opened later.
void set_tcp_control_handler(TcpControlHandler handler);
/// The handler currently installed (empty when none).
TcpControlHandler tcp_control_handler();

}  // namespace handsight
