// `--signing-key KEY|FILE` of fly and sitl: the key, or none when the option was not given; a bad
// key is bad input naming the option (exit 2; the message never shows the key).
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "supertwist/mavlink/signing.hpp"

namespace supertwist::cli {

inline std::optional<mavlink::SigningConfig> signing_option(const std::string& arg) {
  if (arg.empty()) return std::nullopt;
  mavlink::SigningConfig sc;
  std::string error;
  if (!mavlink::load_signing_key(arg, sc.key, error)) {
    throw CLI::ValidationError("--signing-key", error);
  }
  return sc;
}

}  // namespace supertwist::cli
