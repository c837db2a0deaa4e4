#pragma once
// Loopback TCP for the tests that talk to a running `handsight` (events, control channel).

namespace handsight::testing {

/// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0, then closed).
int free_port();

/// Connects to 127.0.0.1:`port`, retrying `tries` times `delay_ms` apart while the program
/// under test starts its server; the connected socket, or -1.
int connect_local(int port, int tries = 400, int delay_ms = 10);

}  // namespace handsight::testing
