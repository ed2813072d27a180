#include "supertwist/experiment/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <set>
#include <sstream>
#include <unordered_map>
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

/// Where a value sits in the document ("vehicle.mass", "phases[1][0]"), as a chain of links on
/// the walk's stack; the text is built only for a message.
struct PathLink {
  const PathLink* parent = nullptr;
  const std::string* key = nullptr;  ///< a mapping's key, or
  std::size_t index = 0;             ///< a list's index (when key is null)

  [[nodiscard]] std::string text() const {
    std::string up = parent != nullptr ? parent->text() : std::string();
    if (key != nullptr) {
      if (!up.empty()) up += '.';
      up += *key;
    } else if (parent != nullptr) {
      up += '[';
      up += std::to_string(index);
      up += ']';
    }
    return up;
  }
};

/// Walks a loaded document: keys unique and plain, no tags, no alias inside the value it names,
/// at most kMaxYamlNodes values once its aliases are expanded.
///
/// yaml-cpp shares one node between an anchor (&name) and each of its aliases (*name), and lets
/// an alias name a value that contains it (`a: &x [1, *x]`, a loop). Each distinct node is
/// checked once: a node met again adds the size of its expansion, remembered from its first walk,
/// so the work is proportional to the file, not to its expansion (a few kB can expand to 10^9
/// values), and a loop is an error, not an endless descent.
class StrictWalk {
 public:
  explicit StrictWalk(const std::string& source) : source_(source) {}

  void walk(const YAML::Node& n, const PathLink& at) {
    Known* known = find(n);
    if (known != nullptr && !known->done) {
      fail_at(source_, n, at.text(),
              "an alias (*name) inside the value it names (a loop, which never ends once "
              "expanded)");
    }
    if (known != nullptr) {
      count(n, at, known->expanded);
      return;
    }
    const std::size_t index = known_.size();
    known_.push_back(Known{n, 0, false});
    by_pos_[n.Mark().pos].push_back(index);
    const std::size_t before = visited_;
    count(n, at, 1);
    const std::string& tag = n.Tag();
    // yaml-cpp: "?" a plain value, "!" a quoted scalar, "" a null; anything else was written.
    if (!tag.empty() && tag != "?" && tag != "!") {
      fail_at(source_, n, at.text(),
              "tag '" + shown_tag(tag) + "' is not supported (write the value without a tag)");
    }
    if (n.IsSequence()) {
      std::size_t i = 0;
      for (const YAML::Node& c : n) walk(c, PathLink{&at, nullptr, i++});
    } else if (n.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : n) {
        if (!kv.first.IsScalar()) {
          fail_at(source_, kv.first, at.text(),
                  "a key must be a plain name, not a list, a mapping or nothing");
        }
        const std::string& key = kv.first.Scalar();
        const PathLink sub{&at, &key, 0};
        if (!seen.insert(key).second) {
          fail_at(source_, kv.first, sub.text(),
                  "given twice in this mapping (each key once; the first is at line " +
                      std::to_string(first_line(n, key)) + ")");
        }
        walk(kv.first, sub);
        walk(kv.second, sub);
      }
    }
    // push_back above may have moved the entries: index, not pointer.
    known_[index].expanded = visited_ - before;
    known_[index].done = true;
  }

 private:
  struct Known {
    YAML::Node node;
    std::size_t expanded;  ///< values in its expansion, itself included (once done)
    bool done;             ///< false while its own walk is under way
  };

  /// The entry of a node already met (the same node, not an equal one), or null.
  Known* find(const YAML::Node& n) {
    const auto bucket = by_pos_.find(n.Mark().pos);
    if (bucket == by_pos_.end()) return nullptr;
    for (const std::size_t i : bucket->second) {
      if (known_[i].node.is(n)) return &known_[i];
    }
    return nullptr;
  }

  void count(const YAML::Node& n, const PathLink& at, std::size_t values) {
    visited_ += values;
    if (visited_ > kMaxYamlNodes) {
      fail_at(source_, n, at.text(),
              "the file holds more than " + std::to_string(kMaxYamlNodes) +
                  " values once its aliases (*name) are expanded");
    }
  }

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
  std::size_t visited_ = 0;  ///< values so far, aliases expanded
  std::vector<Known> known_;
  /// Distinct nodes by the text position they start at (an implicit null shares the position of
  /// what follows it, so a position can hold several).
  std::unordered_map<int, std::vector<std::size_t>> by_pos_;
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

namespace {

/// Where the documents of a YAML text start, from yaml-cpp's events (nothing is built).
class DocumentMarks : public YAML::EventHandler {
 public:
  YAML::Mark start;        ///< of the last document (its '---' or first node)
  YAML::Mark first_node;   ///< the first node of the last document
  bool have_node = false;  ///< first_node is set

  void OnDocumentStart(const YAML::Mark& m) override {
    start = m;
    have_node = false;
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    node(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    node(m);
  }
  void OnMapEnd() override {}

 private:
  void node(const YAML::Mark& m) {
    if (!have_node) first_node = m;
    have_node = true;
  }
};

[[noreturn]] void fail_at_mark(const std::string& source, const YAML::Mark& m,
                               const std::string& msg) {
  const int line = m.line >= 0 ? m.line + 1 : 0;
  const int col = m.column >= 0 ? m.column + 1 : 0;
  throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": " + msg);
}

/// Fails unless `text` holds at most one YAML document. yaml-cpp's own LoadAll() never returns on
/// some malformed texts (" ,b": its parser reports an empty document without consuming the ',',
/// again and again), so the documents are counted here, two at most, and a parser that did not
/// move is reported as the syntax error it is.
void check_one_document(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentMarks marks;
  // A document that starts where the one before it started is the parser stalled on text it
  // could not read: the syntax error it is. Three documents at most settle it.
  YAML::Mark prev_start;
  YAML::Mark second_node = YAML::Mark::null_mark();
  for (int doc = 0; doc < 3; ++doc) {
    if (!parser.HandleNextDocument(marks)) break;
    if (doc > 0 && marks.start.pos == prev_start.pos) {
      const std::size_t at = static_cast<std::size_t>(std::max(prev_start.pos, 0));
      std::string what = "unexpected text";
      if (at < text.size() && static_cast<unsigned char>(text[at]) >= 0x21 &&
          static_cast<unsigned char>(text[at]) < 0x7f) {
        what = std::string("unexpected '") + text[at] + "'";
      }
      fail_at_mark(source, prev_start, "not valid YAML: " + what);
    }
    if (doc == 1) second_node = marks.have_node ? marks.first_node : marks.start;
    prev_start = marks.start;
  }
  if (second_node.pos >= 0) {
    fail_at_mark(source, second_node,
                 "(top level): a second YAML document (after '---'); a file holds one scenario "
                 "or campaign");
  }
}

}  // namespace

YAML::Node load_strict_yaml(const std::string& text, const std::string& source) {
  YAML::Node doc;
  try {
    check_one_document(text, source);
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    fail_at_mark(source, e.mark, "not valid YAML: " + e.msg);
  }
  StrictWalk(source).walk(doc, PathLink{});
  return doc;
}

}  // namespace supertwist::experiment
