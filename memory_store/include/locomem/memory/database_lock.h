// An exclusive, advisory lock on a database file for the lifetime of the
// store that uses it: one process per database. A second process (or a
// second store in the same process) that opens the same file is refused,
// naming the holder when the system says who it is (/proc/locks).
//
// The lock is flock(2) on the database file itself; SQLite's own locks
// (fcntl byte ranges) are independent of it. The descriptor must stay open
// until SQLite has closed the file: closing any descriptor of a file drops
// the process's fcntl locks on it, so Release() comes after the database
// was closed.
//
// Thread safety: a DatabaseLock is used by one owner.
#pragma once

#include <string>

#include "locomem/status.h"

namespace locomem::memory {

class DatabaseLock {
 public:
  DatabaseLock() = default;
  /// Locks `path` (creating the file when missing). ":memory:" and "" lock
  /// nothing. FAILED_PRECONDITION when another holder has it, naming that
  /// process; UNAVAILABLE when the file cannot be opened.
  static Result<DatabaseLock> Acquire(const std::string& path);
  ~DatabaseLock();
  DatabaseLock(DatabaseLock&& other) noexcept;
  DatabaseLock& operator=(DatabaseLock&& other) noexcept;
  DatabaseLock(const DatabaseLock&) = delete;
  DatabaseLock& operator=(const DatabaseLock&) = delete;

  /// Drops the lock (idempotent).
  void Release();
  [[nodiscard]] bool held() const { return fd_ >= 0; }

 private:
  explicit DatabaseLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace locomem::memory
