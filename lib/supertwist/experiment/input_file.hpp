// Reading the files a user gives (scenarios, campaigns, a campaign's base), before any parsing:
// only a regular file (not a directory, FIFO, device or socket: /dev/zero or a pipe would be read
// forever), at most kMaxInputBytes, text (no NUL byte) and UTF-8 (YAML's encoding; a string read
// from it is written into JSON and CSV files later).
//
// Then strict YAML (load_strict_yaml): one document, no key given twice in a mapping (yaml-cpp
// keeps both and its lookup returns the first), no tags ("!foo 5", "!!str 5": a tag would change
// what a value means, and nothing here reads one), only plain scalars as keys, and at most
// kMaxYamlNodes values once aliases are expanded (a "billion laughs" file is small but
// expands to 10^9 values). Each error is "FILE:LINE:COL: key.path: problem".
#pragma once

#include <cstddef>
#include <string>

namespace YAML {
class Node;
}

namespace supertwist::experiment {

/// The largest scenario or campaign file read [bytes]: 1 MiB, some 300 times the largest shipped
/// file; a bigger one is refused before it is read.
inline constexpr std::size_t kMaxInputBytes = std::size_t{1} << 20;
/// The most values (scalars, lists, mappings) a YAML file may hold, aliases expanded.
inline constexpr std::size_t kMaxYamlNodes = std::size_t{1} << 20;

/// The text of the file at `path`; `what` names it in messages ("scenario file", "campaign
/// file"). Throws ScenarioError (scenario.hpp): "PATH: cannot open the scenario file (missing or
/// unreadable)", "PATH: is a directory, not a scenario file", "PATH: is not a regular file (a
/// FIFO), not a scenario file", "PATH: is 28888890 bytes (27.6 MiB), more than the 1048576 bytes
/// (1.0 MiB) a scenario file may hold", "PATH: is not a text file (contains NUL bytes)", "PATH:3:7:
/// is not UTF-8 text (byte 0xff)".
std::string read_input_file(const std::string& path, const std::string& what);

/// The one document of a YAML text, checked as described above (a null node for an empty text);
/// `source` names the text in messages. Throws ScenarioError.
YAML::Node load_strict_yaml(const std::string& text, const std::string& source);

/// The position of the first byte of `text` that is not UTF-8 (overlong forms, surrogates and
/// code points above U+10FFFF included), or std::string::npos.
std::size_t first_invalid_utf8(const std::string& text);

}  // namespace supertwist::experiment
