// Rendering of STM context lines (docs/METHOD.md, STM).
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>

#include "locomem/memory/stm.h"
#include "locomem/modes.h"

namespace locomem::memory {

std::string FormatStmTimestamp(double timestamp) {
  char buf[64];
  if (!std::isfinite(timestamp)) return "?";
  if (timestamp < 1e9) {
    // Offsets into a recording: plain seconds are the most readable.
    std::snprintf(buf, sizeof(buf), "%.3fs", timestamp);
    return buf;
  }
  // Unix time: wall-clock UTC with milliseconds; the date is left out because
  // the retention window is seconds long.
  const double whole = std::floor(timestamp);
  auto millis = static_cast<int>(std::lround((timestamp - whole) * 1000.0));
  auto secs = static_cast<std::time_t>(whole);
  if (millis == 1000) {
    millis = 0;
    ++secs;
  }
  std::tm tm{};
  gmtime_r(&secs, &tm);
  std::snprintf(buf, sizeof(buf), "%02d:%02d:%02d.%03dZ", tm.tm_hour, tm.tm_min, tm.tm_sec, millis);
  return buf;
}

std::string FormatStmLine(const StmEntry& entry) {
  std::string line = "At ";
  line += FormatStmTimestamp(entry.timestamp);
  line += ": ";
  line += ModeName(entry.mode);
  line += " in a ";
  line += entry.environment;
  line += " environment, interacting with a ";
  line += entry.primary_object;
  return line;
}

}  // namespace locomem::memory
