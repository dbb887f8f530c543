// Launching the project's real binaries from integration tests.
//
// A ChildProcess owns one child: started with fork/execve (argv + extra
// environment), stdout and stderr appended to a log file, stopped with
// SIGTERM (graceful) or SIGKILL (crash simulation). The destructor kills a
// still-running child, so a failing test never leaks servers.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace locomem::testing {

/// Path of a binary built in this tree, e.g. BinaryPath("services/memory/locomem-memory").
std::string BinaryPath(const std::string& relative);

class ChildProcess {
 public:
  struct Options {
    std::string path;                        ///< executable
    std::vector<std::string> args;           ///< argv[1..]
    std::map<std::string, std::string> env;  ///< added to (overriding) the test's environment
    std::string log_file;                    ///< stdout+stderr go here (appended); empty = /dev/null
    /// When set, stdout goes here (appended) and only stderr to log_file:
    /// for checking that machine-readable output is clean.
    std::string stdout_file;
    /// RLIMIT_FSIZE of the child in bytes (a full disk without root): SIGXFSZ
    /// is ignored in the child, so a write past the limit fails with EFBIG.
    std::optional<std::uint64_t> max_file_size;
    /// Run the child as this uid/gid (setgid + setuid before exec; needs root).
    /// Lets tests running as root see file permissions enforced.
    std::optional<uid_t> uid;
    std::optional<gid_t> gid;

    /// A command line and its log file; the other options keep their defaults.
    static Options Command(std::string path, std::vector<std::string> args, std::string log_file = "") {
      Options o;
      o.path = std::move(path);
      o.args = std::move(args);
      o.log_file = std::move(log_file);
      return o;
    }
  };

  /// Starts the child; nullptr (with a message in *error) when fork/exec fails.
  static std::unique_ptr<ChildProcess> Start(const Options& options, std::string* error = nullptr);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  /// Sends `signal` (e.g. SIGSTOP / SIGCONT) to the child; false when it is gone.
  bool Signal(int signal);
  /// True while the child has not exited (reaps it when it has).
  bool Running();
  /// Sends SIGTERM and waits up to `timeout`; returns the exit status (see Wait).
  std::optional<int> Terminate(std::chrono::milliseconds timeout = std::chrono::seconds(20));
  /// Sends SIGKILL and reaps the child.
  void Kill();
  /// Waits up to `timeout` for exit. Returns the exit code, or 128 + signal
  /// number when killed by a signal; nullopt on timeout.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  /// Contents of the log file (for failure messages).
  std::string Log() const;

 private:
  ChildProcess(pid_t pid, std::string log_file) : pid_(pid), log_file_(std::move(log_file)) {}
  pid_t pid_;
  std::string log_file_;
  std::optional<int> exit_status_;
};

/// What a finished child printed (RunToExit).
struct ChildRun {
  int code = -1;    ///< exit code (128 + signal), -1 when it did not start or timed out
  std::string out;  ///< its stdout
  std::string err;  ///< its stderr
};

/// Runs `options` (its stdout_file and log_file are set to `base` + ".out" /
/// ".err") and waits up to `timeout` for it to exit; a start failure is an
/// ADD_FAILURE of the current test.
ChildRun RunToExit(ChildProcess::Options options, const std::string& base, std::chrono::milliseconds timeout);

/// The whole contents of a file ("" when it cannot be read).
std::string ReadTextFile(const std::string& path);

/// Polls a grpc.health.v1 Check on `address` (service "" = overall) until it
/// answers SERVING or `timeout` passes.
bool WaitForGrpcServing(const std::string& address, std::chrono::milliseconds timeout,
                        const std::string& service = "");

/// Polls `condition` every 20 ms until true or `timeout` times
/// TestTimeScale() passes (support/time_scale.h: longer under sanitizers).
/// WaitForGrpcServing and WaitForPortOpen scale their timeouts the same way.
template <typename F>
bool WaitUntil(F&& condition, std::chrono::milliseconds timeout);

}  // namespace locomem::testing

#include <thread>

#include "support/time_scale.h"

template <typename F>
bool locomem::testing::WaitUntil(F&& condition, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + Scaled(timeout);
  while (true) {
    if (condition()) return true;
    if (std::chrono::steady_clock::now() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
