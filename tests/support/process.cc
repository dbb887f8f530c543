#include "support/process.h"

#include <fcntl.h>
#include <grp.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "grpc/health/v1/health.grpc.pb.h"

extern char** environ;

namespace locomem::testing {

std::string BinaryPath(const std::string& relative) {
  return std::string(LOCOMEM_BINARY_DIR) + "/" + relative;
}

std::unique_ptr<ChildProcess> ChildProcess::Start(const Options& options, std::string* error) {
  // Build argv/envp before fork: only async-signal-safe calls in the child.
  std::vector<std::string> argv_s{options.path};
  argv_s.insert(argv_s.end(), options.args.begin(), options.args.end());
  std::map<std::string, std::string> env;
  for (char** e = environ; *e != nullptr; ++e) {
    std::string kv(*e);
    const auto eq = kv.find('=');
    if (eq != std::string::npos) env[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  for (const auto& [k, v] : options.env) env[k] = v;
  std::vector<std::string> env_s;
  for (const auto& [k, v] : env) env_s.push_back(k + "=" + v);
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (auto& s : env_s) envp.push_back(s.data());
  envp.push_back(nullptr);

  const std::string log = options.log_file.empty() ? "/dev/null" : options.log_file;
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (error) *error = "cannot open log file " + log + ": " + std::strerror(errno);
    return nullptr;
  }
  int out_fd = -1;
  if (!options.stdout_file.empty()) {
    out_fd = ::open(options.stdout_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (out_fd < 0) {
      ::close(fd);
      if (error) *error = "cannot open stdout file " + options.stdout_file + ": " + std::strerror(errno);
      return nullptr;
    }
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    if (out_fd >= 0) ::close(out_fd);
    if (error) *error = std::string("fork failed: ") + std::strerror(errno);
    return nullptr;
  }
  if (pid == 0) {
    ::dup2(out_fd >= 0 ? out_fd : fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    if (options.max_file_size) {
      ::signal(SIGXFSZ, SIG_IGN);  // kept across execve: write() returns EFBIG instead of killing
      const rlimit lim{static_cast<rlim_t>(*options.max_file_size),
                       static_cast<rlim_t>(*options.max_file_size)};
      if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(126);
    }
    if (options.uid && ::setgroups(0, nullptr) != 0) ::_exit(126);
    if (options.gid && ::setgid(*options.gid) != 0) ::_exit(126);
    if (options.uid && ::setuid(*options.uid) != 0) ::_exit(126);
    ::execve(argv[0], argv.data(), envp.data());
    const char msg[] = "execve failed\n";
    (void)!::write(STDERR_FILENO, msg, sizeof(msg) - 1);
    ::_exit(127);
  }
  ::close(fd);
  if (out_fd >= 0) ::close(out_fd);
  return std::unique_ptr<ChildProcess>(new ChildProcess(pid, options.log_file));
}

ChildProcess::~ChildProcess() {
  if (Running()) Kill();
}

bool ChildProcess::Running() {
  if (exit_status_) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == 0) return true;
  if (r == pid_) {
    exit_status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  } else {
    exit_status_ = -1;
  }
  return false;
}

std::optional<int> ChildProcess::Wait(std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (Running()) {
    if (std::chrono::steady_clock::now() >= until) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return exit_status_;
}

std::optional<int> ChildProcess::Terminate(std::chrono::milliseconds timeout) {
  if (Running()) ::kill(pid_, SIGTERM);
  return Wait(timeout);
}

bool ChildProcess::Signal(int signal) {
  return Running() && ::kill(pid_, signal) == 0;
}

void ChildProcess::Kill() {
  if (!Running()) return;
  ::kill(pid_, SIGKILL);
  (void)Wait(std::chrono::seconds(30));
}

std::string ChildProcess::Log() const {
  if (log_file_.empty()) return {};
  std::ifstream in(log_file_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool WaitForGrpcServing(const std::string& address, std::chrono::milliseconds timeout,
                        const std::string& service) {
  return WaitUntil(
      [&] {
        // A fresh channel per attempt: a channel that failed to connect backs
        // off for seconds before retrying, which would slow every start-up.
        grpc::ChannelArguments args;
        args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
        auto channel = grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args);
        auto stub = grpc::health::v1::Health::NewStub(channel);
        grpc::ClientContext ctx;
        ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(500));
        grpc::health::v1::HealthCheckRequest req;
        req.set_service(service);
        grpc::health::v1::HealthCheckResponse resp;
        const grpc::Status s = stub->Check(&ctx, req, &resp);
        return s.ok() && resp.status() == grpc::health::v1::HealthCheckResponse::SERVING;
      },
      timeout);
}

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

ChildRun RunToExit(ChildProcess::Options options, const std::string& base,
                   std::chrono::milliseconds timeout) {
  options.stdout_file = base + ".out";
  options.log_file = base + ".err";
  std::string error;
  auto child = ChildProcess::Start(options, &error);
  ChildRun run;
  if (!child) {
    ADD_FAILURE() << error;
    return run;
  }
  run.code = child->Wait(timeout).value_or(-1);
  run.out = ReadTextFile(options.stdout_file);
  run.err = ReadTextFile(options.log_file);
  return run;
}

}  // namespace locomem::testing
