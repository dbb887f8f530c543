// The mode arguments of `locomem memory label` and `locomem decisions list --mode`.
#include <string>

#include "commands.h"
#include "locomem/mode_text.h"

namespace locomem::cli {

Result<Mode> ParseModeArg(const std::string& text) {
  if (auto m = ModeFromText(text)) return *m;
  return InvalidArgument("'" + text +
                         "' is not a locomotion mode (use its name, abbreviation or number 1-12)");
}

}  // namespace locomem::cli
