// A real PostgreSQL 15 for tests: `initdb` + `pg_ctl` from
// /usr/lib/postgresql/15/bin (LOCOMEM_PG_BIN overrides) into a temporary
// directory, on a free loopback port, as an unprivileged user (PostgreSQL
// refuses root: a test running as root creates and uses the system user
// `locomem-test`), trust authentication on 127.0.0.1 only. Stopped (pg_ctl
// stop -m fast) and removed by the destructor.
//
// Tests using it derive from PostgresTest: one server per test process,
// started by the first test; a test skips only when the binaries are absent,
// saying so, and fails instead under CI (support/installed.h).
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

namespace locomem::testing {

class PostgresServer {
 public:
  /// The directory of initdb / pg_ctl / postgres.
  static std::string BinDir();
  /// Empty when the binaries are present; otherwise why they are not.
  static std::string MissingReason();
  /// Starts a fresh cluster; nullptr with the reason (and the server log) in *error.
  static std::unique_ptr<PostgresServer> Start(std::string* error);
  ~PostgresServer();
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  int port() const { return port_; }
  const std::string& user() const { return user_; }
  /// libpq DSN of database `db` on this server.
  std::string Dsn(const std::string& db = "postgres") const;
  /// Creates a fresh database (db_<n>) and returns its DSN; empty with *error on failure.
  std::string CreateDatabase(std::string* error);
  /// Runs one SQL statement (no parameters) on `dsn` through libpq; false with *error.
  static bool Execute(const std::string& dsn, const std::string& sql, std::string* error);
  /// Stops (fast) and starts the same cluster again on the same port.
  bool Restart(std::string* error);
  /// Stops the server (fast shutdown) until Resume().
  bool Halt(std::string* error);
  /// Starts the halted server again on the same port.
  bool Resume(std::string* error) { return StartServer(error); }
  /// The server log (for failure messages).
  std::string Log() const;
  /// Turns TLS on with `cert_file`/`key_file` (PEM, copied into the data
  /// directory) and creates the login role `role` with `password`, which may
  /// connect over TLS with the password only (hostssl + scram-sha-256; a
  /// non-TLS connection of that role is rejected), owning a fresh database
  /// `database`. The test superuser keeps its trusted access. Restarts the
  /// server; false with *error on failure.
  bool EnableTls(const std::string& cert_file, const std::string& key_file, const std::string& role,
                 const std::string& password, const std::string& database, std::string* error);
  /// DSN of `database` as `role` on host name `host` (TLS keywords are the caller's).
  std::string DsnFor(const std::string& host, const std::string& role, const std::string& database) const;

 private:
  PostgresServer() = default;
  bool RunTool(const std::string& tool, const std::vector<std::string>& args, std::string* error);
  bool StartServer(std::string* error);

  std::string dir_;  // temp dir: data/, server.log, tool.log
  std::string user_;
  int port_ = 0;
  int uid_ = -1;
  int gid_ = -1;
  int databases_ = 0;
  bool running_ = false;
  std::string extra_options_;  // more `-c` settings for the server (EnableTls)
};

/// Base fixture: server() is the process's shared PostgreSQL, started on first use.
class PostgresTest : public ::testing::Test {
 protected:
  void SetUp() override;
  static PostgresServer& server() { return *shared_; }
  /// A fresh database on the shared server (fails the test when it cannot be made).
  std::string FreshDatabase();

 private:
  static std::unique_ptr<PostgresServer> shared_;
};

}  // namespace locomem::testing
