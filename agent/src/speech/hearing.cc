#include "locomem/agent/speech/hearing.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace locomem::agent::speech {

Status Hear(Event& event, std::string_view audio, SpeechRecognizer& recognizer, const AudioLimits& limits,
            const RecognizeOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  LOCOMEM_ASSIGN_OR_RETURN(const Audio decoded, DecodeAudio(audio, limits));
  LOCOMEM_ASSIGN_OR_RETURN(const Transcript t, recognizer.Transcribe(decoded, options));
  HeardCommand h;
  h.transcript = t.text;
  h.confidence = std::clamp(t.confidence, 0.0, 1.0);
  h.recognizer = t.recognizer;
  h.audio_seconds = decoded.seconds();
  h.decode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  h.fallback_reason = t.fallback_reason;
  h.is_command = event.command.find_first_not_of(" \t\r\n") == std::string::npos;
  if (h.is_command) event.command = t.text;
  event.heard = std::move(h);
  return Status::Ok();
}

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
