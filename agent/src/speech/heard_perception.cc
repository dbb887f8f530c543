// What a heard command does to a perception (heard_perception.h).
#include "locomem/agent/speech/heard_perception.h"

#include <cstdio>

namespace locomem::agent::speech {

std::string DescribeHearing(const HeardCommand& heard) {
  char conf[16];
  std::snprintf(conf, sizeof conf, "%.2f", heard.confidence);
  std::string out = "heard '" + heard.transcript + "' (" + conf + ", " + heard.recognizer + ")";
  if (!heard.is_command) out += "; the command sent as text was used";
  return out;
}

void ApplyHearing(Perception& p, const std::optional<HeardCommand>& heard) {
  if (!heard) return;
  p.scores.vagueness = HeardVagueness(p.scores.vagueness, heard);
  const std::string line = "Speech: " + DescribeHearing(*heard) + ".";
  if (p.chain_of_thought.rfind(line, 0) != 0)
    p.chain_of_thought = line + (p.chain_of_thought.empty() ? "" : "\n") + p.chain_of_thought;
  const std::string note = "(" + DescribeHearing(*heard) + ")";
  if (p.short_summary.find(note) == std::string::npos)
    p.short_summary += (p.short_summary.empty() ? "" : " ") + note;
}

}  // namespace locomem::agent::speech
