// The installed mavlink component on its own: a signed HEARTBEAT (SHA-256 from nettle, which the
// package finds for its user) read back by a parser with the same key. Exit 0 when it is.
#include <cstdio>

#include "supertwist/mavlink/codec.hpp"

int main() {
  namespace mav = supertwist::mavlink;
  mav::SigningConfig key;
  key.key.fill(0x5A);
  mav::Sender sender(1, 1);
  sender.enable_signing(key);
  mav::Parser parser;
  parser.enable_signing(key);
  mav::Heartbeat hb;
  hb.custom_mode = 6u << 16;
  std::size_t got = 0;
  parser.feed(sender.pack(hb), [&](const mav::Frame& f) {
    mav::Heartbeat out;
    if (mav::decode(f, out) && out.custom_mode == hb.custom_mode) ++got;
  });
  std::printf("signed frames read back: %zu\n", got);
  return got == 1 ? 0 : 1;
}
