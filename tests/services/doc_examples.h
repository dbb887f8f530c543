// Shell examples of the docs, run by the integration tests as written: the
// code blocks of a markdown file, their commands (continuation lines joined),
// and running a command through bash.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace locomem::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;
};

/// Runs `command` with /bin/sh; stdout and stderr together.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return r;
}

/// Runs `script` with bash (`set -euo pipefail`) in `dir`, after `prelude`.
inline CommandResult RunBash(const std::string& dir, const std::string& prelude, const std::string& script,
                             const std::string& script_file) {
  {
    std::ofstream out(script_file);
    out << "set -euo pipefail\ncd " << dir << "\n" << prelude << "\n" << script << "\n";
  }
  return RunCommand("bash " + script_file);
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CodeBlock {
  std::string lang;  ///< the info string after ``` ("bash", "sh", "")
  int line = 0;      ///< 1-based line of the opening fence
  std::string text;
};

/// Fenced code blocks of a markdown file.
inline std::vector<CodeBlock> CodeBlocks(const std::string& markdown) {
  std::vector<CodeBlock> blocks;
  std::istringstream in(markdown);
  std::string line;
  CodeBlock current;
  bool inside = false;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.rfind("```", 0) != 0) {
      if (inside) current.text += line + "\n";
    } else if (!inside) {
      inside = true;
      current = CodeBlock{line.substr(3), number, ""};
    } else {
      inside = false;
      blocks.push_back(current);
    }
  }
  return blocks;
}

/// ```bash blocks of a markdown file.
inline std::vector<std::string> BashBlocks(const std::string& markdown) {
  std::vector<std::string> texts;
  for (const CodeBlock& b : CodeBlocks(markdown))
    if (b.lang == "bash") texts.push_back(b.text);
  return texts;
}

/// The commands of a block: continuation lines joined, blank and comment-only lines dropped.
inline std::vector<std::string> Commands(const std::string& block) {
  std::vector<std::string> commands;
  std::istringstream in(block);
  std::string line, current;
  while (std::getline(in, line)) {
    const bool continued = !line.empty() && line.back() == '\\';
    current += continued ? line.substr(0, line.size() - 1) : line;
    if (continued) continue;
    const auto first = current.find_first_not_of(" \t");
    if (first != std::string::npos && current[first] != '#') commands.push_back(current.substr(first));
    current.clear();
  }
  return commands;
}

/// `text` with every `from` replaced by `to`.
inline std::string ReplaceAll(std::string text, const std::string& from, const std::string& to) {
  for (auto pos = text.find(from); pos != std::string::npos; pos = text.find(from, pos + to.size()))
    text.replace(pos, from.size(), to);
  return text;
}

}  // namespace locomem::testing
