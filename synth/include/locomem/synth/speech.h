// Spoken commands for synthetic walks and for measuring the recognisers:
// text rendered by `flite` (voices slt, rms, awb, ...), its speed changed by
// `sox tempo` (pitch kept), resampled to 16 kHz, with noise mixed in at a
// stated signal-to-noise ratio.
//
// SNR is the RMS ratio of the speech (the whole rendered utterance) to the
// noise over the same samples: snr_db = 20 log10(rms(speech) / rms(noise)).
// Noise is generated here, deterministically from the seed: "pink" (1/f,
// Paul Kellet's filter) or "site" (pink noise plus a 100 Hz generator hum
// and hammer-like impacts every 0.3-0.9 s). Needs the flite and sox
// programs (Debian packages flite, sox); both run in a private temporary
// directory. Thread-safe (no shared state).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "locomem/status.h"

namespace locomem::synth {

struct SpeechOptions {
  std::string voice = "slt";   ///< a flite voice (flite -lv)
  double speed = 1.0;          ///< tempo factor in [0.5, 2]
  std::string noise = "none";  ///< "none", "pink" or "site"
  double snr_db = 20.0;        ///< with noise: RMS ratio of speech to noise, dB
  std::uint64_t seed = 1;      ///< of the noise
};

/// INVALID_ARGUMENT for an unknown noise, a speed out of range or an empty text.
Status ValidateSpeechOptions(const SpeechOptions& options);

/// 16 kHz mono PCM 16-bit WAV bytes of `text` spoken as `options` say.
/// FAILED_PRECONDITION when flite or sox is missing or fails (message says which).
Result<std::string> RenderSpeech(const std::string& text, const SpeechOptions& options);

/// How a set of commands is spoken: event i gets voices[i % voices] and
/// speeds[(i / voices) % speeds], so every voice speaks every kind of command.
struct SpeechPlan {
  std::vector<std::string> voices = {"slt", "rms", "awb"};
  std::vector<double> speeds = {1.0};
  std::string noise = "none";
  double snr_db = 20.0;
  std::uint64_t seed = 1;
};

/// One utterance to render: the file stem (the event id) and its text.
struct Utterance {
  std::string id;
  std::string text;
};

/// Renders OUT/<id>.wav for each utterance, plus OUT/reference.trn (the
/// texts as sclite references, "words (id)") and OUT/manifest.tsv (id,
/// voice, speed, noise, snr). Creates OUT. Returns the number written.
Result<int> WriteSpeech(const std::string& out_dir, const std::vector<Utterance>& utterances,
                        const SpeechPlan& plan);

/// Whether `flite` and `sox` can be run (tests skip with a message otherwise).
bool SpeechToolsAvailable();

/// Noise of `n` samples at 16 kHz with unit RMS ("pink" or "site").
std::vector<double> MakeNoise(const std::string& kind, std::size_t n, std::uint64_t seed);

/// Mixes `noise` into `speech` so that the RMS ratio is `snr_db`; clips at full scale.
std::vector<std::int16_t> MixAtSnr(const std::vector<std::int16_t>& speech, const std::vector<double>& noise,
                                   double snr_db);

}  // namespace locomem::synth
