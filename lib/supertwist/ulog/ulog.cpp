#include "supertwist/ulog/ulog.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <type_traits>

namespace supertwist::ulog {

static_assert(std::endian::native == std::endian::little,
              "the ULog reader decodes little-endian values in place");

namespace {

constexpr std::array<std::uint8_t, 7> kMagic = {0x55, 0x4c, 0x6f, 0x67, 0x01, 0x12, 0x35};
constexpr std::array<std::uint8_t, 8> kSyncMagic = {0x2f, 0x73, 0x13, 0x20, 0x25, 0x0c, 0xbb, 0x12};
constexpr std::size_t kFlagBitsSize = 8 + 8 + 3 * 8;
constexpr std::size_t kMaxNesting = 32;
constexpr std::size_t kMaxLeaves = std::size_t{1} << 20;
// Large enough for the largest message (3 + 65535 bytes) next to a partly consumed chunk.
constexpr std::size_t kBufferSize = 2 * kChunkSize + kMessageHeaderSize;

template <typename T>
T load(const std::uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

struct ScalarType {
  std::string_view name;
  BaseType type;
};
constexpr std::array<ScalarType, 12> kScalars = {{{"int8_t", BaseType::Int8},
                                                  {"uint8_t", BaseType::UInt8},
                                                  {"int16_t", BaseType::Int16},
                                                  {"uint16_t", BaseType::UInt16},
                                                  {"int32_t", BaseType::Int32},
                                                  {"uint32_t", BaseType::UInt32},
                                                  {"int64_t", BaseType::Int64},
                                                  {"uint64_t", BaseType::UInt64},
                                                  {"float", BaseType::Float},
                                                  {"double", BaseType::Double},
                                                  {"bool", BaseType::Bool},
                                                  {"char", BaseType::Char}}};

bool scalar_of(std::string_view name, BaseType& out) {
  for (const auto& s : kScalars) {
    if (s.name == name) {
      out = s.type;
      return true;
    }
  }
  return false;
}

double number_at(BaseType type, const std::uint8_t* p) {
  switch (type) {
    case BaseType::Int8:
      return load<std::int8_t>(p);
    case BaseType::UInt8:
      return load<std::uint8_t>(p);
    case BaseType::Int16:
      return load<std::int16_t>(p);
    case BaseType::UInt16:
      return load<std::uint16_t>(p);
    case BaseType::Int32:
      return load<std::int32_t>(p);
    case BaseType::UInt32:
      return load<std::uint32_t>(p);
    case BaseType::Int64:
      return static_cast<double>(load<std::int64_t>(p));
    case BaseType::UInt64:
      return static_cast<double>(load<std::uint64_t>(p));
    case BaseType::Float:
      return load<float>(p);
    case BaseType::Double:
      return load<double>(p);
    case BaseType::Bool:
      return *p != 0 ? 1.0 : 0.0;
    case BaseType::Char:
      return static_cast<double>(static_cast<unsigned char>(*p));
    case BaseType::Nested:
      break;
  }
  throw std::invalid_argument("ulog: a nested field has no numeric value");
}

std::string text_at(const std::uint8_t* p, std::size_t n) {
  const auto* begin = reinterpret_cast<const char*>(p);
  const auto* end = static_cast<const char*>(std::memchr(begin, 0, n));
  return {begin, end == nullptr ? begin + n : end};
}

// "type" or "type[count]" -> name, count, is_array. Returns an error text or "".
std::string parse_type(std::string_view text, std::string& name, std::size_t& count,
                       bool& is_array) {
  const auto open = text.find('[');
  if (open == std::string_view::npos) {
    name = std::string(text);
    count = 1;
    is_array = false;
  } else {
    if (text.back() != ']' || open == 0) {
      return "malformed type '" + std::string(text) + "' (allowed: type or type[count])";
    }
    const auto digits = text.substr(open + 1, text.size() - open - 2);
    std::size_t n = 0;
    const auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (digits.empty() || ec != std::errc() || ptr != digits.data() + digits.size() || n == 0 ||
        n > 65535) {
      return "malformed array length in '" + std::string(text) + "' (allowed: 1..65535)";
    }
    name = std::string(text.substr(0, open));
    count = n;
    is_array = true;
  }
  if (name.empty()) {
    return "empty type name in '" + std::string(text) + "'";
  }
  return {};
}

}  // namespace

ParseError::ParseError(const std::string& file, std::uint64_t offset, const std::string& what)
    : std::runtime_error(file + ": offset " + std::to_string(offset) + ": " + what),
      offset_(offset) {}

std::size_t base_size(BaseType type) {
  switch (type) {
    case BaseType::Int8:
    case BaseType::UInt8:
    case BaseType::Bool:
    case BaseType::Char:
      return 1;
    case BaseType::Int16:
    case BaseType::UInt16:
      return 2;
    case BaseType::Int32:
    case BaseType::UInt32:
    case BaseType::Float:
      return 4;
    case BaseType::Int64:
    case BaseType::UInt64:
    case BaseType::Double:
      return 8;
    case BaseType::Nested:
      return 0;
  }
  return 0;
}

std::string_view base_name(BaseType type) {
  for (const auto& s : kScalars) {
    if (s.type == type) {
      return s.name;
    }
  }
  return "nested";
}

const Leaf* Format::find(std::string_view path) const {
  for (const auto& leaf : leaves) {
    if (leaf.path == path) {
      return &leaf;
    }
  }
  return nullptr;
}

std::string Value::text() const { return text_at(raw.data(), raw.size()); }

double Value::number(std::size_t i) const {
  if (i >= count) {
    throw std::out_of_range("ulog: value index " + std::to_string(i) + " past " + type);
  }
  return number_at(base, raw.data() + i * base_size(base));
}

std::uint64_t DataView::timestamp() const {
  const Leaf* leaf = format().leaves.empty() ? nullptr : &format().leaves.front();
  if (leaf == nullptr || leaf->path != "timestamp") {
    leaf = format().find("timestamp");
  }
  if (leaf == nullptr || leaf->type != BaseType::UInt64) {
    return 0;
  }
  return load<std::uint64_t>(bytes_.data() + leaf->offset);
}

double DataView::number(const Leaf& leaf) const {
  return number_at(leaf.type, bytes_.data() + leaf.offset);
}

std::string DataView::text(const Leaf& leaf) const {
  return text_at(bytes_.data() + leaf.offset, leaf.count);
}

template <typename T>
T DataView::get(const Leaf& leaf) const {
  if (sizeof(T) != base_size(leaf.type)) {
    throw std::invalid_argument("ulog: leaf " + leaf.path + " is " +
                                std::string(base_name(leaf.type)));
  }
  if constexpr (std::is_same_v<T, bool>) {
    return bytes_[leaf.offset] != 0;  // any non-zero byte is true, never an invalid bool
  } else {
    return load<T>(bytes_.data() + leaf.offset);
  }
}
template std::int8_t DataView::get<std::int8_t>(const Leaf&) const;
template std::uint8_t DataView::get<std::uint8_t>(const Leaf&) const;
template std::int16_t DataView::get<std::int16_t>(const Leaf&) const;
template std::uint16_t DataView::get<std::uint16_t>(const Leaf&) const;
template std::int32_t DataView::get<std::int32_t>(const Leaf&) const;
template std::uint32_t DataView::get<std::uint32_t>(const Leaf&) const;
template std::int64_t DataView::get<std::int64_t>(const Leaf&) const;
template std::uint64_t DataView::get<std::uint64_t>(const Leaf&) const;
template float DataView::get<float>(const Leaf&) const;
template double DataView::get<double>(const Leaf&) const;
template bool DataView::get<bool>(const Leaf&) const;
template char DataView::get<char>(const Leaf&) const;

namespace {

// The streaming parser: one pass over the file through a fixed buffer.
class Parser {
 public:
  Parser(std::istream& in, std::string name, Visitor& visitor)
      : in_(in),
        name_(std::move(name)),
        visitor_(visitor),
        buffer_(std::make_unique_for_overwrite<std::uint8_t[]>(kBufferSize)) {}

  ReadResult run() {
    read_header();
    while (true) {
      if (!ensure(kMessageHeaderSize)) {
        if (available() != 0) {
          truncate("message header of 3 bytes", kMessageHeaderSize);
        }
        break;
      }
      const std::uint8_t* h = buffer_.get() + start_;
      const std::size_t size = load<std::uint16_t>(h);
      const auto type = static_cast<char>(h[2]);
      const std::size_t total = kMessageHeaderSize + size;
      if (cut_by_appended_data(total)) {
        continue;
      }
      if (!ensure(total)) {
        truncate(
            std::string("message '") + printable(type) + "' of " + std::to_string(size) + " bytes",
            total);
        break;
      }
      message_offset_ = position_;
      handle(type,
             std::span<const std::uint8_t>(buffer_.get() + start_ + kMessageHeaderSize, size));
      consume(total);
      ++result_.messages;
      first_message_ = false;
    }
    if (!definitions_resolved_) {
      resolve_all();
    }
    result_.bytes_read = position_;
    return result_;
  }

  [[nodiscard]] const std::map<std::string, Format, std::less<>>& formats() const {
    return formats_;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw ParseError(name_, message_offset_, what);
  }

  static std::string printable(char type) {
    if (type >= 0x20 && type < 0x7f) {
      return std::string(1, type);
    }
    return "\\x" + std::to_string(static_cast<unsigned char>(type));
  }

  [[nodiscard]] std::size_t available() const { return end_ - start_; }

  // At least n bytes buffered (false at the end of the file with fewer).
  bool ensure(std::size_t n) {
    while (available() < n && !eof_) {
      if (start_ > 0 && (kBufferSize - end_ < kChunkSize || start_ == end_)) {
        std::memmove(buffer_.get(), buffer_.get() + start_, available());
        end_ -= start_;
        start_ = 0;
      }
      const std::size_t room = std::min(kBufferSize - end_, kChunkSize);
      in_.read(reinterpret_cast<char*>(buffer_.get() + end_), static_cast<std::streamsize>(room));
      const auto got = static_cast<std::size_t>(in_.gcount());
      if (in_.bad()) {
        throw std::runtime_error(name_ + ": read error at offset " +
                                 std::to_string(position_ + available()));
      }
      end_ += got;
      if (got < room) {
        eof_ = true;
      }
    }
    return available() >= n;
  }

  void consume(std::size_t n) {
    start_ += n;
    position_ += n;
  }

  void truncate(const std::string& what, std::size_t needed) {
    result_.truncated = true;
    result_.warning = name_ + ": truncated at offset " + std::to_string(position_) + ": " + what +
                      " needs " + std::to_string(needed) + " bytes, the file has " +
                      std::to_string(available()) + " more; read up to the last whole message";
  }

  // The next appended-data offset after the current position (0: none).
  [[nodiscard]] std::uint64_t next_appended() const {
    if (!flags_.data_appended()) {
      return 0;
    }
    std::uint64_t next = 0;
    for (const auto off : flags_.appended_offsets) {
      if (off > position_ && (next == 0 || off < next)) {
        next = off;
      }
    }
    return next;
  }

  // A message that would run into appended data was cut off when the log was closed: the data
  // continues at the appended offset.
  bool cut_by_appended_data(std::size_t total) {
    const std::uint64_t next = next_appended();
    if (next == 0 || position_ + total <= next) {
      return false;
    }
    skip_to(next);
    return true;
  }
  void skip_to(std::uint64_t offset) {
    while (position_ < offset) {
      if (!ensure(1)) {
        return;
      }
      const auto n =
          static_cast<std::size_t>(std::min<std::uint64_t>(available(), offset - position_));
      consume(n);
    }
  }

  void read_header() {
    message_offset_ = 0;
    if (!ensure(kHeaderSize)) {
      fail("not a ULog file: " + std::to_string(available()) + " bytes, the header needs " +
           std::to_string(kHeaderSize));
    }
    const std::uint8_t* p = buffer_.get() + start_;
    if (!std::equal(kMagic.begin(), kMagic.end(), p)) {
      fail("not a ULog file: bad magic (expected \"ULog\" 01 12 35)");
    }
    header_.version = p[7];
    if (header_.version > 1) {
      fail("ULog version " + std::to_string(header_.version) + " not supported (allowed: 0, 1)");
    }
    header_.timestamp = load<std::uint64_t>(p + 8);
    consume(kHeaderSize);
    visitor_.on_header(header_);
  }

  void need(std::span<const std::uint8_t> payload, std::size_t n, char type) const {
    if (payload.size() < n) {
      fail(std::string("message '") + type + "' of " + std::to_string(payload.size()) +
           " bytes is shorter than its fixed part (" + std::to_string(n) + " bytes)");
    }
  }

  void handle(char type, std::span<const std::uint8_t> p) {
    switch (type) {
      case 'B':
        flag_bits(p);
        break;
      case 'F':
        format(p);
        break;
      case 'I':
        info(p, false);
        break;
      case 'M':
        info(p, true);
        break;
      case 'P':
        parameter(p, false);
        break;
      case 'Q':
        parameter(p, true);
        break;
      case 'A':
        subscribe(p);
        break;
      case 'R':
        unsubscribe(p);
        break;
      case 'D':
        data(p);
        break;
      case 'L':
      case 'C':
        log_message(p, type == 'C');
        break;
      case 'O': {
        need(p, 2, type);
        visitor_.on_dropout(load<std::uint16_t>(p.data()));
        break;
      }
      case 'S': {
        need(p, kSyncMagic.size(), type);
        if (!std::equal(kSyncMagic.begin(), kSyncMagic.end(), p.data())) {
          fail("sync message 'S' without the sync magic 2f 73 13 20 25 0c bb 12");
        }
        visitor_.on_sync(message_offset_);
        break;
      }
      default:
        ++result_.unknown_messages;
        break;
    }
  }

  void flag_bits(std::span<const std::uint8_t> p) {
    if (!first_message_) {
      fail("flag bits message 'B' after other messages (it must come right after the header)");
    }
    need(p, kFlagBitsSize, 'B');
    std::memcpy(flags_.compat.data(), p.data(), 8);
    std::memcpy(flags_.incompat.data(), p.data() + 8, 8);
    for (std::size_t i = 0; i < 3; ++i) {
      flags_.appended_offsets[i] = load<std::uint64_t>(p.data() + 16 + 8 * i);
    }
    for (std::size_t i = 0; i < 8; ++i) {
      const std::uint8_t known = i == 0 ? kIncompatDataAppended : 0;
      if ((flags_.incompat[i] & ~known) != 0) {
        std::ostringstream os;
        os << "unknown incompatible flag bits 0x" << std::hex
           << static_cast<unsigned>(flags_.incompat[i] & ~known) << std::dec << " in byte " << i
           << " (known: bit 0 of byte 0, appended data); this reader cannot read the log";
        fail(os.str());
      }
    }
    if (flags_.data_appended()) {
      for (const auto off : flags_.appended_offsets) {
        if (off != 0 && off < position_ + kMessageHeaderSize + p.size()) {
          fail("appended data offset " + std::to_string(off) + " lies before the end of 'B'");
        }
      }
    }
    visitor_.on_flag_bits(flags_);
  }

  void format(std::span<const std::uint8_t> p) {
    const std::string_view text(reinterpret_cast<const char*>(p.data()), p.size());
    const auto colon = text.find(':');
    if (colon == std::string_view::npos || colon == 0) {
      fail("format 'F' without \"name:\" (\"" + std::string(text.substr(0, 40)) + "\")");
    }
    Format f;
    f.name = std::string(text.substr(0, colon));
    f.file_offset = message_offset_;
    std::string_view rest = text.substr(colon + 1);
    std::set<std::string, std::less<>> names;
    while (!rest.empty()) {
      const auto semi = rest.find(';');
      const auto item = rest.substr(0, semi);
      rest = semi == std::string_view::npos ? std::string_view{} : rest.substr(semi + 1);
      if (item.empty()) {
        continue;
      }
      const auto space = item.find(' ');
      if (space == std::string_view::npos || space == 0 || space + 1 == item.size()) {
        fail("format '" + f.name + "': field \"" + std::string(item) + "\" is not \"type name\"");
      }
      Field field;
      field.name = std::string(item.substr(space + 1));
      const auto err =
          parse_type(item.substr(0, space), field.type_name, field.count, field.is_array);
      if (!err.empty()) {
        fail("format '" + f.name + "' field '" + field.name + "': " + err);
      }
      if (!scalar_of(field.type_name, field.type)) {
        field.type = BaseType::Nested;
      }
      if (!names.insert(field.name).second) {
        fail("format '" + f.name + "': field '" + field.name + "' defined twice");
      }
      f.fields.push_back(std::move(field));
    }
    if (f.fields.empty()) {
      fail("format '" + f.name + "' has no fields");
    }
    if (formats_.contains(f.name)) {
      fail("format '" + f.name + "' defined twice");
    }
    visitor_.on_format(f);
    formats_.emplace(f.name, std::move(f));
  }

  Format& resolve(Format& f, std::size_t depth) {
    if (f.resolved) {
      return f;
    }
    auto error = [&](const std::string& what) {
      throw ParseError(name_, f.file_offset, "format '" + f.name + "': " + what);
    };
    if (depth > kMaxNesting) {
      error("nested more than " + std::to_string(kMaxNesting) +
            " deep (a format that contains "
            "itself?)");
    }
    std::size_t offset = 0;
    std::vector<Leaf> leaves;
    // Checked before the leaves are made: a format is at most one message long, and all formats
    // together flatten to at most kMaxLeaves scalars (bounded memory for any input).
    auto check_size = [&](std::size_t size, std::size_t new_leaves) {
      if (size > 65535) {
        error("size past 65535 bytes (a message cannot hold it)");
      }
      if (total_leaves_ + leaves.size() + new_leaves > kMaxLeaves) {
        error("the formats flatten to more than " + std::to_string(kMaxLeaves) + " scalars");
      }
    };
    for (auto& field : f.fields) {
      field.offset = offset;
      if (field.type == BaseType::Nested) {
        const auto it = formats_.find(field.type_name);
        if (it == formats_.end()) {
          error("field '" + field.name + "' has unknown type '" + field.type_name + "'");
        }
        const Format& nested = resolve(it->second, depth + 1);
        field.size = nested.size * field.count;
        check_size(offset + field.size, nested.leaves.size() * field.count);
        if (!field.is_padding()) {
          for (std::size_t i = 0; i < field.count; ++i) {
            std::string prefix = field.name;
            if (field.is_array) {
              prefix.append("[").append(std::to_string(i)).append("]");
            }
            prefix.push_back('.');
            for (const auto& leaf : nested.leaves) {
              leaves.push_back({prefix + leaf.path, leaf.type,
                                offset + i * nested.size + leaf.offset, leaf.count});
            }
          }
        }
      } else {
        const std::size_t element = base_size(field.type);
        field.size = element * field.count;
        check_size(offset + field.size, field.type == BaseType::Char ? 1 : field.count);
        if (!field.is_padding()) {
          if (field.type == BaseType::Char && field.is_array) {
            leaves.push_back({field.name, field.type, offset, field.count});
          } else if (field.is_array) {
            for (std::size_t i = 0; i < field.count; ++i) {
              leaves.push_back({field.name + "[" + std::to_string(i) + "]", field.type,
                                offset + i * element, 1});
            }
          } else {
            leaves.push_back({field.name, field.type, offset, 1});
          }
        }
      }
      offset += field.size;
    }
    f.size = offset;
    f.trailing_padding = 0;
    for (auto it = f.fields.rbegin(); it != f.fields.rend() && it->is_padding(); ++it) {
      f.trailing_padding += it->size;
    }
    total_leaves_ += leaves.size();
    f.leaves = std::move(leaves);
    f.resolved = true;
    return f;
  }

  void resolve_all() {
    for (auto& [name, f] : formats_) {
      resolve(f, 0);
    }
    definitions_resolved_ = true;
  }

  Value value_of(std::string_view key_type, std::span<const std::uint8_t> raw,
                 const std::string& what) const {
    Value v;
    v.type = std::string(key_type);
    std::string name;
    const auto err = parse_type(key_type, name, v.count, v.is_array);
    if (!err.empty()) {
      fail(what + ": " + err);
    }
    if (!scalar_of(name, v.base)) {
      fail(what + ": type '" + name +
           "' is not a scalar type (allowed: int8_t..uint64_t, float, "
           "double, bool, char)");
    }
    const std::size_t expected = v.count * base_size(v.base);
    if (raw.size() != expected) {
      fail(what + ": value of " + std::to_string(raw.size()) + " bytes, its type " + v.type +
           " has " + std::to_string(expected));
    }
    v.raw.assign(raw.begin(), raw.end());
    return v;
  }

  // key "type name" of key_len bytes at p[at], value after it.
  void key_value(std::span<const std::uint8_t> p, std::size_t at, char type, std::string& name,
                 Value& value) const {
    need(p, at + 1, type);
    const std::size_t key_len = p[at];
    if (at + 1 + key_len > p.size()) {
      fail(std::string("message '") + type + "': key of " + std::to_string(key_len) +
           " bytes past the end of the message (" + std::to_string(p.size()) + " bytes)");
    }
    const std::string_view key(reinterpret_cast<const char*>(p.data() + at + 1), key_len);
    const auto space = key.find(' ');
    if (space == std::string_view::npos || space == 0 || space + 1 == key.size()) {
      fail(std::string("message '") + type + "': key \"" + std::string(key) +
           "\" is not \"type name\"");
    }
    name = std::string(key.substr(space + 1));
    value = value_of(key.substr(0, space), p.subspan(at + 1 + key_len),
                     std::string("message '") + type + "' key '" + name + "'");
  }

  void info(std::span<const std::uint8_t> p, bool multi) {
    Info i;
    i.multi = multi;
    std::size_t at = 0;
    if (multi) {
      need(p, 1, 'M');
      i.continued = p[0] != 0;
      at = 1;
    }
    key_value(p, at, multi ? 'M' : 'I', i.name, i.value);
    visitor_.on_info(i);
  }

  void parameter(std::span<const std::uint8_t> p, bool is_default) {
    Parameter par;
    par.is_default = is_default;
    std::size_t at = 0;
    if (is_default) {
      need(p, 1, 'Q');
      par.default_types = p[0];
      at = 1;
    }
    key_value(p, at, is_default ? 'Q' : 'P', par.name, par.value);
    visitor_.on_parameter(par);
  }

  void subscribe(std::span<const std::uint8_t> p) {
    need(p, 3, 'A');
    if (!definitions_resolved_) {
      resolve_all();
    }
    auto sub = std::make_unique<Subscription>();
    sub->multi_id = p[0];
    sub->msg_id = load<std::uint16_t>(p.data() + 1);
    sub->name = std::string(reinterpret_cast<const char*>(p.data() + 3), p.size() - 3);
    const auto it = formats_.find(sub->name);
    if (it == formats_.end()) {
      fail("subscription 'A' msg_id " + std::to_string(sub->msg_id) + " to unknown format '" +
           sub->name + "'");
    }
    sub->format = &resolve(it->second, 0);
    if (subscriptions_.contains(sub->msg_id)) {
      fail("subscription 'A' msg_id " + std::to_string(sub->msg_id) + " ('" + sub->name +
           "') already in use by '" + subscriptions_[sub->msg_id]->name + "'");
    }
    const Subscription& ref = *sub;
    subscriptions_.emplace(sub->msg_id, std::move(sub));
    visitor_.on_subscription(ref);
  }

  void unsubscribe(std::span<const std::uint8_t> p) {
    need(p, 2, 'R');
    const std::uint16_t id = load<std::uint16_t>(p.data());
    const auto it = subscriptions_.find(id);
    if (it == subscriptions_.end()) {
      fail("remove subscription 'R' of unknown msg_id " + std::to_string(id));
    }
    visitor_.on_unsubscription(*it->second);
    retired_.push_back(std::move(it->second));  // references handed out stay valid
    subscriptions_.erase(it);
  }

  void data(std::span<const std::uint8_t> p) {
    need(p, 2, 'D');
    const std::uint16_t id = load<std::uint16_t>(p.data());
    const auto it = subscriptions_.find(id);
    if (it == subscriptions_.end()) {
      fail("data 'D' of unknown msg_id " + std::to_string(id) + " (no subscription 'A')");
    }
    const Subscription& sub = *it->second;
    const Format& f = *sub.format;
    const auto bytes = p.subspan(2);
    if (bytes.size() > f.size) {
      fail("data 'D' of '" + sub.name + "': " + std::to_string(bytes.size()) +
           " bytes, past the end of its format (" + std::to_string(f.size) + " bytes)");
    }
    if (bytes.size() + f.trailing_padding < f.size) {
      fail("data 'D' of '" + sub.name + "': " + std::to_string(bytes.size()) +
           " bytes, its format has " + std::to_string(f.size) +
           (f.trailing_padding > 0 ? " (" + std::to_string(f.size - f.trailing_padding) +
                                         " without its trailing padding)"
                                   : std::string()));
    }
    visitor_.on_data(DataView(sub, bytes, message_offset_));
  }

  void log_message(std::span<const std::uint8_t> p, bool tagged) {
    const std::size_t fixed = tagged ? 11 : 9;
    need(p, fixed, tagged ? 'C' : 'L');
    LogMessage m;
    m.tagged = tagged;
    m.level = p[0];
    std::size_t at = 1;
    if (tagged) {
      m.tag = load<std::uint16_t>(p.data() + 1);
      at = 3;
    }
    m.timestamp = load<std::uint64_t>(p.data() + at);
    m.text = std::string(reinterpret_cast<const char*>(p.data() + fixed), p.size() - fixed);
    visitor_.on_log_message(m);
  }

  std::istream& in_;
  std::string name_;
  Visitor& visitor_;
  std::unique_ptr<std::uint8_t[]> buffer_;
  std::size_t start_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  std::uint64_t position_ = 0;  // file offset of buffer_[start_]
  std::uint64_t message_offset_ = 0;
  bool first_message_ = true;
  bool definitions_resolved_ = false;
  Header header_;
  FlagBits flags_;
  std::map<std::string, Format, std::less<>> formats_;
  std::map<std::uint16_t, std::unique_ptr<Subscription>> subscriptions_;
  std::vector<std::unique_ptr<Subscription>> retired_;
  std::size_t total_leaves_ = 0;
  ReadResult result_;
};

std::ifstream open(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error(path + ": cannot open for reading");
  }
  return in;
}

class SummaryVisitor : public Visitor {
 public:
  explicit SummaryVisitor(Summary& s) : s_(s) {}
  void on_header(const Header& h) override { s_.header = h; }
  void on_flag_bits(const FlagBits& f) override { s_.flags = f; }
  void on_info(const Info& i) override { (i.multi ? s_.multi_infos : s_.infos).push_back(i); }
  void on_parameter(const Parameter& p) override {
    (p.is_default ? s_.default_parameters : s_.parameters).push_back(p);
  }
  void on_subscription(const Subscription& sub) override {
    index_[sub.msg_id] = s_.topics.size();
    s_.topics.push_back({sub.name, sub.multi_id, sub.msg_id, 0, 0, 0});
  }
  void on_unsubscription(const Subscription& sub) override {
    index_.erase(sub.msg_id);
    ++s_.removed_subscriptions;
  }
  void on_data(const DataView& d) override {
    TopicStats& t = s_.topics[index_.at(d.subscription().msg_id)];
    const std::uint64_t ts = d.timestamp();
    if (t.messages == 0) {
      t.first_timestamp = ts;
    }
    t.last_timestamp = ts;
    ++t.messages;
  }
  void on_log_message(const LogMessage& m) override { s_.log_messages.push_back(m); }
  void on_dropout(std::uint16_t ms) override {
    ++s_.dropouts;
    s_.dropout_ms += ms;
  }
  void on_sync(std::uint64_t /*offset*/) override { ++s_.syncs; }

 private:
  Summary& s_;
  std::map<std::uint16_t, std::size_t> index_;
};

template <typename T>
void push(Column& c, T v) {
  std::get<std::vector<T>>(c.data).push_back(v);
}

ColumnData empty_column(BaseType type) {
  switch (type) {
    case BaseType::Int8:
      return std::vector<std::int8_t>{};
    case BaseType::UInt8:
      return std::vector<std::uint8_t>{};
    case BaseType::Int16:
      return std::vector<std::int16_t>{};
    case BaseType::UInt16:
      return std::vector<std::uint16_t>{};
    case BaseType::Int32:
      return std::vector<std::int32_t>{};
    case BaseType::UInt32:
      return std::vector<std::uint32_t>{};
    case BaseType::Int64:
      return std::vector<std::int64_t>{};
    case BaseType::UInt64:
      return std::vector<std::uint64_t>{};
    case BaseType::Float:
      return std::vector<float>{};
    case BaseType::Double:
      return std::vector<double>{};
    case BaseType::Bool:
      return std::vector<bool>{};
    case BaseType::Char:
    case BaseType::Nested:
      break;
  }
  return std::vector<std::string>{};
}

class ColumnVisitor : public Visitor {
 public:
  ColumnVisitor(std::span<const ColumnRequest> requests, Columns& out)
      : requests_(requests), out_(out) {
    for (const auto& r : requests) {
      TopicColumns t;
      t.topic = r.topic;
      t.multi_id = r.multi_id;
      out_.topics.push_back(std::move(t));
    }
  }
  void on_subscription(const Subscription& sub) override {
    for (std::size_t i = 0; i < requests_.size(); ++i) {
      const auto& r = requests_[i];
      if (r.topic != sub.name || r.multi_id != sub.multi_id) {
        continue;
      }
      TopicColumns& t = out_.topics[i];
      Binding b;
      b.topic = &t;
      b.timestamp = sub.format->find("timestamp");
      if (b.timestamp != nullptr && b.timestamp->type != BaseType::UInt64) {
        b.timestamp = nullptr;
      }
      if (!t.found) {
        for (const auto& field : r.fields) {
          const Leaf* leaf = sub.format->find(field);
          if (leaf == nullptr) {
            std::string have;
            for (const auto& l : sub.format->leaves) {
              have += (have.empty() ? "" : ", ") + l.path;
            }
            throw std::invalid_argument("ulog: topic '" + r.topic + "' has no field '" + field +
                                        "' (fields: " + have + ")");
          }
          t.columns.push_back({field, leaf->type, empty_column(leaf->type)});
        }
      }
      for (std::size_t c = 0; c < r.fields.size(); ++c) {
        const Leaf* leaf = sub.format->find(r.fields[c]);
        if (leaf == nullptr || leaf->type != t.columns[c].type) {
          throw std::invalid_argument("ulog: topic '" + r.topic + "' field '" + r.fields[c] +
                                      "' changes type when subscribed again");
        }
        b.leaves.push_back(leaf);
      }
      t.found = true;
      bindings_[sub.msg_id].push_back(std::move(b));
    }
  }
  void on_unsubscription(const Subscription& sub) override { bindings_.erase(sub.msg_id); }
  void on_data(const DataView& d) override {
    const auto it = bindings_.find(d.subscription().msg_id);
    if (it == bindings_.end()) {
      return;
    }
    const std::uint8_t* base = d.bytes().data();
    for (const Binding& b : it->second) {
      b.topic->timestamp.push_back(
          b.timestamp == nullptr ? 0 : load<std::uint64_t>(base + b.timestamp->offset));
      for (std::size_t c = 0; c < b.leaves.size(); ++c) {
        append(b.topic->columns[c], *b.leaves[c], base + b.leaves[c]->offset);
      }
    }
  }

 private:
  struct Binding {
    TopicColumns* topic = nullptr;
    const Leaf* timestamp = nullptr;
    std::vector<const Leaf*> leaves;
  };
  static void append(Column& c, const Leaf& leaf, const std::uint8_t* p) {
    switch (leaf.type) {
      case BaseType::Int8:
        push(c, load<std::int8_t>(p));
        break;
      case BaseType::UInt8:
        push(c, load<std::uint8_t>(p));
        break;
      case BaseType::Int16:
        push(c, load<std::int16_t>(p));
        break;
      case BaseType::UInt16:
        push(c, load<std::uint16_t>(p));
        break;
      case BaseType::Int32:
        push(c, load<std::int32_t>(p));
        break;
      case BaseType::UInt32:
        push(c, load<std::uint32_t>(p));
        break;
      case BaseType::Int64:
        push(c, load<std::int64_t>(p));
        break;
      case BaseType::UInt64:
        push(c, load<std::uint64_t>(p));
        break;
      case BaseType::Float:
        push(c, load<float>(p));
        break;
      case BaseType::Double:
        push(c, load<double>(p));
        break;
      case BaseType::Bool:
        push(c, *p != 0);
        break;
      case BaseType::Char:
      case BaseType::Nested:
        push(c, text_at(p, leaf.count));
        break;
    }
  }
  std::span<const ColumnRequest> requests_;
  Columns& out_;
  std::map<std::uint16_t, std::vector<Binding>> bindings_;
};

}  // namespace

ReadResult read(std::istream& in, const std::string& name, Visitor& visitor) {
  Parser parser(in, name, visitor);
  return parser.run();
}

ReadResult read(const std::string& path, Visitor& visitor) {
  auto in = open(path);
  return read(in, path, visitor);
}

Summary summarize(std::istream& in, const std::string& name) {
  Summary s;
  SummaryVisitor v(s);
  Parser parser(in, name, v);
  s.result = parser.run();
  s.formats = parser.formats();
  return s;
}

Summary summarize(const std::string& path) {
  auto in = open(path);
  return summarize(in, path);
}

const TopicStats* Summary::topic(std::string_view name, std::uint8_t multi_id) const {
  for (const auto& t : topics) {
    if (t.name == name && t.multi_id == multi_id) {
      return &t;
    }
  }
  return nullptr;
}

const Parameter* Summary::parameter(std::string_view name) const {
  for (auto it = parameters.rbegin(); it != parameters.rend(); ++it) {
    if (it->name == name) {
      return &*it;
    }
  }
  return nullptr;
}

const Info* Summary::info(std::string_view name) const {
  for (const auto& i : infos) {
    if (i.name == name) {
      return &i;
    }
  }
  return nullptr;
}

std::size_t Column::size() const {
  return std::visit([](const auto& v) { return v.size(); }, data);
}

double Column::number(std::size_t i) const {
  return std::visit(
      [&](const auto& v) -> double {
        using T = typename std::decay_t<decltype(v)>::value_type;
        if constexpr (std::is_same_v<T, std::string>) {
          throw std::invalid_argument("ulog: column " + field + " holds text");
        } else {
          return static_cast<double>(v.at(i));
        }
      },
      data);
}

const Column& TopicColumns::column(std::string_view field) const {
  for (const auto& c : columns) {
    if (c.field == field) {
      return c;
    }
  }
  throw std::out_of_range("ulog: topic '" + topic + "': field '" + std::string(field) +
                          "' was not requested");
}

Columns read_columns(std::istream& in, const std::string& name,
                     std::span<const ColumnRequest> requests) {
  Columns out;
  ColumnVisitor v(requests, out);
  out.result = read(in, name, v);
  return out;
}

Columns read_columns(const std::string& path, std::span<const ColumnRequest> requests) {
  auto in = open(path);
  return read_columns(in, path, requests);
}

}  // namespace supertwist::ulog
