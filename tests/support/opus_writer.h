// Test helper: encodes PCM into an Ogg/Opus stream (libopus + libogg), the
// format wearables stream, so the decoder is tested on real encoder output.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace locomem::testing {

/// Ogg/Opus bytes of interleaved 16-bit samples at `rate` (8/12/16/24/48 kHz)
/// with `channels` (1 or 2). Empty on encoder failure.
std::string EncodeOggOpus(std::span<const std::int16_t> samples, int rate, int channels);

}  // namespace locomem::testing
