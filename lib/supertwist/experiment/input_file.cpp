#include "supertwist/experiment/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cstdio>
#include <set>
#include <vector>

#include "supertwist/experiment/scenario.hpp"

namespace supertwist::experiment {

namespace {

/// Closes a file descriptor on every path out.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] int get() const { return fd_; }

 private:
  int fd_;
};

const char* file_kind(mode_t m) {
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a plain file";
}

std::string size_text(std::size_t bytes) {
  char buf[64];
  if (bytes >= (std::size_t{1} << 20)) {
    std::snprintf(buf, sizeof buf, "%zu bytes (%.1f MiB)", bytes,
                  static_cast<double>(bytes) / (1 << 20));
  } else {
    std::snprintf(buf, sizeof buf, "%zu bytes", bytes);
  }
  return buf;
}

/// Line and column (1-based, columns in bytes) of offset `at` in `text`.
std::pair<std::size_t, std::size_t> line_col(const std::string& text, std::size_t at) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < at && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

[[noreturn]] void fail_at(const std::string& source, const YAML::Node& at, const std::string& path,
                          const std::string& msg) {
  const YAML::Mark m = at.Mark();
  std::string where = source;
  if (m.line >= 0) where += ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  throw ScenarioError(where + ": " + (path.empty() ? std::string("(top level)") : path) + ": " +
                      msg);
}

/// Walks a loaded document: keys unique and plain, no tags, at most kMaxYamlNodes values.
class StrictWalk {
 public:
  explicit StrictWalk(const std::string& source) : source_(source) {}

  void walk(const YAML::Node& n, const std::string& path) {
    if (++visited_ > kMaxYamlNodes) {
      fail_at(source_, n, path,
              "the file holds more than " + std::to_string(kMaxYamlNodes) +
                  " values once its aliases (*name) are expanded");
    }
    const std::string& tag = n.Tag();
    // yaml-cpp: "?" a plain value, "!" a quoted scalar, "" a null; anything else was written.
    if (!tag.empty() && tag != "?" && tag != "!") {
      fail_at(source_, n, path,
              "tag '" + shown_tag(tag) + "' is not supported (write the value without a tag)");
    }
    if (n.IsSequence()) {
      std::size_t i = 0;
      for (const YAML::Node& c : n) walk(c, path + "[" + std::to_string(i++) + "]");
    } else if (n.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) {
          fail_at(source_, kv.first, path,
                  "a key must be a plain name, not a list, a mapping or nothing");
        }
        const std::string& key = kv.first.Scalar();
        const std::string sub = path.empty() ? key : path + "." + key;
        if (!seen.insert(key).second) {
          fail_at(source_, kv.first, sub,
                  "given twice in this mapping (each key once; the first is at line " +
                      std::to_string(first_line(n, key)) + ")");
        }
        walk(kv.first, sub);
        walk(kv.second, sub);
      }
    }
  }

 private:
  static std::string shown_tag(const std::string& tag) {
    const std::string core = "tag:yaml.org,2002:";
    return tag.compare(0, core.size(), core) == 0 ? "!!" + tag.substr(core.size()) : tag;
  }
  static long first_line(const YAML::Node& map, const std::string& key) {
    for (const auto& kv : map) {
      if (kv.first.IsScalar() && kv.first.Scalar() == key) return kv.first.Mark().line + 1;
    }
    return 0;
  }

  const std::string& source_;
  std::size_t visited_ = 0;
};

}  // namespace

std::size_t first_invalid_utf8(const std::string& text) {
  const auto* s = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned char c = s[i];
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;  // no overlong forms
      if (c == 0xED) hi = 0x9F;  // no surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;  // at most U+10FFFF
    } else {
      return i;
    }
    if (i + len > n) return i;
    if (s[i + 1] < lo || s[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k) {
      if (s[i + k] < 0x80 || s[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::string::npos;
}

std::string read_input_file(const std::string& path, const std::string& what) {
  // O_NONBLOCK: opening a FIFO without a writer must not wait (it is refused below).
  const Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK));
  if (fd.get() < 0) {
    if (errno == EISDIR) throw ScenarioError(path + ": is a directory, not a " + what);
    throw ScenarioError(path + ": cannot open the " + what + " (missing or unreadable)");
  }
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    throw ScenarioError(path + ": cannot open the " + what + " (missing or unreadable)");
  if (S_ISDIR(st.st_mode)) throw ScenarioError(path + ": is a directory, not a " + what);
  if (!S_ISREG(st.st_mode)) {
    throw ScenarioError(path + ": is " + file_kind(st.st_mode) + ", not a " + what +
                        " (only a regular file is read)");
  }
  const auto too_big = [&](std::size_t bytes, bool at_least) {
    return ScenarioError(path + ": is " + (at_least ? "more than " : "") + size_text(bytes) +
                         ", more than the " + size_text(kMaxInputBytes) + " a " + what +
                         " may hold");
  };
  if (static_cast<unsigned long long>(st.st_size) > kMaxInputBytes)
    throw too_big(static_cast<std::size_t>(st.st_size), false);
  // Read at most one byte more than allowed: the file may grow while it is read.
  std::string text(kMaxInputBytes + 1, '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const ssize_t r = ::read(fd.get(), text.data() + got, text.size() - got);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw ScenarioError(path + ": cannot read the " + what);
    if (r == 0) break;
    got += static_cast<std::size_t>(r);
  }
  if (got > kMaxInputBytes) throw too_big(kMaxInputBytes, true);
  text.resize(got);
  if (text.find('\0') != std::string::npos)
    throw ScenarioError(path + ": is not a text file (contains NUL bytes)");
  if (const std::size_t bad = first_invalid_utf8(text); bad != std::string::npos) {
    const auto [line, col] = line_col(text, bad);
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02x", static_cast<unsigned char>(text[bad]));
    throw ScenarioError(path + ":" + std::to_string(line) + ":" + std::to_string(col) +
                        ": is not UTF-8 text (byte " + byte + "; YAML files are UTF-8)");
  }
  return text;
}

YAML::Node load_strict_yaml(const std::string& text, const std::string& source) {
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::Exception& e) {
    const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
    const int col = e.mark.column >= 0 ? e.mark.column + 1 : 0;
    throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(col) +
                        ": not valid YAML: " + e.msg);
  }
  if (docs.empty()) return YAML::Node();
  if (docs.size() > 1) {
    fail_at(source, docs[1], "",
            "a second YAML document (after '---'); a file holds one scenario or campaign");
  }
  StrictWalk(source).walk(docs[0], "");
  return docs[0];
}

}  // namespace supertwist::experiment
