#include "support/postgres_server.h"

#include <libpq-fe.h>
#include <pwd.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "support/installed.h"
#include "support/ports.h"
#include "support/process.h"

namespace locomem::testing {
namespace {

constexpr const char* kTestUser = "locomem-test";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string PostgresServer::BinDir() {
  if (const char* dir = std::getenv("LOCOMEM_PG_BIN"); dir != nullptr && *dir != '\0') return dir;
  return "/usr/lib/postgresql/15/bin";
}

std::string PostgresServer::MissingReason() {
  for (const char* tool : {"initdb", "pg_ctl", "postgres"}) {
    const std::string path = BinDir() + "/" + tool;
    if (::access(path.c_str(), X_OK) != 0) {
      return "PostgreSQL 15 is not installed (" + path +
             " is missing; deploy/install-deps.sh installs postgresql-15)";
    }
  }
  return "";
}

std::unique_ptr<PostgresServer> PostgresServer::Start(std::string* error) {
  std::unique_ptr<PostgresServer> s(new PostgresServer());
  std::random_device rd;
  s->dir_ = (std::filesystem::temp_directory_path() /
             ("locomem-pg-" + std::to_string(::getpid()) + "-" + std::to_string(rd())))
                .string();
  std::filesystem::create_directories(s->dir_);
  if (::geteuid() == 0) {
    // PostgreSQL refuses to run as root: use an unprivileged system user.
    if (::getpwnam(kTestUser) == nullptr) {
      const std::string cmd = std::string("useradd --system --no-create-home --shell /usr/sbin/nologin ") +
                              kTestUser + " >/dev/null 2>&1";
      if (std::system(cmd.c_str()) != 0 && ::getpwnam(kTestUser) == nullptr) {
        *error = std::string("cannot create the unprivileged user ") + kTestUser + " for PostgreSQL";
        return nullptr;
      }
    }
    const passwd* pw = ::getpwnam(kTestUser);
    s->uid_ = static_cast<int>(pw->pw_uid);
    s->gid_ = static_cast<int>(pw->pw_gid);
    s->user_ = kTestUser;
    if (::chown(s->dir_.c_str(), pw->pw_uid, pw->pw_gid) != 0) {
      *error = "cannot chown " + s->dir_ + " to " + kTestUser;
      return nullptr;
    }
  } else {
    const passwd* pw = ::getpwuid(::geteuid());
    s->user_ = pw != nullptr ? pw->pw_name : "postgres";
  }
  if (!s->RunTool("initdb",
                  {"-D", s->dir_ + "/data", "-U", s->user_, "--auth=trust", "--encoding=UTF8", "--locale=C",
                   "--no-sync"},
                  error)) {
    return nullptr;
  }
  for (int attempt = 0; attempt < 5; ++attempt) {
    s->port_ = PickFreePort();
    if (s->StartServer(error)) return s;
  }
  return nullptr;
}

bool PostgresServer::RunTool(const std::string& tool, const std::vector<std::string>& args,
                             std::string* error) {
  ChildProcess::Options o = ChildProcess::Options::Command(BinDir() + "/" + tool, args, dir_ + "/tool.log");
  if (uid_ >= 0) {
    o.uid = static_cast<uid_t>(uid_);
    o.gid = static_cast<gid_t>(gid_);
  }
  o.env["LC_ALL"] = "C";
  std::string why;
  auto child = ChildProcess::Start(o, &why);
  if (child == nullptr) {
    *error = tool + ": " + why;
    return false;
  }
  const auto rc = child->Wait(std::chrono::seconds(120));
  if (rc != 0) {
    *error = tool + " failed (exit " + (rc ? std::to_string(*rc) : std::string("timeout")) + "):\n" +
             ReadFile(dir_ + "/tool.log") + ReadFile(dir_ + "/server.log");
    if (!rc) child->Kill();
    return false;
  }
  return true;
}

bool PostgresServer::StartServer(std::string* error) {
  const std::string options = "-p " + std::to_string(port_) + " -c listen_addresses=127.0.0.1 -k " + dir_ +
                              " -c fsync=on -c max_connections=50" + extra_options_;
  if (!RunTool("pg_ctl",
               {"-D", dir_ + "/data", "-l", dir_ + "/server.log", "-w", "-t", "60", "-o", options, "start"},
               error)) {
    return false;
  }
  running_ = true;
  return true;
}

PostgresServer::~PostgresServer() {
  if (running_) {
    std::string ignored;
    (void)RunTool("pg_ctl", {"-D", dir_ + "/data", "-m", "fast", "-w", "stop"}, &ignored);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

bool PostgresServer::Halt(std::string* error) {
  if (running_ && !RunTool("pg_ctl", {"-D", dir_ + "/data", "-m", "fast", "-w", "stop"}, error)) return false;
  running_ = false;
  return true;
}

bool PostgresServer::Restart(std::string* error) {
  return Halt(error) && StartServer(error);
}

std::string PostgresServer::Dsn(const std::string& db) const {
  return "host=127.0.0.1 port=" + std::to_string(port_) + " user=" + user_ + " dbname=" + db;
}

bool PostgresServer::EnableTls(const std::string& cert_file, const std::string& key_file,
                               const std::string& role, const std::string& password,
                               const std::string& database, std::string* error) {
  const std::string data = dir_ + "/data";
  std::error_code ec;
  std::filesystem::copy_file(cert_file, data + "/server.crt",
                             std::filesystem::copy_options::overwrite_existing, ec);
  if (!ec) {
    std::filesystem::copy_file(key_file, data + "/server.key",
                               std::filesystem::copy_options::overwrite_existing, ec);
  }
  if (ec) {
    *error = "cannot copy the TLS files: " + ec.message();
    return false;
  }
  // The server refuses a key readable by others or owned by another user.
  for (const char* f : {"/server.crt", "/server.key"}) {
    const std::string path = data + f;
    if (::chmod(path.c_str(), 0600) != 0 ||
        (uid_ >= 0 && ::chown(path.c_str(), static_cast<uid_t>(uid_), static_cast<gid_t>(gid_)) != 0)) {
      *error = "cannot hand " + path + " to the server's user";
      return false;
    }
  }
  // First match wins: the role over TLS with its password only; the test
  // superuser trusted as before.
  std::ofstream(data + "/pg_hba.conf", std::ios::trunc)
      << "local all all trust\n"
      << "hostssl all " << role << " 127.0.0.1/32 scram-sha-256\n"
      << "host all " << role << " 127.0.0.1/32 reject\n"
      << "host all all 127.0.0.1/32 trust\n";
  if (!Execute(Dsn(), "CREATE ROLE " + role + " LOGIN PASSWORD '" + password + "'", error) ||
      !Execute(Dsn(), "CREATE DATABASE " + database + " OWNER " + role, error)) {
    return false;
  }
  extra_options_ = " -c ssl=on";
  return Restart(error);
}

std::string PostgresServer::DsnFor(const std::string& host, const std::string& role,
                                   const std::string& database) const {
  return "host=" + host + " port=" + std::to_string(port_) + " user=" + role + " dbname=" + database;
}

std::string PostgresServer::Log() const {
  return ReadFile(dir_ + "/server.log");
}

bool PostgresServer::Execute(const std::string& dsn, const std::string& sql, std::string* error) {
  PGconn* conn = PQconnectdb(dsn.c_str());
  bool ok = PQstatus(conn) == CONNECTION_OK;
  if (ok) {
    PGresult* res = PQexec(conn, sql.c_str());
    ok = PQresultStatus(res) == PGRES_COMMAND_OK || PQresultStatus(res) == PGRES_TUPLES_OK;
    PQclear(res);
  }
  if (!ok) *error = PQerrorMessage(conn);
  PQfinish(conn);
  return ok;
}

std::string PostgresServer::CreateDatabase(std::string* error) {
  const std::string name = "db_" + std::to_string(++databases_);
  if (!Execute(Dsn(), "CREATE DATABASE " + name, error)) return "";
  return Dsn(name);
}

std::unique_ptr<PostgresServer> PostgresTest::shared_;

void PostgresTest::SetUp() {
  const std::string missing = PostgresServer::MissingReason();
  LOCOMEM_REQUIRE_INSTALLED(missing.empty(), missing);
  if (shared_ == nullptr) {
    std::string error;
    shared_ = PostgresServer::Start(&error);
    ASSERT_NE(shared_, nullptr) << "cannot start PostgreSQL: " << error;
  }
}

std::string PostgresTest::FreshDatabase() {
  std::string error;
  std::string dsn = shared_->CreateDatabase(&error);
  EXPECT_FALSE(dsn.empty()) << error;
  return dsn;
}

}  // namespace locomem::testing
