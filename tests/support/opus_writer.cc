#include "support/opus_writer.h"

#include <ogg/ogg.h>
#include <opus/opus.h>

#include <cstring>
#include <vector>

namespace locomem::testing {
namespace {

void Put32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xFF);
}

void Flush(ogg_stream_state& os, std::string& out, bool force) {
  ogg_page page;
  while (force ? ogg_stream_flush(&os, &page) : ogg_stream_pageout(&os, &page)) {
    out.append(reinterpret_cast<const char*>(page.header), static_cast<std::size_t>(page.header_len));
    out.append(reinterpret_cast<const char*>(page.body), static_cast<std::size_t>(page.body_len));
  }
}

void Packet(ogg_stream_state& os, const std::string& data, ogg_int64_t granule, ogg_int64_t number, bool bos,
            bool eos) {
  ogg_packet p{};
  p.packet = reinterpret_cast<unsigned char*>(const_cast<char*>(data.data()));
  p.bytes = static_cast<long>(data.size());
  p.b_o_s = bos ? 1 : 0;
  p.e_o_s = eos ? 1 : 0;
  p.granulepos = granule;
  p.packetno = number;
  ogg_stream_packetin(&os, &p);
}

}  // namespace

std::string EncodeOggOpus(std::span<const std::int16_t> samples, int rate, int channels) {
  int err = 0;
  OpusEncoder* enc = opus_encoder_create(rate, channels, OPUS_APPLICATION_VOIP, &err);
  if (err != OPUS_OK || enc == nullptr) return {};
  opus_int32 lookahead = 0;
  opus_encoder_ctl(enc, OPUS_GET_LOOKAHEAD(&lookahead));
  const int scale = 48000 / rate;  // granule positions count 48 kHz samples
  const auto pre_skip = static_cast<std::uint16_t>(lookahead * scale);
  ogg_stream_state os;
  ogg_stream_init(&os, 0x10c0);
  std::string out;
  std::string head = "OpusHead";
  head += static_cast<char>(1);
  head += static_cast<char>(channels);
  head += static_cast<char>(pre_skip & 0xFF);
  head += static_cast<char>(pre_skip >> 8);
  Put32(head, static_cast<std::uint32_t>(rate));
  head += std::string(3, '\0');  // output gain (2) + mapping family (1)
  Packet(os, head, 0, 0, true, false);
  Flush(os, out, true);
  std::string tags = "OpusTags";
  Put32(tags, 7);
  tags += "locomem";  // vendor string
  Put32(tags, 0);
  Packet(os, tags, 0, 1, false, false);
  Flush(os, out, true);

  const int frame = rate / 50;  // 20 ms
  const std::size_t frames_total = samples.size() / static_cast<std::size_t>(channels);
  std::vector<std::int16_t> pcm(static_cast<std::size_t>(frame * channels));
  std::vector<unsigned char> packet(4000);
  ogg_int64_t granule = pre_skip;
  ogg_int64_t number = 2;
  for (std::size_t start = 0; start < frames_total; start += static_cast<std::size_t>(frame)) {
    std::fill(pcm.begin(), pcm.end(), 0);
    const std::size_t n = std::min<std::size_t>(static_cast<std::size_t>(frame), frames_total - start);
    std::memcpy(pcm.data(), samples.data() + start * static_cast<std::size_t>(channels),
                n * static_cast<std::size_t>(channels) * sizeof(std::int16_t));
    const int bytes =
        opus_encode(enc, pcm.data(), frame, packet.data(), static_cast<opus_int32>(packet.size()));
    if (bytes < 0) break;
    granule += static_cast<ogg_int64_t>(n) * scale;
    const bool last = start + static_cast<std::size_t>(frame) >= frames_total;
    Packet(os, std::string(reinterpret_cast<const char*>(packet.data()), static_cast<std::size_t>(bytes)),
           granule, number++, false, last);
    Flush(os, out, last);
  }
  ogg_stream_clear(&os);
  opus_encoder_destroy(enc);
  return out;
}

}  // namespace locomem::testing
