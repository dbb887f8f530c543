#include "cert_fixture.h"

#include <cstdlib>
#include <fstream>
#include <vector>

namespace locomem::testing {
namespace {

bool Run(const std::string& cmd, std::string& error) {
  const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  if (rc != 0) error = "command failed (" + std::to_string(rc) + "): " + cmd;
  return rc == 0;
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

TestCerts Generate() {
  TestCerts c;
  c.dir = MakeTempDir("locomem-certs");
  const std::string d = c.dir + "/";
  c.ca_crt = d + "ca.crt";
  c.server_crt = d + "server.crt";
  c.server_key = d + "server.key";
  c.client_crt = d + "client.crt";
  c.client_key = d + "client.key";
  c.rogue_crt = d + "rogue.crt";
  c.rogue_key = d + "rogue.key";
  Write(d + "server.ext",
        "subjectAltName=DNS:localhost,IP:127.0.0.1\nbasicConstraints=CA:FALSE\n"
        "keyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=serverAuth\n");
  Write(d + "client.ext",
        "subjectAltName=DNS:gw-01.site-a\nbasicConstraints=CA:FALSE\n"
        "keyUsage=digitalSignature\nextendedKeyUsage=clientAuth\n");
  const std::string ec = "-newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes";
  const std::vector<std::string> steps = {
      "openssl req -x509 " + ec + " -keyout " + d + "ca.key -out " + c.ca_crt +
          " -days 2 -subj /CN=locomem-test-ca",
      "openssl req " + ec + " -keyout " + c.server_key + " -out " + d + "server.csr -subj /CN=localhost",
      "openssl x509 -req -in " + d + "server.csr -CA " + c.ca_crt + " -CAkey " + d +
          "ca.key -CAcreateserial -out " + c.server_crt + " -days 2 -extfile " + d + "server.ext",
      "openssl req " + ec + " -keyout " + c.client_key + " -out " + d + "client.csr -subj /CN=gateway-01",
      "openssl x509 -req -in " + d + "client.csr -CA " + c.ca_crt + " -CAkey " + d +
          "ca.key -CAcreateserial -out " + c.client_crt + " -days 2 -extfile " + d + "client.ext",
      "openssl req -x509 " + ec + " -keyout " + d + "rogue-ca.key -out " + d +
          "rogue-ca.crt -days 2 -subj /CN=rogue-ca",
      "openssl req " + ec + " -keyout " + c.rogue_key + " -out " + d + "rogue.csr -subj /CN=gateway-01",
      "openssl x509 -req -in " + d + "rogue.csr -CA " + d + "rogue-ca.crt -CAkey " + d +
          "rogue-ca.key -CAcreateserial -out " + c.rogue_crt + " -days 2 -extfile " + d + "client.ext",
  };
  for (const auto& s : steps) {
    if (!Run(s, c.error)) break;
  }
  return c;
}

}  // namespace

std::string MakeTempDir(const std::string& prefix) {
  const char* base = std::getenv("TMPDIR");
  std::string templ = std::string(base && *base ? base : "/tmp") + "/" + prefix + "-XXXXXX";
  std::vector<char> buf(templ.begin(), templ.end());
  buf.push_back('\0');
  const char* made = mkdtemp(buf.data());
  return made ? std::string(made) : std::string();
}

const TestCerts& Certs() {
  static const TestCerts certs = Generate();
  return certs;
}

}  // namespace locomem::testing
