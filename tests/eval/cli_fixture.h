// Shared by the end-to-end tests that launch the real binaries (locomem,
// locomem-synth): a fresh temp directory per test, a child-process runner
// with a log file, and a synthetic walk written by locomem-synth.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.h"

namespace locomem::eval::e2e {

inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class CliTest : public ::testing::Test {
 protected:
  /// `name` makes the temp directory (locomem-<name>-<pid>) distinct per suite.
  explicit CliTest(std::string name) : name_(std::move(name)) {}

  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("locomem-" + name_ + "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  /// Runs a binary of this tree (path relative to the build directory);
  /// stdout and stderr go to dir_/log. The exit status, nullopt on timeout.
  std::optional<int> Run(const std::string& binary, const std::vector<std::string>& args,
                         const std::string& log, std::chrono::seconds timeout = std::chrono::seconds(240)) {
    std::string error;
    auto child = locomem::testing::ChildProcess::Start(
        locomem::testing::ChildProcess::Options::Command(locomem::testing::BinaryPath(binary), args,
                                                         (dir_ / log).string()),
        &error);
    if (!child) {
      ADD_FAILURE() << "cannot start " << binary << ": " << error;
      return std::nullopt;
    }
    return child->Wait(timeout);
  }

  /// Writes a synthetic walk to dir_/name.
  void Synth(const std::string& name, int events, int seed) {
    ASSERT_EQ(Run("synth/locomem-synth",
                  {"--out", (dir_ / name).string(), "--events", std::to_string(events), "--seed",
                   std::to_string(seed)},
                  "synth.log"),
              0)
        << Slurp(dir_ / "synth.log");
  }

  std::filesystem::path dir_;

 private:
  std::string name_;
};

}  // namespace locomem::eval::e2e
