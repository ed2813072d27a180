// Writes the MAVLink seed corpora (fuzz/corpus/mavlink_parser, fuzz/corpus/mavlink_frames):
// a few valid frames of each known message made with the library's encoder, a signed frame,
// a v1 frame and a stream of several frames. Run once; the output is committed.
//   seed_tool OUT_DIR_PARSER OUT_DIR_FRAMES
#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/messages.hpp"

namespace {
using namespace supertwist::mavlink;

void write(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> frame_of(const MessageSpec& spec, std::uint8_t seq, std::uint8_t fill) {
  std::array<std::uint8_t, kMaxPayloadLength> payload{};
  for (std::size_t i = 0; i < spec.length; ++i)
    payload[i] = static_cast<std::uint8_t>(fill + 7 * i);
  if (spec.length > 4) payload[spec.length - 1] = 0;  // exercises the sender's truncation
  std::array<std::uint8_t, kMaxFrameLength> buf{};
  const std::size_t n =
      write_frame({seq, 1, 1}, spec.id, spec.crc_extra,
                  std::span<const std::uint8_t>(payload.data(), spec.length), buf);
  return {buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n)};
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) return 2;
  const std::string parser_dir = argv[1];
  const std::string frames_dir = argv[2];
  std::vector<std::uint8_t> stream{0x11};  // first byte: the parser target's chunking seed
  for (std::size_t k = 0; k < kKnownMessages.size(); ++k) {
    const MessageSpec& spec = kKnownMessages[k];
    std::vector<std::uint8_t> f =
        frame_of(spec, static_cast<std::uint8_t>(k), static_cast<std::uint8_t>(3 * k));
    std::vector<std::uint8_t> one{0x05};
    one.insert(one.end(), f.begin(), f.end());
    write(parser_dir + "/" + spec.name, one);
    stream.insert(stream.end(), {0x00, 0xFD, 0x42});  // noise and a false magic between frames
    stream.insert(stream.end(), f.begin(), f.end());
    // Frames target: control byte (message index), seq, sysid, compid, the payload.
    std::vector<std::uint8_t> rec{static_cast<std::uint8_t>(k), static_cast<std::uint8_t>(k), 1, 1};
    for (std::size_t i = 0; i < spec.length; ++i)
      rec.push_back(static_cast<std::uint8_t>(3 * k + 7 * i));
    write(frames_dir + "/" + spec.name, rec);
  }
  write(parser_dir + "/stream_with_noise", stream);
  // A signed frame (incompat_flags 0x01 + 13 signature bytes) and a v1 heartbeat-sized frame.
  std::vector<std::uint8_t> hb = frame_of(kKnownMessages[0], 9, 1);
  std::vector<std::uint8_t> signed_frame{0x01};
  signed_frame.insert(signed_frame.end(), hb.begin(), hb.end());
  signed_frame[1 + 2] = kIncompatFlagSigned;
  signed_frame.insert(signed_frame.end(), 13, 0xAB);
  write(parser_dir + "/signed", signed_frame);
  write(parser_dir + "/v1", {0x02, 0xFE, 9, 0, 1, 1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 0x12, 0x34});
  // Frames target: noise before a frame, and a corrupted byte.
  std::vector<std::uint8_t> mixed{0x15, 1, 1, 1, 4, 0xFD, 0xFD, 0, 9};
  for (int i = 0; i < 28; ++i) mixed.push_back(static_cast<std::uint8_t>(i));
  mixed.insert(mixed.end(), {0x25, 2, 1, 1, 17, 0x80});
  for (int i = 0; i < 39; ++i) mixed.push_back(static_cast<std::uint8_t>(i * 5));
  write(frames_dir + "/noise_and_corruption", mixed);
  return 0;
}
