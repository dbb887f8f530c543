#include "locomem/memory/database_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <utility>

namespace locomem::memory {
namespace {

// The process holding a flock on the file of `fd`, from /proc/locks; -1 when unknown.
long LockHolder(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return -1;
  char device[64];
  std::snprintf(device, sizeof device, "%02x:%02x:%llu", major(st.st_dev), minor(st.st_dev),
                static_cast<unsigned long long>(st.st_ino));
  std::ifstream in("/proc/locks");
  for (std::string line; std::getline(in, line);) {
    // "1: FLOCK  ADVISORY  WRITE 1234 08:02:5678 0 EOF"
    std::istringstream fields(line);
    std::string index, kind, mode, access, dev;
    long pid = -1;
    if (!(fields >> index >> kind >> mode >> access >> pid >> dev)) continue;
    if (kind == "FLOCK" && dev == device) return pid;
  }
  return -1;
}

// "locomem-memory --config x.yaml" of process `pid` ("" when unreadable).
std::string CommandLine(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::string raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  while (!raw.empty() && raw.back() == '\0') raw.pop_back();
  for (char& c : raw)
    if (c == '\0') c = ' ';
  return raw.substr(0, 200);
}

}  // namespace

Result<DatabaseLock> DatabaseLock::Acquire(const std::string& path) {
  if (path.empty() || path == ":memory:") return DatabaseLock();
  int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  // A read-only file (or directory) is locked through a read-only descriptor.
  if (fd < 0 && (errno == EACCES || errno == EROFS)) fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return Unavailable("cannot open database '" + path + "': " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return DatabaseLock(fd);
  const int err = errno;
  const long holder = err == EWOULDBLOCK ? LockHolder(fd) : -1;
  ::close(fd);
  if (err != EWOULDBLOCK) return Unavailable("cannot lock database '" + path + "': " + std::strerror(err));
  std::string who = "another store";
  if (holder == static_cast<long>(::getpid())) {
    who = "this process (another store has it open)";
  } else if (holder > 0) {
    const std::string cmd = CommandLine(holder);
    who = "process " + std::to_string(holder) + (cmd.empty() ? "" : " (" + cmd + ")");
  }
  return FailedPrecondition("database '" + path + "' is in use by " + who +
                            ": one process per database; stop it or use another path");
}

DatabaseLock::~DatabaseLock() {
  Release();
}

DatabaseLock::DatabaseLock(DatabaseLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

DatabaseLock& DatabaseLock::operator=(DatabaseLock&& other) noexcept {
  if (this != &other) {
    Release();
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

void DatabaseLock::Release() {
  if (fd_ < 0) return;
  ::close(fd_);  // drops the flock
  fd_ = -1;
}

}  // namespace locomem::memory
