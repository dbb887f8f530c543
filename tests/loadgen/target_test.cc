#include "locomem/loadgen/target.h"

#include <gtest/gtest.h>

namespace locomem::loadgen {
namespace {

TEST(Target, ParsesHostPortForms) {
  auto t = ParseTarget("127.0.0.1:50051");
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->host, "127.0.0.1");
  EXPECT_EQ(t->port, 50051);
  EXPECT_EQ(t->address(), "127.0.0.1:50051");

  auto v6 = ParseTarget("[::1]:8080");
  ASSERT_TRUE(v6.ok()) << v6.status().ToString();
  EXPECT_EQ(v6->host, "::1");
  EXPECT_EQ(v6->address(), "[::1]:8080");

  auto u = ParseTarget("unix:/tmp/locomem.sock");
  ASSERT_TRUE(u.ok());
  EXPECT_TRUE(u->unix_socket);
  EXPECT_EQ(u->address(), "unix:/tmp/locomem.sock");
}

TEST(Target, RejectsMalformedTargets) {
  for (const char* bad : {"localhost", "localhost:", ":50051", "localhost:0", "localhost:65536",
                          "localhost:12ab", "::1:50051", "[::1]", "[::1:50051", "unix:"}) {
    auto t = ParseTarget(bad);
    EXPECT_FALSE(t.ok()) << bad;
    if (!t.ok()) {
      EXPECT_EQ(t.status().code(), StatusCode::kInvalidArgument) << bad;
      EXPECT_NE(t.status().message().find(bad), std::string::npos) << t.status().message();
    }
  }
}

TEST(Target, LoopbackHosts) {
  for (const char* host : {"localhost", "LOCALHOST", "localhost.", "127.0.0.1", "127.1.2.3",
                           "127.255.255.255", "::1", "0:0:0:0:0:0:0:1", "::ffff:127.0.0.1"}) {
    EXPECT_TRUE(IsLoopbackHost(host)) << host;
  }
}

TEST(Target, NonLoopbackHosts) {
  for (const char* host :
       {"0.0.0.0", "10.0.0.1", "128.0.0.1", "192.168.1.10", "8.8.8.8", "::", "::2", "::ffff:10.0.0.1",
        "example.com", "localhost.example.com", "127.0.0.1.nip.io", "", "1.2.3.4.5"}) {
    EXPECT_FALSE(IsLoopbackHost(host)) << host;
  }
}

TEST(Target, RemoteTargetsNeedTheFlag) {
  auto remote = ParseTarget("10.1.2.3:50051");
  ASSERT_TRUE(remote.ok());
  const Status refused = CheckTargetAllowed(*remote, /*allow_remote=*/false);
  EXPECT_EQ(refused.code(), StatusCode::kPermissionDenied);
  EXPECT_NE(refused.message().find("10.1.2.3"), std::string::npos);
  EXPECT_NE(refused.message().find("--allow-remote"), std::string::npos);
  EXPECT_TRUE(CheckTargetAllowed(*remote, /*allow_remote=*/true).ok());

  EXPECT_TRUE(CheckTargetAllowed(*ParseTarget("localhost:1"), false).ok());
  EXPECT_TRUE(CheckTargetAllowed(*ParseTarget("[::1]:1"), false).ok());
  EXPECT_TRUE(CheckTargetAllowed(*ParseTarget("unix:/run/x.sock"), false).ok());
}

}  // namespace
}  // namespace locomem::loadgen
