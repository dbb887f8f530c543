// Loopback ports for tests that start real servers.
#pragma once

#include <chrono>
#include <string>

namespace locomem::testing {

/// A TCP port on 127.0.0.1 that was free a moment ago (bound to port 0 and
/// released). Another process may still grab it; callers that start a server
/// on it should retry with a new port when the server fails to bind.
int PickFreePort();

/// "127.0.0.1:<port>".
std::string LoopbackAddress(int port);

/// Polls until a TCP connect to 127.0.0.1:port succeeds or `timeout` (times
/// TestTimeScale(), support/time_scale.h) passes.
bool WaitForPortOpen(int port, std::chrono::milliseconds timeout);

}  // namespace locomem::testing
