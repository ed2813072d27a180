#include "supertwist/mavlink/signing.hpp"

#include <nettle/sha2.h>
#include <sys/stat.h>

#include <cctype>
#include <cstdio>
#include <ctime>

namespace supertwist::mavlink {

std::uint64_t signing_time_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  const auto s = static_cast<std::uint64_t>(ts.tv_sec);
  if (s < kSigningEpochUnixS) return 0;
  return (s - kSigningEpochUnixS) * 100000ULL + static_cast<std::uint64_t>(ts.tv_nsec) / 10000ULL;
}

void compute_signature(const SigningKey& key, std::span<const std::uint8_t> signed_part,
                       std::span<std::uint8_t, kSignatureBytes> out) noexcept {
  sha256_ctx ctx{};  // sha256_init() sets every field; zeroed for the checkers
  sha256_init(&ctx);
  sha256_update(&ctx, key.size(), key.data());
  sha256_update(&ctx, signed_part.size(), signed_part.data());
  std::array<std::uint8_t, SHA256_DIGEST_SIZE> digest{};
  sha256_digest(&ctx, digest.size(), digest.data());
  for (std::size_t i = 0; i < kSignatureBytes; ++i) out[i] = digest[i];
}

namespace {
int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool all_hex(const std::string& s) noexcept {
  for (const char c : s)
    if (hex_value(c) < 0) return false;
  return !s.empty();
}

// 64 hex characters -> key; false otherwise (key untouched).
bool parse_hex_key(const std::string& s, SigningKey& key) noexcept {
  if (s.size() != 2 * kSigningKeyLength || !all_hex(s)) return false;
  for (std::size_t i = 0; i < kSigningKeyLength; ++i) {
    key[i] = static_cast<std::uint8_t>(hex_value(s[2 * i]) * 16 + hex_value(s[2 * i + 1]));
  }
  return true;
}
}  // namespace

bool load_signing_key(const std::string& arg, SigningKey& key, std::string& error) {
  if (parse_hex_key(arg, key)) return true;
  // Not a key: a path. A hex-only argument is a mistyped key more likely than a file name, so it
  // is never echoed.
  const bool hex_only = all_hex(arg);
  const std::string shown = hex_only ? "the key file" : arg;
  struct stat st {};
  if (arg.empty() || ::stat(arg.c_str(), &st) != 0) {
    error = hex_only ? std::to_string(arg.size()) +
                           " hexadecimal characters given instead of 64, and no such file"
                     : arg + ": neither 64 hexadecimal characters nor a readable file";
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    error = shown + ": not a regular file";
    return false;
  }
  if (st.st_size > 1024) {
    error = shown + ": larger than 1 KiB (a key file holds 64 hexadecimal characters)";
    return false;
  }
  std::FILE* f = std::fopen(arg.c_str(), "rb");
  if (f == nullptr) {
    error = shown + ": cannot be read";
    return false;
  }
  std::string text(1025, '\0');
  const std::size_t n = std::fread(text.data(), 1, text.size(), f);
  std::fclose(f);
  text.resize(n);
  std::size_t b = 0;
  std::size_t e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b])) != 0) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1])) != 0) --e;
  if (!parse_hex_key(text.substr(b, e - b), key)) {
    error = shown + ": must hold exactly 64 hexadecimal characters (a 32-byte key), holds " +
            std::to_string(e - b) + " characters" +
            (all_hex(text.substr(b, e - b)) ? "" : ", not all hexadecimal");
    return false;
  }
  return true;
}

bool SigningStreams::accept(std::uint8_t sysid, std::uint8_t compid, std::uint8_t link_id,
                            std::uint64_t timestamp, std::uint64_t now) noexcept {
  std::size_t i = 0;
  while (i < n_ && !(streams_[i].sysid == sysid && streams_[i].compid == compid &&
                     streams_[i].link_id == link_id))
    ++i;
  if (i == n_) {
    // A new stream: at most a minute behind our own timestamp, and room to follow it.
    const std::uint64_t local = now > newest_ ? now : newest_;
    if (timestamp + kNewStreamMaxAge < local) return false;
    if (n_ == streams_.size()) return false;
    streams_[n_++] = {sysid, compid, link_id, timestamp};
  } else {
    if (timestamp <= streams_[i].timestamp) return false;  // replayed or reordered
    streams_[i].timestamp = timestamp;
  }
  if (timestamp > newest_) newest_ = timestamp;
  return true;
}

}  // namespace supertwist::mavlink
