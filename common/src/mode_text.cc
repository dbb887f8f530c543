#include "locomem/mode_text.h"

#include <charconv>

namespace locomem {

std::optional<Mode> ModeFromText(std::string_view text) {
  if (auto m = ModeFromName(text)) return m;
  for (Mode m : kAllModes) {
    if (ModeAbbreviation(m) == text) return m;
  }
  int n = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), n);
  if (ec == std::errc() && end == text.data() + text.size() && n >= 1 && n <= kModeCount)
    return ModeAt(n - 1);
  return std::nullopt;
}

}  // namespace locomem
