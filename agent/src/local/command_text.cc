#include "command_text.h"

#include <cctype>
#include <initializer_list>

namespace locomem::agent::local {
namespace {

/// Lower-case words; U+2019 (E2 80 99) becomes an apostrophe.
std::vector<std::string> SplitWords(std::string_view text) {
  std::vector<std::string> words;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) words.push_back(std::move(cur));
    cur.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (std::isalnum(c) || c == '\'' || c == '-') {
      cur.push_back(static_cast<char>(std::tolower(c)));
    } else if (c == 0xE2 && i + 2 < text.size() && static_cast<unsigned char>(text[i + 1]) == 0x80 &&
               static_cast<unsigned char>(text[i + 2]) == 0x99) {
      cur.push_back('\'');
      i += 2;
    } else {
      flush();
    }
  }
  flush();
  return words;
}

/// Appends the expansion of one word of spoken English.
void ExpandContraction(std::string w, std::vector<std::string>& out) {
  auto push = [&](std::initializer_list<const char*> ws) {
    for (const char* x : ws) out.emplace_back(x);
  };
  while (!w.empty() && (w.front() == '\'' || w.front() == '-')) w.erase(w.begin());
  while (!w.empty() && (w.back() == '\'' || w.back() == '-')) w.pop_back();
  if (w.empty()) return;
  if (w == "i'm" || w == "im") return push({"i", "am"});
  if (w == "i'll" || w == "ill") return push({"i", "will"});
  if (w == "we'll") return push({"we", "will"});
  if (w == "wanna") return push({"want", "to"});
  if (w == "gonna") return push({"going", "to"});
  if (w == "gotta") return push({"got", "to"});
  if (w == "lemme") return push({"let", "me"});
  if (w == "won't") return push({"will", "not"});
  if (w == "can't" || w == "cannot") return push({"can", "not"});
  if (w == "don't") return push({"do", "not"});
  if (w == "there's") return push({"there", "is"});
  if (w == "it's") return push({"it", "is"});
  if (w == "let's") return push({"let", "us"});
  if (w.size() > 3 && w.ends_with("n't")) {
    out.push_back(w.substr(0, w.size() - 3));
    out.emplace_back("not");
  } else if (w.size() > 2 && w.ends_with("'s")) {
    out.push_back(w.substr(0, w.size() - 2));
  } else if (w == "goin" || w == "movin" || w == "walkin" || w == "climbin" || w == "headin" ||
             w == "steppin" || w == "comin" || w == "gettin" || w == "bendin") {
    out.push_back(w + "g");
  } else if (w == "a-shaped" || w == "aframe") {
    out.emplace_back("a-frame");
  } else {
    out.push_back(std::move(w));
  }
}

}  // namespace

std::vector<std::string> TokeniseCommand(std::string_view text) {
  std::vector<std::string> expanded;
  for (std::string& w : SplitWords(text)) ExpandContraction(std::move(w), expanded);
  // "a shaped" / "a frame" spoken as two words.
  std::vector<std::string> out;
  for (std::size_t i = 0; i < expanded.size(); ++i) {
    if (expanded[i] == "a" && i + 1 < expanded.size() &&
        (expanded[i + 1] == "shaped" || expanded[i + 1] == "frame")) {
      out.emplace_back("a-frame");
      ++i;
    } else {
      out.push_back(std::move(expanded[i]));
    }
  }
  return out;
}

}  // namespace locomem::agent::local
