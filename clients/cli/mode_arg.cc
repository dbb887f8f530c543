// The mode arguments of `locomem memory label` and `locomem decisions list --mode`.
#include <exception>
#include <string>

#include "commands.h"

namespace locomem::cli {

Result<Mode> ParseModeArg(const std::string& text) {
  if (auto m = ModeFromName(text)) return *m;
  for (Mode m : kAllModes) {
    if (ModeAbbreviation(m) == text) return m;
  }
  try {
    std::size_t used = 0;
    const int n = std::stoi(text, &used);
    if (used == text.size() && n >= 1 && n <= kModeCount) return ModeAt(n - 1);
  } catch (const std::exception&) {
  }
  return InvalidArgument("'" + text +
                         "' is not a locomotion mode (use its name, abbreviation or number 1-12)");
}

}  // namespace locomem::cli
