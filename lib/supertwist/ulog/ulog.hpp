// PX4 ULog reader: a streaming parser of the self-describing flight log format of PX4, following
// PX4's "ULog File Format" documentation.
//
// File layout (all multi-byte values little-endian):
//   header (16 bytes): magic "ULog" 0x01 0x12 0x35 | version (1 byte) | timestamp [us] (uint64)
//   then messages, each: msg_size (uint16, bytes after this 3-byte header) | msg_type (char) |
//   msg_size bytes of payload. The definitions section ('B' first, then 'F', 'I', 'M', 'P', 'Q')
//   ends at the first 'A'; the data section holds 'A', 'R', 'D', 'I', 'M', 'P', 'Q', 'L', 'C',
//   'O', 'S'. Message types this reader does not know are skipped (counted in unknown_messages).
//
// The file is read in 64 KiB chunks (kChunkSize) into one fixed buffer of 128 KiB + 3 bytes (room
// for the largest message, 3 + 65535 bytes, next to a partly consumed chunk), never as a whole: a
// visitor sees each message as it is parsed, and read_columns() keeps only the topics and fields
// it is asked for.
//
// Errors: a log cut short (the logger stopped mid-message) is read up to its last whole message and
// reported through ReadResult::truncated and ReadResult::warning. Anything else that does not
// follow the format throws ParseError, whose message names the file, the byte offset of the
// offending message and what is wrong.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <istream>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace supertwist::ulog {

inline constexpr std::size_t kHeaderSize = 16;
inline constexpr std::size_t kMessageHeaderSize = 3;
inline constexpr std::size_t kChunkSize = std::size_t{64} * 1024;
/// Incompatible flag bit 0 of byte 0: data appended to the log (appended_offsets are valid).
inline constexpr std::uint8_t kIncompatDataAppended = 0x01;
/// Compatible flag bit 0 of byte 0: the log holds default-parameter messages 'Q'.
inline constexpr std::uint8_t kCompatDefaultParameters = 0x01;

/// A malformed log: what() is "<file>: offset <N>: <what is wrong>".
class ParseError : public std::runtime_error {
 public:
  ParseError(const std::string& file, std::uint64_t offset, const std::string& what);
  [[nodiscard]] std::uint64_t offset() const { return offset_; }

 private:
  std::uint64_t offset_;
};

/// The scalar types of a field. Nested is a field whose type is another format.
enum class BaseType : std::uint8_t {
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Int64,
  UInt64,
  Float,
  Double,
  Bool,
  Char,
  Nested
};
/// Size of one element of a scalar type [bytes] (0 for Nested).
std::size_t base_size(BaseType type);
/// The C name of a scalar type ("uint8_t", "float", ...; "nested" for Nested).
std::string_view base_name(BaseType type);

/// One field of a format definition as written: "type name" or "type[count] name".
struct Field {
  std::string name;
  std::string type_name;  ///< "float", "char", or the name of a nested format
  BaseType type = BaseType::UInt8;
  std::size_t count = 1;  ///< array length (1 for a scalar)
  bool is_array = false;
  std::size_t offset = 0;  ///< from the start of the message's data [bytes] (set on resolve)
  std::size_t size = 0;    ///< count * element size [bytes] (set on resolve)
  [[nodiscard]] bool is_padding() const { return name.starts_with("_padding"); }
};

/// One scalar value inside a message, with its full path: "x", "q[2]", "esc[1].esc_rpm".
/// Arrays of char are one leaf (a string of count bytes, without a terminating NUL).
struct Leaf {
  std::string path;
  BaseType type = BaseType::UInt8;
  std::size_t offset = 0;  ///< [bytes] from the start of the message's data
  std::size_t count = 1;   ///< > 1 only for a char array
};

/// A format 'F': "name:type field;type field;...". size, leaves and trailing_padding are known
/// once every nested type it uses is defined (resolved).
struct Format {
  std::string name;
  std::vector<Field> fields;
  std::size_t size = 0;              ///< [bytes]
  std::size_t trailing_padding = 0;  ///< bytes of top-level _padding fields at the end [bytes]
  std::vector<Leaf> leaves;          ///< every non-padding scalar, nested formats flattened
  bool resolved = false;
  std::uint64_t file_offset = 0;  ///< where its 'F' message starts
  /// The leaf with this path, or nullptr.
  [[nodiscard]] const Leaf* find(std::string_view path) const;
};

struct Header {
  std::uint8_t version = 0;
  std::uint64_t timestamp = 0;  ///< logging start [us]
};

/// Flag bits 'B' (absent in old logs: every flag zero).
struct FlagBits {
  std::array<std::uint8_t, 8> compat{};
  std::array<std::uint8_t, 8> incompat{};
  std::array<std::uint64_t, 3> appended_offsets{};  ///< file offsets, 0 = unused
  [[nodiscard]] bool data_appended() const { return (incompat[0] & kIncompatDataAppended) != 0; }
};

/// A typed value of an info, multi-info or parameter message: its key "type name" decoded.
struct Value {
  std::string type;  ///< as written, e.g. "int32_t", "char[12]", "float"
  BaseType base = BaseType::UInt8;
  std::size_t count = 1;
  bool is_array = false;
  std::vector<std::uint8_t> raw;  ///< count * base_size(base) bytes
  /// A char array as text.
  [[nodiscard]] std::string text() const;
  /// Element i as a double (any numeric or bool type).
  [[nodiscard]] double number(std::size_t i = 0) const;
};

/// 'I' info (multi = false) or 'M' multi-info (multi = true; continued: this value continues the
/// previous one of the same key).
struct Info {
  std::string name;
  Value value;
  bool multi = false;
  bool continued = false;
};

/// 'P' parameter (default_types = 0) or 'Q' default parameter (default_types: bit 0 system-wide
/// default, bit 1 default of the current configuration).
struct Parameter {
  std::string name;
  Value value;
  bool is_default = false;
  std::uint8_t default_types = 0;
};

/// 'A' add subscription: a topic (format) instance logged under msg_id.
struct Subscription {
  std::uint8_t multi_id = 0;
  std::uint16_t msg_id = 0;
  std::string name;
  const Format* format = nullptr;  ///< resolved format, valid while the reader lives
};

/// 'L' logged string (tagged = false) or 'C' tagged logged string.
struct LogMessage {
  std::uint8_t level = 0;  ///< '0' (emergency) .. '7' (debug), as in syslog
  bool tagged = false;
  std::uint16_t tag = 0;
  std::uint64_t timestamp = 0;  ///< [us]
  std::string text;
};

/// One 'D' message, decoded on demand through the subscription's format. bytes may be shorter
/// than format->size by the format's trailing padding (which PX4 does not write).
class DataView {
 public:
  DataView(const Subscription& subscription, std::span<const std::uint8_t> bytes,
           std::uint64_t file_offset)
      : subscription_(&subscription), bytes_(bytes), file_offset_(file_offset) {}
  [[nodiscard]] const Subscription& subscription() const { return *subscription_; }
  [[nodiscard]] const Format& format() const { return *subscription_->format; }
  [[nodiscard]] std::span<const std::uint8_t> bytes() const { return bytes_; }
  [[nodiscard]] std::uint64_t file_offset() const { return file_offset_; }
  /// The "timestamp" field [us] (0 if the format has none).
  [[nodiscard]] std::uint64_t timestamp() const;
  /// A leaf's value as a double (numeric and bool leaves).
  [[nodiscard]] double number(const Leaf& leaf) const;
  /// A char-array leaf's text (up to the first NUL).
  [[nodiscard]] std::string text(const Leaf& leaf) const;
  /// A leaf's value as exactly its type T (T must match leaf.type's size).
  template <typename T>
  [[nodiscard]] T get(const Leaf& leaf) const;

 private:
  const Subscription* subscription_;
  std::span<const std::uint8_t> bytes_;
  std::uint64_t file_offset_;
};

/// Callbacks of the streaming reader, one per message, in file order. Every reference is valid
/// only during the call (formats and subscriptions: while the reader lives).
class Visitor {
 public:
  Visitor() = default;
  Visitor(const Visitor&) = default;
  Visitor& operator=(const Visitor&) = default;
  Visitor(Visitor&&) = default;
  Visitor& operator=(Visitor&&) = default;
  virtual ~Visitor() = default;
  virtual void on_header(const Header& /*header*/) {}
  virtual void on_flag_bits(const FlagBits& /*flags*/) {}
  virtual void on_format(const Format& /*format*/) {}  ///< as parsed (not yet resolved)
  virtual void on_info(const Info& /*info*/) {}
  virtual void on_parameter(const Parameter& /*parameter*/) {}
  virtual void on_subscription(const Subscription& /*subscription*/) {}
  virtual void on_unsubscription(const Subscription& /*subscription*/) {}
  virtual void on_data(const DataView& /*data*/) {}
  virtual void on_log_message(const LogMessage& /*message*/) {}
  virtual void on_dropout(std::uint16_t /*duration_ms*/) {}
  virtual void on_sync(std::uint64_t /*file_offset*/) {}
};

/// What a whole read saw besides the messages themselves.
struct ReadResult {
  std::uint64_t bytes_read = 0;        ///< offset after the last whole message [bytes]
  std::uint64_t messages = 0;          ///< whole messages read (header excluded)
  std::uint64_t unknown_messages = 0;  ///< messages of a type this reader does not know, skipped
  bool truncated = false;              ///< the log ends inside a message
  std::string warning;                 ///< why, when truncated (empty otherwise)
};

/// Stream the log in `path` through `visitor`. Throws ParseError (malformed log) or
/// std::runtime_error (cannot open/read the file).
ReadResult read(const std::string& path, Visitor& visitor);
/// The same from a stream; `name` is the file name errors report.
ReadResult read(std::istream& in, const std::string& name, Visitor& visitor);

/// Everything in a log but its data, with per-subscription message counts.
struct TopicStats {
  std::string name;
  std::uint8_t multi_id = 0;
  std::uint16_t msg_id = 0;
  std::uint64_t messages = 0;
  std::uint64_t first_timestamp = 0;  ///< [us]
  std::uint64_t last_timestamp = 0;   ///< [us]
};
struct Summary {
  Header header;
  FlagBits flags;
  std::map<std::string, Format, std::less<>> formats;
  std::vector<TopicStats> topics;             ///< one per 'A', in file order
  std::vector<Info> infos;                    ///< 'I'
  std::vector<Info> multi_infos;              ///< 'M', continued values not merged
  std::vector<Parameter> parameters;          ///< 'P', in file order (changes included)
  std::vector<Parameter> default_parameters;  ///< 'Q'
  std::vector<LogMessage> log_messages;       ///< 'L' and 'C'
  std::uint64_t dropouts = 0;
  std::uint64_t dropout_ms = 0;  ///< total duration [ms]
  std::uint64_t syncs = 0;
  std::uint64_t removed_subscriptions = 0;
  ReadResult result;
  /// The stats of a topic instance, or nullptr.
  [[nodiscard]] const TopicStats* topic(std::string_view name, std::uint8_t multi_id = 0) const;
  /// The last value of a parameter 'P' (the one in force at the end of the log), or nullptr.
  [[nodiscard]] const Parameter* parameter(std::string_view name) const;
  /// The info 'I' with this key name, or nullptr.
  [[nodiscard]] const Info* info(std::string_view name) const;
};
Summary summarize(const std::string& path);
Summary summarize(std::istream& in, const std::string& name);

/// Typed column storage: one vector of the leaf's type (char arrays: strings).
using ColumnData =
    std::variant<std::vector<std::int8_t>, std::vector<std::uint8_t>, std::vector<std::int16_t>,
                 std::vector<std::uint16_t>, std::vector<std::int32_t>, std::vector<std::uint32_t>,
                 std::vector<std::int64_t>, std::vector<std::uint64_t>, std::vector<float>,
                 std::vector<double>, std::vector<bool>, std::vector<std::string>>;
struct Column {
  std::string field;  ///< leaf path
  BaseType type = BaseType::UInt8;
  ColumnData data;
  [[nodiscard]] std::size_t size() const;
  /// Row i as a double (numeric and bool columns).
  [[nodiscard]] double number(std::size_t i) const;
};

/// A topic instance and the leaves wanted from it.
struct ColumnRequest {
  std::string topic;
  std::uint8_t multi_id = 0;
  std::vector<std::string> fields;  ///< leaf paths, e.g. "hover_thrust", "q[0]"
};
/// The columns of one request, row i of every column from the same message.
struct TopicColumns {
  std::string topic;
  std::uint8_t multi_id = 0;
  bool found = false;                    ///< the log subscribed this topic instance
  std::vector<std::uint64_t> timestamp;  ///< [us]
  std::vector<Column> columns;           ///< in request order
  /// The column of a field (throws std::out_of_range naming it if it was not requested).
  [[nodiscard]] const Column& column(std::string_view field) const;
};
struct Columns {
  std::vector<TopicColumns> topics;  ///< in request order
  ReadResult result;
};
/// Read only the requested topics and fields. A field the topic's format lacks throws
/// std::invalid_argument naming the topic, the field and the fields it has.
Columns read_columns(const std::string& path, std::span<const ColumnRequest> requests);
Columns read_columns(std::istream& in, const std::string& name,
                     std::span<const ColumnRequest> requests);

}  // namespace supertwist::ulog
