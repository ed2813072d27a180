// The ULog reader on synthetic logs built byte by byte: every message type, the streaming buffer's
// chunk boundaries, a truncated log, appended data, and each kind of malformed input.
#include "supertwist/ulog/ulog.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "ulog_builder.hpp"

namespace supertwist::ulog {
namespace {

using namespace supertwist::test;  // LogBuilder, bytes_of, u8, u16, u64

// Records every callback.
struct Recorder : Visitor {
  Header header;
  FlagBits flags;
  std::vector<std::string> formats;
  std::vector<Info> infos;
  std::vector<Parameter> params;
  std::vector<Subscription> subs;
  std::vector<std::uint16_t> removed;
  std::vector<std::vector<std::uint8_t>> data;
  std::vector<std::uint64_t> data_timestamps;
  std::vector<double> first_leaf_after_timestamp;
  std::vector<LogMessage> logs;
  std::vector<std::uint16_t> dropouts;
  std::vector<std::uint64_t> syncs;
  void on_header(const Header& h) override { header = h; }
  void on_flag_bits(const FlagBits& f) override { flags = f; }
  void on_format(const Format& f) override { formats.push_back(f.name); }
  void on_info(const Info& i) override { infos.push_back(i); }
  void on_parameter(const Parameter& p) override { params.push_back(p); }
  void on_subscription(const Subscription& s) override { subs.push_back(s); }
  void on_unsubscription(const Subscription& s) override { removed.push_back(s.msg_id); }
  void on_data(const DataView& d) override {
    data.emplace_back(d.bytes().begin(), d.bytes().end());
    data_timestamps.push_back(d.timestamp());
    if (d.format().leaves.size() > 1) {
      first_leaf_after_timestamp.push_back(d.number(d.format().leaves[1]));
    }
  }
  void on_log_message(const LogMessage& m) override { logs.push_back(m); }
  void on_dropout(std::uint16_t ms) override { dropouts.push_back(ms); }
  void on_sync(std::uint64_t offset) override { syncs.push_back(offset); }
};

ReadResult read_log(const LogBuilder& log, Visitor& v) {
  std::istringstream in(log.bytes);
  return read(in, "test.ulg", v);
}

// The ParseError's message for a log, or "" when it reads.
std::string error_of(const LogBuilder& log) {
  Visitor v;
  try {
    read_log(log, v);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "";
}

const std::string kPos =
    "vehicle_pos:uint64_t timestamp;float x;float y;uint8_t valid;"
    "uint8_t[3] _padding0;";

std::string pos_data(std::uint64_t t, float x, float y, std::uint8_t valid) {
  return u64(t) + bytes_of(x) + bytes_of(y) + u8(valid);  // trailing padding not written
}

TEST(UlogHeader, ReadsVersionAndTimestamp) {
  Recorder r;
  const auto result = read_log(LogBuilder(1, 987654321), r);
  EXPECT_EQ(r.header.version, 1);
  EXPECT_EQ(r.header.timestamp, 987654321U);
  EXPECT_EQ(result.messages, 0U);
  EXPECT_EQ(result.bytes_read, 16U);
  EXPECT_FALSE(result.truncated);
}

TEST(UlogHeader, BadMagicShortFileAndNewerVersionAreErrors) {
  LogBuilder bad;
  bad.bytes[3] = 'X';
  const auto e = error_of(bad);
  EXPECT_NE(e.find("test.ulg: offset 0: not a ULog file: bad magic"), std::string::npos) << e;
  LogBuilder shortlog;
  shortlog.bytes.resize(10);
  EXPECT_NE(error_of(shortlog).find("10 bytes, the header needs 16"), std::string::npos);
  EXPECT_NE(error_of(LogBuilder(2)).find("ULog version 2 not supported"), std::string::npos);
}

TEST(UlogFlagBits, ReadsCompatIncompatAndOffsets) {
  LogBuilder log;
  log.flags(kCompatDefaultParameters, 0);
  Recorder r;
  read_log(log, r);
  EXPECT_EQ(r.flags.compat[0], 1);
  EXPECT_FALSE(r.flags.data_appended());
}

TEST(UlogFlagBits, UnknownIncompatibleBitIsRefused) {
  LogBuilder log;
  log.flags(0, 0x02);
  const auto e = error_of(log);
  EXPECT_NE(e.find("test.ulg: offset 16: unknown incompatible flag bits 0x2 in byte 0"),
            std::string::npos)
      << e;
  LogBuilder log2;
  log2.flags(0, 0x80, {}, 5);
  EXPECT_NE(error_of(log2).find("0x80 in byte 5"), std::string::npos);
}

TEST(UlogFlagBits, MustBeTheFirstMessageAndWhole) {
  LogBuilder late;
  late.format("a:uint8_t x;").flags(0, 0);
  EXPECT_NE(error_of(late).find("flag bits message 'B' after other messages"), std::string::npos);
  LogBuilder small;
  small.msg('B', std::string(20, '\0'));
  EXPECT_NE(error_of(small).find("message 'B' of 20 bytes is shorter than its fixed part (40"),
            std::string::npos);
}

TEST(UlogFlagBits, AppendedDataIsReadAfterACutMessage) {
  // The logger was stopped in the middle of a 'D'; data was appended at the file's end, whose
  // offset the flag bits give. The cut message is skipped, the appended one read.
  LogBuilder log;
  const std::size_t flags_at = log.size();
  log.flags(0, kIncompatDataAppended).format(kPos).add(0, 7, "vehicle_pos");
  log.data(7, pos_data(100, 1.0F, 2.0F, 1));
  const std::string cut = LogBuilder().data(7, pos_data(200, 3.0F, 4.0F, 1)).bytes.substr(16, 9);
  log.bytes += cut;
  const std::uint64_t appended = log.size();
  log.data(7, pos_data(300, 5.0F, 6.0F, 0));
  std::memcpy(log.bytes.data() + flags_at + 3 + 16, &appended, 8);
  Recorder r;
  const auto result = read_log(log, r);
  EXPECT_TRUE(r.flags.data_appended());
  EXPECT_EQ(r.flags.appended_offsets[0], appended);
  ASSERT_EQ(r.data_timestamps.size(), 2U);
  EXPECT_EQ(r.data_timestamps[0], 100U);
  EXPECT_EQ(r.data_timestamps[1], 300U);
  EXPECT_FALSE(result.truncated);
  EXPECT_EQ(result.bytes_read, log.size());
}

TEST(UlogFormat, NestedArraysCharsAndPaddingFlattenToLeaves) {
  LogBuilder log;
  log.format("esc_report:int32_t rpm;float[2] current;")
      .format(
          "esc_status:uint64_t timestamp;char[4] tag;bool armed;uint8_t[3] _padding0;"
          "esc_report[2] esc;int16_t count;double total;uint8_t[6] _padding1;")
      .add(1, 3, "esc_status");
  std::string d =
      u64(55) + std::string("ab\0\0", 4) + u8(2) + std::string(3, '\0');  // bool 2: true
  d += bytes_of<std::int32_t>(-1500) + bytes_of(0.5F) + bytes_of(0.25F);
  d += bytes_of<std::int32_t>(1600) + bytes_of(1.5F) + bytes_of(1.25F);
  d += bytes_of<std::int16_t>(-7) + bytes_of(3.5);
  log.data(3, d);

  struct V : Visitor {
    std::optional<Format> f;  // a copy: the reader's formats live only while it reads
    std::vector<std::string> paths;
    std::string tag;
    bool armed = false;
    std::int32_t rpm1 = 0;
    double current0_1 = 0;
    std::int16_t count = 0;
    double total = 0;
    void on_subscription(const Subscription& s) override { f = *s.format; }
    void on_data(const DataView& d) override {
      for (const auto& l : d.format().leaves) {
        paths.push_back(l.path);
      }
      tag = d.text(*d.format().find("tag"));
      armed = d.get<bool>(*d.format().find("armed"));
      rpm1 = d.get<std::int32_t>(*d.format().find("esc[1].rpm"));
      current0_1 = d.number(*d.format().find("esc[0].current[1]"));
      count = d.get<std::int16_t>(*d.format().find("count"));
      total = d.get<double>(*d.format().find("total"));
    }
  } v;
  std::istringstream in(log.bytes);
  read(in, "t.ulg", v);
  ASSERT_TRUE(v.f.has_value());
  EXPECT_EQ(v.f->size, 8U + 4 + 1 + 3 + 2 * 12 + 2 + 8 + 6);
  EXPECT_EQ(v.f->trailing_padding, 6U);
  const std::vector<std::string> want = {"timestamp",
                                         "tag",
                                         "armed",
                                         "esc[0].rpm",
                                         "esc[0].current[0]",
                                         "esc[0].current[1]",
                                         "esc[1].rpm",
                                         "esc[1].current[0]",
                                         "esc[1].current[1]",
                                         "count",
                                         "total"};
  EXPECT_EQ(v.paths, want);
  EXPECT_EQ(v.f->find("esc[1].rpm")->offset, 28U);
  EXPECT_EQ(v.f->find("total")->offset, 42U);
  EXPECT_EQ(v.tag, "ab");
  EXPECT_TRUE(v.armed);
  EXPECT_EQ(v.rpm1, 1600);
  EXPECT_DOUBLE_EQ(v.current0_1, 0.25);
  EXPECT_EQ(v.count, -7);
  EXPECT_DOUBLE_EQ(v.total, 3.5);
  EXPECT_THROW((void)v.f->leaves.at(99), std::out_of_range);
}

TEST(UlogData, TypedValuesTrailingPaddingOmittedRemoveAndResubscribe) {
  LogBuilder log;
  log.flags(0, 0).format(kPos).add(0, 1, "vehicle_pos").add(1, 2, "vehicle_pos");
  log.data(1, pos_data(10, 1.5F, -2.5F, 1));
  log.data(2, pos_data(11, 7.0F, 8.0F, 0) + std::string(3, '\0'));  // padding written: also fine
  log.msg('R', u16(1));
  log.add(0, 1, "vehicle_pos").data(1, pos_data(12, 9.0F, 9.5F, 1));
  Recorder r;
  const auto result = read_log(log, r);
  ASSERT_EQ(r.subs.size(), 3U);
  EXPECT_EQ(r.subs[1].multi_id, 1);
  EXPECT_EQ(r.subs[1].msg_id, 2);
  EXPECT_EQ(r.subs[1].name, "vehicle_pos");
  EXPECT_EQ(r.removed, std::vector<std::uint16_t>{1});
  EXPECT_EQ(r.data_timestamps, (std::vector<std::uint64_t>{10, 11, 12}));
  EXPECT_EQ(r.first_leaf_after_timestamp, (std::vector<double>{1.5, 7.0, 9.0}));
  EXPECT_EQ(r.data[0].size(), 17U);
  EXPECT_EQ(r.data[1].size(), 20U);
  EXPECT_EQ(result.messages, 9U);
}

TEST(UlogData, ColumnsHoldOnlyTheRequestedTopicAndFieldsTyped) {
  LogBuilder log;
  log.format(kPos).format("other:uint64_t timestamp;double v;");
  log.add(0, 1, "vehicle_pos").add(0, 2, "other");
  for (int i = 0; i < 5; ++i) {
    log.data(1, pos_data(100 + i, static_cast<float>(i), 0.0F, static_cast<std::uint8_t>(i % 2)));
    log.data(2, u64(200 + i) + bytes_of(0.1 * i));
  }
  const std::vector<ColumnRequest> req = {{"vehicle_pos", 0, {"x", "valid"}},
                                          {"missing_topic", 0, {"x"}}};
  std::istringstream in(log.bytes);
  const auto cols = read_columns(in, "t.ulg", req);
  ASSERT_EQ(cols.topics.size(), 2U);
  const auto& t = cols.topics[0];
  EXPECT_TRUE(t.found);
  EXPECT_EQ(t.timestamp, (std::vector<std::uint64_t>{100, 101, 102, 103, 104}));
  ASSERT_EQ(t.columns.size(), 2U);
  EXPECT_EQ(t.column("x").type, BaseType::Float);
  EXPECT_EQ(std::get<std::vector<float>>(t.column("x").data), (std::vector<float>{0, 1, 2, 3, 4}));
  EXPECT_EQ(std::get<std::vector<std::uint8_t>>(t.column("valid").data),
            (std::vector<std::uint8_t>{0, 1, 0, 1, 0}));
  EXPECT_DOUBLE_EQ(t.column("x").number(3), 3.0);
  EXPECT_THROW((void)t.column("y"), std::out_of_range);
  EXPECT_FALSE(cols.topics[1].found);
  EXPECT_TRUE(cols.topics[1].columns.empty());

  const std::vector<ColumnRequest> bad = {{"vehicle_pos", 0, {"z"}}};
  std::istringstream in2(log.bytes);
  try {
    (void)read_columns(in2, "t.ulg", bad);
    FAIL() << "an unknown field must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "ulog: topic 'vehicle_pos' has no field 'z' (fields: timestamp, x, y, valid)");
  }
}

TEST(UlogInfo, InfoMultiInfoParametersAndDefaults) {
  LogBuilder log;
  log.flags(kCompatDefaultParameters, 0);
  log.key_value('I', "", "char[7] sys_name", "PX4_SIM");
  log.key_value('I', "", "uint32_t ver_hw_rev", bytes_of<std::uint32_t>(0xdeadbeef));
  log.key_value('M', u8(0), "char[5] perf", "hello");
  log.key_value('M', u8(1), "char[3] perf", "abc");
  log.key_value('P', "", "float MPC_THR_HOVER", bytes_of(0.5F));
  log.key_value('P', "", "int32_t SYS_AUTOSTART", bytes_of<std::int32_t>(10017));
  log.key_value('Q', u8(3), "float MPC_THR_HOVER", bytes_of(0.4F));
  log.key_value('I', "", "float[2] pair", bytes_of(1.0F) + bytes_of(2.0F));
  Recorder r;
  read_log(log, r);
  ASSERT_EQ(r.infos.size(), 5U);
  EXPECT_EQ(r.infos[0].name, "sys_name");
  EXPECT_EQ(r.infos[0].value.type, "char[7]");
  EXPECT_EQ(r.infos[0].value.text(), "PX4_SIM");
  EXPECT_DOUBLE_EQ(r.infos[1].value.number(), 3735928559.0);
  EXPECT_TRUE(r.infos[2].multi);
  EXPECT_FALSE(r.infos[2].continued);
  EXPECT_TRUE(r.infos[3].continued);
  EXPECT_EQ(r.infos[3].value.text(), "abc");
  EXPECT_DOUBLE_EQ(r.infos[4].value.number(1), 2.0);
  EXPECT_THROW((void)r.infos[4].value.number(2), std::out_of_range);
  ASSERT_EQ(r.params.size(), 3U);
  EXPECT_EQ(r.params[0].name, "MPC_THR_HOVER");
  EXPECT_EQ(r.params[0].value.base, BaseType::Float);
  EXPECT_FLOAT_EQ(static_cast<float>(r.params[0].value.number()), 0.5F);
  EXPECT_EQ(r.params[1].value.base, BaseType::Int32);
  EXPECT_EQ(r.params[1].value.number(), 10017.0);
  EXPECT_TRUE(r.params[2].is_default);
  EXPECT_EQ(r.params[2].default_types, 3);
  EXPECT_FLOAT_EQ(static_cast<float>(r.params[2].value.number()), 0.4F);

  std::istringstream in(log.bytes);
  const auto s = summarize(in, "t.ulg");
  ASSERT_NE(s.info("sys_name"), nullptr);
  EXPECT_EQ(s.info("sys_name")->value.text(), "PX4_SIM");
  ASSERT_NE(s.parameter("SYS_AUTOSTART"), nullptr);
  EXPECT_EQ(s.multi_infos.size(), 2U);
  EXPECT_EQ(s.default_parameters.size(), 1U);
}

TEST(UlogInfo, MalformedKeysAndValuesAreErrors) {
  LogBuilder wrong_size;
  wrong_size.key_value('P', "", "float MPC_THR_HOVER", bytes_of(0.5));
  EXPECT_NE(error_of(wrong_size)
                .find("offset 16: message 'P' key 'MPC_THR_HOVER': value of 8 bytes, its type "
                      "float has 4"),
            std::string::npos)
      << error_of(wrong_size);
  LogBuilder no_space;
  no_space.key_value('I', "", "sys_name", "x");
  EXPECT_NE(error_of(no_space).find("key \"sys_name\" is not \"type name\""), std::string::npos);
  LogBuilder long_key;
  long_key.msg('I', u8(50) + "char[1] a");
  EXPECT_NE(error_of(long_key).find("key of 50 bytes past the end of the message"),
            std::string::npos);
  LogBuilder nested;
  nested.key_value('I', "", "thing x", "abc");
  EXPECT_NE(error_of(nested).find("type 'thing' is not a scalar type"), std::string::npos);
}

TEST(UlogStrings, LoggedAndTaggedStringsDropoutsAndSync) {
  LogBuilder log;
  log.msg('L', u8('6') + u64(5000) + "takeoff");
  log.msg('C', u8('4') + u16(42) + u64(6000) + "battery low");
  log.msg('O', u16(250));
  const std::size_t sync_at = log.size();
  log.msg('S', std::string("\x2f\x73\x13\x20\x25\x0c\xbb\x12", 8));
  log.msg('X', "future message type");
  Recorder r;
  const auto result = read_log(log, r);
  ASSERT_EQ(r.logs.size(), 2U);
  EXPECT_EQ(r.logs[0].level, '6');
  EXPECT_FALSE(r.logs[0].tagged);
  EXPECT_EQ(r.logs[0].timestamp, 5000U);
  EXPECT_EQ(r.logs[0].text, "takeoff");
  EXPECT_TRUE(r.logs[1].tagged);
  EXPECT_EQ(r.logs[1].tag, 42);
  EXPECT_EQ(r.logs[1].timestamp, 6000U);
  EXPECT_EQ(r.logs[1].text, "battery low");
  EXPECT_EQ(r.dropouts, std::vector<std::uint16_t>{250});
  EXPECT_EQ(r.syncs, std::vector<std::uint64_t>{sync_at});
  EXPECT_EQ(result.unknown_messages, 1U);
  EXPECT_EQ(result.messages, 5U);

  LogBuilder bad_sync;
  bad_sync.msg('S', std::string(8, '\0'));
  EXPECT_NE(error_of(bad_sync).find("sync message 'S' without the sync magic"), std::string::npos);
  LogBuilder short_log;
  short_log.msg('C', u8('4') + u16(1));
  EXPECT_NE(error_of(short_log).find("message 'C' of 3 bytes is shorter than its fixed part (11"),
            std::string::npos);
}

TEST(UlogTruncated, ReadsUpToTheLastWholeMessageWithAWarning) {
  LogBuilder log;
  log.format(kPos).add(0, 1, "vehicle_pos");
  for (int i = 0; i < 3; ++i) {
    log.data(1, pos_data(i, 0, 0, 0));
  }
  const std::size_t whole = log.size();
  log.data(1, pos_data(3, 0, 0, 0));
  for (const std::size_t cut : {whole + 1, whole + 3, whole + 10}) {
    LogBuilder t = log;
    t.bytes.resize(cut);
    Recorder r;
    const auto result = read_log(t, r);
    EXPECT_TRUE(result.truncated) << cut;
    EXPECT_EQ(result.bytes_read, whole);
    EXPECT_EQ(r.data.size(), 3U);
    EXPECT_NE(result.warning.find("test.ulg: truncated at offset " + std::to_string(whole)),
              std::string::npos)
        << result.warning;
  }
  Recorder r;
  const auto result = read_log(log, r);
  EXPECT_FALSE(result.truncated);
  EXPECT_TRUE(result.warning.empty());
  EXPECT_EQ(r.data.size(), 4U);
}

TEST(UlogStreaming, MessagesAcrossChunkBoundariesAndTheLargestMessage) {
  // 65535-byte messages (the largest a 16-bit size allows) and small ones around them, so that
  // messages straddle every chunk boundary of the reader's buffer.
  LogBuilder log;
  log.format("big:uint64_t timestamp;uint8_t[65525] blob;")
      .format("small:uint64_t timestamp;uint16_t k;");
  log.add(0, 1, "big").add(0, 2, "small");
  std::uint64_t sum_k = 0;
  int smalls = 0;
  for (int i = 0; i < 6; ++i) {
    std::string blob(65525, static_cast<char>(i + 1));
    log.data(1, u64(i) + blob);
    for (int j = 0; j < 1000 + 7 * i; ++j) {
      const auto k = static_cast<std::uint16_t>(j);
      log.data(2, u64(j) + u16(k));
      sum_k += k;
      ++smalls;
    }
  }
  struct V : Visitor {
    int big = 0;
    int small = 0;
    std::uint64_t sum_k = 0;
    bool blobs_ok = true;
    void on_data(const DataView& d) override {
      if (d.subscription().name == "big") {
        const auto b = d.bytes();
        blobs_ok = blobs_ok && b.size() == 65533 && b[8] == big + 1 && b[65532] == big + 1;
        ++big;
      } else {
        sum_k += d.get<std::uint16_t>(*d.format().find("k"));
        ++small;
      }
    }
  } v;
  std::istringstream in(log.bytes);
  const auto result = read(in, "t.ulg", v);
  EXPECT_GT(log.size(), 6 * kChunkSize);
  EXPECT_EQ(v.big, 6);
  EXPECT_TRUE(v.blobs_ok);
  EXPECT_EQ(v.small, smalls);
  EXPECT_EQ(v.sum_k, sum_k);
  EXPECT_EQ(result.bytes_read, log.size());
  EXPECT_FALSE(result.truncated);
}

TEST(UlogErrors, DataOfAnUnknownMsgIdNamesItsOffset) {
  LogBuilder log;
  log.format(kPos).add(0, 1, "vehicle_pos");
  const std::size_t at = log.size();
  log.data(9, pos_data(0, 0, 0, 0));
  EXPECT_EQ(error_of(log), "test.ulg: offset " + std::to_string(at) +
                               ": data 'D' of unknown msg_id 9 (no subscription 'A')");
  LogBuilder removed;
  removed.format(kPos).add(0, 1, "vehicle_pos").msg('R', u16(1)).data(1, pos_data(0, 0, 0, 0));
  EXPECT_NE(error_of(removed).find("data 'D' of unknown msg_id 1"), std::string::npos);
  LogBuilder bad_remove;
  bad_remove.msg('R', u16(4));
  EXPECT_NE(error_of(bad_remove).find("remove subscription 'R' of unknown msg_id 4"),
            std::string::npos);
}

TEST(UlogErrors, DataSizesThatDoNotMatchTheFormat) {
  LogBuilder longer;
  longer.format(kPos).add(0, 1, "vehicle_pos").data(1, pos_data(0, 0, 0, 0) + std::string(4, 'x'));
  EXPECT_NE(error_of(longer).find(
                "data 'D' of 'vehicle_pos': 21 bytes, past the end of its format (20 bytes)"),
            std::string::npos)
      << error_of(longer);
  LogBuilder shorter;
  shorter.format(kPos).add(0, 1, "vehicle_pos").data(1, u64(0) + bytes_of(1.0F));
  EXPECT_NE(error_of(shorter).find("data 'D' of 'vehicle_pos': 12 bytes, its format has 20 (17 "
                                   "without its trailing padding)"),
            std::string::npos)
      << error_of(shorter);
  LogBuilder empty;
  empty.msg('D', u8(1));
  EXPECT_NE(error_of(empty).find("message 'D' of 1 bytes is shorter than its fixed part (2"),
            std::string::npos);
}

TEST(UlogErrors, FormatsThatDoNotDefineATypeProperly) {
  LogBuilder unknown_type;
  const std::size_t at = unknown_type.size();
  unknown_type.format("a:uint64_t timestamp;vec3 v;").add(0, 1, "a");
  EXPECT_EQ(error_of(unknown_type), "test.ulg: offset " + std::to_string(at) +
                                        ": format 'a': field 'v' has unknown type 'vec3'");
  LogBuilder unknown_no_subscription;  // every format is checked, subscribed or not
  unknown_no_subscription.format("a:vec3 v;");
  EXPECT_NE(error_of(unknown_no_subscription).find("field 'v' has unknown type 'vec3'"),
            std::string::npos);
  LogBuilder cycle;
  cycle.format("a:b x;").format("b:a y;");
  EXPECT_NE(error_of(cycle).find("nested more than 32 deep"), std::string::npos);
  LogBuilder no_colon;
  no_colon.format("uint8_t x;");
  EXPECT_NE(error_of(no_colon).find("format 'F' without \"name:\""), std::string::npos);
  LogBuilder bad_field;
  bad_field.format("a:uint8_t;");
  EXPECT_NE(error_of(bad_field).find("format 'a': field \"uint8_t\" is not \"type name\""),
            std::string::npos);
  LogBuilder bad_array;
  bad_array.format("a:float[x] q;");
  EXPECT_NE(error_of(bad_array).find("malformed array length in 'float[x]'"), std::string::npos);
  LogBuilder twice;
  twice.format("a:uint8_t x;").format("a:uint8_t x;");
  EXPECT_NE(error_of(twice).find("format 'a' defined twice"), std::string::npos);
  LogBuilder dup_field;
  dup_field.format("a:uint8_t x;float x;");
  EXPECT_NE(error_of(dup_field).find("field 'x' defined twice"), std::string::npos);
  LogBuilder too_big;
  too_big.format("a:uint8_t[40000] x;uint8_t[40000] y;");
  EXPECT_NE(error_of(too_big).find("size past 65535 bytes"), std::string::npos);
  LogBuilder too_many;  // 20 formats, each nesting one of 65472 one-byte leaves: refused
  std::string wide = "w:";
  for (int i = 0; i < 64; ++i) {
    wide.append("uint8_t[1023] f").append(std::to_string(i)).append(";");
  }
  too_many.format(wide);
  for (int i = 0; i < 20; ++i) {
    std::string text = "m";
    text.append(std::to_string(i)).append(":w a;");
    too_many.format(text);
  }
  EXPECT_NE(error_of(too_many).find("the formats flatten to more than 1048576 scalars"),
            std::string::npos)
      << error_of(too_many);
  LogBuilder unknown_topic;
  unknown_topic.format(kPos).add(0, 1, "vehicle_gps");
  EXPECT_NE(
      error_of(unknown_topic).find("subscription 'A' msg_id 1 to unknown format 'vehicle_gps'"),
      std::string::npos);
  LogBuilder reused;
  reused.format(kPos).add(0, 1, "vehicle_pos").add(1, 1, "vehicle_pos");
  EXPECT_NE(error_of(reused).find("msg_id 1 ('vehicle_pos') already in use"), std::string::npos);
}

TEST(UlogErrors, MissingFileIsARuntimeError) {
  Visitor v;
  EXPECT_THROW(read("/nonexistent/dir/x.ulg", v), std::runtime_error);
}

}  // namespace
}  // namespace supertwist::ulog
