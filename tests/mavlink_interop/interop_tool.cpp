// Our side of the node-mavlink interoperability test (run by interop.cjs, see README.md).
//
//   mavlink_interop_tool schema           message layouts as JSON (names, offsets, types)
//   mavlink_interop_tool encode OUT.bin   frames of every message, written with our encoder;
//                                         prints JSON describing each frame and its field values
//   mavlink_interop_tool decode IN.bin    reads a byte stream with our parser; prints JSON of
//                                         every frame decoded field by field, and the statistics
//   ... encode OUT.bin KEY, decode IN.bin KEY  the same, signed with / checked against KEY (64
//                                         hexadecimal characters); encode signs on link id 3
//   mavlink_interop_tool timesync --port P [--seconds S] [--sysid N] [--compid N]
//                        [--target-sysid N] [--target-compid N]
//                                         the TIMESYNC exchange over UDP with a peer at
//                                         127.0.0.1:P for S seconds (default 3): requests at
//                                         10 Hz, the peer's requests answered, on CLOCK_MONOTONIC;
//                                         prints JSON of the estimate and the counters
//
// Floats are printed with 9 significant digits (exact for float32); NaN and infinities as the
// strings "NaN", "Infinity", "-Infinity"; 64-bit integers as decimal strings.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "supertwist/mavlink/codec.hpp"
#include "supertwist/mavlink/link_io.hpp"
#include "supertwist/mavlink/messages.hpp"
#include "supertwist/mavlink/signing.hpp"
#include "supertwist/mavlink/time_sync.hpp"
#include "supertwist/mavlink/udp_link.hpp"

namespace mav = supertwist::mavlink;

namespace {

template <class T>
std::string json_scalar(T v) {
  if constexpr (std::is_same_v<T, float>) {
    if (std::isnan(v)) return "\"NaN\"";
    if (std::isinf(v)) return v > 0 ? "\"Infinity\"" : "\"-Infinity\"";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));
    return buf;
  } else if constexpr (sizeof(T) == 8) {
    return "\"" + std::to_string(v) + "\"";
  } else {
    return std::to_string(static_cast<long long>(v));
  }
}

template <class T>
const char* type_name() {
  if constexpr (std::is_same_v<T, char>)
    return "char";
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return "uint8_t";
  else if constexpr (std::is_same_v<T, std::int8_t>)
    return "int8_t";
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return "uint16_t";
  else if constexpr (std::is_same_v<T, std::int16_t>)
    return "int16_t";
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return "uint32_t";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "int32_t";
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return "uint64_t";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "int64_t";
  else if constexpr (std::is_same_v<T, float>)
    return "float";
  else
    return "?";
}

// Field values as a JSON object.
class JsonFields {
 public:
  template <class T>
  void operator()(const char* name, const T& v) {
    out_ << (first_ ? "" : ",") << '"' << name << "\":";
    first_ = false;
    if constexpr (requires { std::tuple_size<T>::value; }) {
      using E = typename T::value_type;
      if constexpr (std::is_same_v<E, char>) {
        out_ << '"';
        for (const char c : v) {
          if (c == '\0') break;
          if (c == '"' || c == '\\') out_ << '\\';
          out_ << c;
        }
        out_ << '"';
      } else {
        out_ << '[';
        for (std::size_t i = 0; i < v.size(); ++i) out_ << (i ? "," : "") << json_scalar(v[i]);
        out_ << ']';
      }
    } else {
      out_ << json_scalar(v);
    }
  }
  void extensions() {}
  std::string str() const { return "{" + out_.str() + "}"; }

 private:
  std::ostringstream out_;
  bool first_ = true;
};

// Layout as JSON: [{name, offset, type, count, extension}].
class JsonSchema {
 public:
  template <class T>
  void operator()(const char* name, const T&) {
    std::size_t size = sizeof(T), count = 1;
    const char* type = nullptr;
    if constexpr (requires { std::tuple_size<T>::value; }) {
      using E = typename T::value_type;
      size = sizeof(E);
      count = std::tuple_size<T>::value;
      type = type_name<E>();
    } else {
      type = type_name<T>();
    }
    out_ << (offset_ ? "," : "") << "{\"name\":\"" << name << "\",\"offset\":" << offset_
         << ",\"type\":\"" << type << "\",\"count\":" << count
         << ",\"extension\":" << (ext_ ? "true" : "false") << "}";
    offset_ += size * count;
  }
  void extensions() { ext_ = true; }
  std::string str() const { return "[" + out_.str() + "]"; }

 private:
  std::ostringstream out_;
  std::size_t offset_ = 0;
  bool ext_ = false;
};

template <class M>
std::string fields_json(const M& m) {
  JsonFields j;
  M::visit_fields(m, j);
  return j.str();
}

template <class F>
void for_each_type(F&& f) {
  f(mav::Heartbeat{});
  f(mav::AttitudeQuaternion{});
  f(mav::LocalPositionNed{});
  f(mav::CommandLong{});
  f(mav::CommandAck{});
  f(mav::SetAttitudeTarget{});
  f(mav::Timesync{});
  f(mav::Statustext{});
  f(mav::Odometry{});
}

int schema() {
  std::cout << "[";
  bool first = true;
  for_each_type([&](auto m) {
    using M = decltype(m);
    JsonSchema s;
    M::visit_fields(m, s);
    std::cout << (first ? "" : ",") << "{\"name\":\"" << M::kSpec.name
              << "\",\"msgid\":" << M::kSpec.id << ",\"crc_extra\":" << int(M::kSpec.crc_extra)
              << ",\"base_length\":" << int(M::kSpec.base_length)
              << ",\"length\":" << int(M::kSpec.length) << ",\"fields\":" << s.str() << "}\n";
    first = false;
  });
  std::cout << "]\n";
  return 0;
}

// Deterministic, distinct, non-trivial values for every field.
class Filler {
 public:
  explicit Filler(int seed) : k_(seed) {}
  template <class T>
  void operator()(const char*, T& v) {
    if constexpr (requires { std::tuple_size<T>::value; }) {
      for (auto& e : v) set(e);
    } else {
      set(v);
    }
  }
  void extensions() {}

 private:
  template <class T>
  void set(T& v) {
    ++k_;
    if constexpr (std::is_same_v<T, float>) {
      v = static_cast<float>(k_) * 0.173f - 4.25f;
    } else if constexpr (std::is_same_v<T, char>) {
      v = static_cast<char>('a' + k_ % 26);
    } else if constexpr (std::is_signed_v<T>) {
      v = static_cast<T>(-static_cast<long long>(k_ * 3 + 1));
    } else {
      v = static_cast<T>(k_ * 5 + 2);
    }
  }
  int k_;
};

// Extremes: largest integers, smallest negatives, non-finite floats.
class Extremes {
 public:
  template <class T>
  void operator()(const char*, T& v) {
    if constexpr (requires { std::tuple_size<T>::value; }) {
      for (auto& e : v) set(e);
    } else {
      set(v);
    }
  }
  void extensions() {}

 private:
  template <class T>
  void set(T& v) {
    ++k_;
    if constexpr (std::is_same_v<T, float>) {
      constexpr float kValues[] = {std::numeric_limits<float>::quiet_NaN(),
                                   std::numeric_limits<float>::infinity(),
                                   -std::numeric_limits<float>::infinity(),
                                   std::numeric_limits<float>::max(),
                                   -std::numeric_limits<float>::denorm_min(),
                                   -0.0f,
                                   1e-30f};
      v = kValues[k_ % 7];
    } else if constexpr (std::is_same_v<T, char>) {
      v = static_cast<char>('0' + k_ % 10);
    } else {
      v = (k_ % 2) ? std::numeric_limits<T>::max() : std::numeric_limits<T>::min();
      if (v == 0) v = static_cast<T>(1);  // unsigned min is zero: keep the field visible
    }
  }
  int k_ = 0;
};

struct Record {
  std::string name;
  std::uint32_t msgid;
  mav::FrameHeader header;
  std::size_t offset, length;
  int payload_length;
  std::string fields;
};

// KEY argument -> config; exits 2 on a bad key.
mav::SigningConfig signing_config(const char* hex, std::uint8_t link_id) {
  mav::SigningConfig c;
  std::string error;
  if (!mav::load_signing_key(hex, c.key, error)) {
    std::cerr << "key: " << error << "\n";
    std::exit(2);
  }
  c.link_id = link_id;
  return c;
}

int encode(const char* path, const char* key) {
  std::vector<std::uint8_t> stream;
  std::vector<Record> records;
  mav::Sender sender(1, 1);
  if (key != nullptr) sender.enable_signing(signing_config(key, 3));
  sender.set_next_seq(250);  // the sequence wraps during the run
  auto add = [&](const auto& m) {
    using M = std::decay_t<decltype(m)>;
    const mav::FrameHeader h{sender.next_seq(), sender.sysid(), sender.compid()};
    const auto frame = sender.pack(m);
    records.push_back(
        {M::kSpec.name, M::kSpec.id, h, stream.size(), frame.size(), frame[1], fields_json(m)});
    stream.insert(stream.end(), frame.begin(), frame.end());
  };
  int seed = 0;
  for_each_type([&](auto m) {
    using M = decltype(m);
    M filled{};
    Filler f(seed += 100);
    M::visit_fields(filled, f);
    add(filled);
    M extreme{};
    Extremes e;
    M::visit_fields(extreme, e);
    add(extreme);
    add(M{});  // defaults: mostly zero, heavily truncated
  });

  // The messages as the bridge and the vehicle will send them.
  mav::Heartbeat hb;
  hb.type = mav::kMavTypeQuadrotor;
  hb.autopilot = mav::kMavAutopilotPx4;
  hb.base_mode = mav::kMavModeFlagSafetyArmed | mav::kMavModeFlagCustomModeEnabled;
  hb.custom_mode = static_cast<std::uint32_t>(mav::kPx4MainModeOffboard) << 16;
  hb.system_status = mav::kMavStateActive;
  add(hb);
  mav::SetAttitudeTarget sp;  // offboard rates: thrust_body zero, truncated to 39 bytes
  sp.time_boot_ms = 123456;
  sp.type_mask = mav::kAttitudeTargetIgnoreAttitude;
  sp.body_roll_rate = 0.1f;
  sp.body_pitch_rate = -0.2f;
  sp.body_yaw_rate = 0.05f;
  sp.thrust = 0.42f;
  sp.target_system = 1;
  sp.target_component = 1;
  add(sp);
  mav::SetAttitudeTarget sp_short;  // targets and mask zero: truncated into the thrust field
  sp_short.body_roll_rate = 1.5f;
  sp_short.q = {0.0f, 0.0f, 0.0f, 0.0f};
  add(sp_short);
  mav::CommandLong mode;
  mode.command = mav::kMavCmdDoSetMode;
  mode.param1 = 1;
  mode.param2 = mav::kPx4MainModeOffboard;
  mode.target_system = 1;
  mode.target_component = 1;
  add(mode);
  mav::CommandAck ack;
  ack.command = mav::kMavCmdComponentArmDisarm;
  ack.result = mav::kMavResultDenied;
  add(ack);
  mav::Timesync ts;
  ts.tc1 = 0;
  ts.ts1 = 1'700'000'000'123'456'789LL;
  add(ts);
  mav::Statustext st;
  st.severity = mav::kMavSeverityInfo;
  st.set_text("supertwist: offboard engaged");
  add(st);
  mav::Statustext full;
  full.severity = mav::kMavSeverityEmergency;
  full.set_text("01234567890123456789012345678901234567890123456789");  // 50, no NUL
  full.id = 7;
  full.chunk_seq = 1;
  add(full);
  mav::Odometry odo;
  odo.time_usec = 9'876'543'210ULL;
  odo.x = 1.0f;
  odo.y = -2.0f;
  odo.z = -1.5f;
  odo.q = {0.70710678f, 0.0f, 0.0f, 0.70710678f};
  odo.vx = 0.25f;
  odo.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  odo.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  odo.frame_id = mav::kMavFrameLocalNed;
  odo.child_frame_id = mav::kMavFrameBodyFrd;
  odo.reset_counter = 3;
  odo.quality = -1;
  add(odo);

  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(stream.data()),
            static_cast<std::streamsize>(stream.size()));
  if (!out) {
    std::cerr << "cannot write " << path << "\n";
    return 2;
  }
  std::cout << "[";
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    std::cout << (i ? "," : "") << "{\"name\":\"" << r.name << "\",\"msgid\":" << r.msgid
              << ",\"seq\":" << int(r.header.seq) << ",\"sysid\":" << int(r.header.sysid)
              << ",\"compid\":" << int(r.header.compid) << ",\"offset\":" << r.offset
              << ",\"length\":" << r.length << ",\"payload_length\":" << r.payload_length
              << ",\"fields\":" << r.fields << "}\n";
  }
  std::cout << "]\n";
  return 0;
}

template <class M>
bool try_print(const mav::Frame& f, std::string& json) {
  M m;
  if (!mav::decode(f, m)) return false;
  json = std::string("\"name\":\"") + M::kSpec.name + "\",\"fields\":" + fields_json(m);
  return true;
}

int decode(const char* path, const char* key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::cerr << "cannot read " << path << "\n";
    return 2;
  }
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  mav::Parser parser;
  if (key != nullptr) parser.enable_signing(signing_config(key, 0));
  std::cout << "{\"frames\":[";
  bool first = true;
  parser.feed(bytes, [&](const mav::Frame& f) {
    std::string body;
    const bool known =
        try_print<mav::Heartbeat>(f, body) || try_print<mav::AttitudeQuaternion>(f, body) ||
        try_print<mav::LocalPositionNed>(f, body) || try_print<mav::CommandLong>(f, body) ||
        try_print<mav::CommandAck>(f, body) || try_print<mav::SetAttitudeTarget>(f, body) ||
        try_print<mav::Timesync>(f, body) || try_print<mav::Statustext>(f, body) ||
        try_print<mav::Odometry>(f, body);
    if (!known) body = "\"name\":\"?\",\"fields\":{}";
    std::cout << (first ? "" : ",") << "{\"msgid\":" << f.msgid << ",\"seq\":" << int(f.seq)
              << ",\"sysid\":" << int(f.sysid) << ",\"compid\":" << int(f.compid)
              << ",\"payload_length\":" << int(f.payload_length)
              << ",\"link_id\":" << int(f.link_id) << ",\"timestamp\":" << f.timestamp << ","
              << body << "}\n";
    first = false;
  });
  const mav::ParserStats& s = parser.stats();
  std::cout << "],\"stats\":{\"frames\":" << s.frames << ",\"bad_crc\":" << s.bad_crc
            << ",\"unknown_message\":" << s.unknown_message
            << ",\"unsupported_flags\":" << s.unsupported_flags << ",\"v1_frames\":" << s.v1_frames
            << ",\"discarded_bytes\":" << s.discarded_bytes << ",\"unsigned\":" << s.unsigned_frames
            << ",\"bad_signature\":" << s.bad_signature << ",\"replayed\":" << s.replayed
            << ",\"buffered\":" << parser.buffered() << "}}\n";
  return 0;
}

std::string json_double(double v) {
  if (std::isnan(v)) return "\"NaN\"";
  if (std::isinf(v)) return v > 0 ? "\"Infinity\"" : "\"-Infinity\"";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// "--name VALUE" options of the timesync subcommand; exits 2 on anything else.
struct TimesyncOptions {
  long port = -1;
  double seconds = 3.0;
  long sysid = 255, compid = 190;            // ours: a companion computer, as the bridge is
  long target_sysid = 1, target_compid = 1;  // the peer: an autopilot
};

TimesyncOptions timesync_options(int argc, char** argv) {
  TimesyncOptions o;
  auto bad = [](const std::string& what) {
    std::cerr << "timesync: " << what << "\n";
    std::exit(2);
  };
  auto integer = [&](const std::string& name, const char* text, long lo, long hi) {
    char* end = nullptr;
    const long v = std::strtol(text, &end, 10);
    if (end == text || *end != '\0' || v < lo || v > hi) {
      bad(name + " " + text + ": expected an integer in [" + std::to_string(lo) + ", " +
          std::to_string(hi) + "]");
    }
    return v;
  };
  for (int i = 2; i < argc; i += 2) {
    const std::string name = argv[i];
    if (i + 1 >= argc) bad(name + " needs a value");
    const char* value = argv[i + 1];
    if (name == "--port") {
      o.port = integer(name, value, 1, 65535);
    } else if (name == "--seconds") {
      char* end = nullptr;
      o.seconds = std::strtod(value, &end);
      if (end == value || *end != '\0' || !(o.seconds > 0 && o.seconds <= 60)) {
        bad(name + " " + value + ": expected a number of seconds in (0, 60]");
      }
    } else if (name == "--sysid") {
      o.sysid = integer(name, value, 1, 255);
    } else if (name == "--compid") {
      o.compid = integer(name, value, 0, 255);
    } else if (name == "--target-sysid") {
      o.target_sysid = integer(name, value, 0, 255);
    } else if (name == "--target-compid") {
      o.target_compid = integer(name, value, 0, 255);
    } else {
      bad("unknown option " + name);
    }
  }
  if (o.port < 0) bad("--port is required");
  return o;
}

// The TIMESYNC exchange with a peer at 127.0.0.1:PORT, on our monotonic clock, as the bridge runs
// it: a request whenever one is due (10 Hz), every TIMESYNC received handed to TimeSync with its
// kernel arrival time, the answers it returns sent at once.
int timesync(int argc, char** argv) {
  const TimesyncOptions o = timesync_options(argc, argv);
  constexpr std::uint32_t kLoopback = 0x7F000001U;
  std::optional<mav::UdpLink> link;
  try {
    link.emplace(
        mav::UdpLink::connect(mav::UdpAddress{kLoopback, static_cast<std::uint16_t>(o.port)},
                              mav::UdpAddress{kLoopback, 0}));
  } catch (const std::exception& e) {
    std::cerr << "timesync: " << e.what() << "\n";
    return 2;
  }
  const auto own_sysid = static_cast<std::uint8_t>(o.sysid);
  const auto target_sysid = static_cast<std::uint8_t>(o.target_sysid);
  const auto target_compid = static_cast<std::uint8_t>(o.target_compid);
  mav::TimeSync sync(mav::TimeSyncParams{}, own_sysid);
  mav::Sender sender(own_sysid, static_cast<std::uint8_t>(o.compid));
  mav::Parser parser;
  std::array<std::uint8_t, 2048> buffer{};
  std::uint64_t datagrams = 0, stamped = 0, from_others = 0, timesync_frames = 0, other_frames = 0,
                answers_sent = 0, send_errors = 0;
  const std::int64_t start = mav::monotonic_now_ns();
  const std::int64_t end = start + static_cast<std::int64_t>(o.seconds * 1e9);
  for (;;) {
    const std::int64_t now = mav::monotonic_now_ns();
    if (now >= end) break;
    if (sync.request_due(now)) {
      if (!link->send(sender.pack(sync.make_request(now, target_sysid, target_compid)))) {
        ++send_errors;
      }
    }
    const std::int64_t wait_ns = std::clamp<std::int64_t>(end - now, 0, 5'000'000);  // <= 5 ms
    const mav::UdpReceive r = link->recv(buffer, std::chrono::microseconds(wait_ns / 1000));
    if (!r.received) continue;
    ++datagrams;
    if (!(r.from == link->peer())) {
      ++from_others;
      continue;
    }
    if (r.rx_ns >= 0) ++stamped;
    const std::int64_t rx = r.rx_ns >= 0 ? r.rx_ns : mav::monotonic_now_ns();
    parser.feed(std::span<const std::uint8_t>(buffer.data(), r.size), [&](const mav::Frame& f) {
      mav::Timesync m;
      if (!mav::decode(f, m)) {
        ++other_frames;
        return;
      }
      ++timesync_frames;
      if (const auto answer = sync.handle(m, f.sysid, f.compid, rx, mav::monotonic_now_ns())) {
        if (link->send(sender.pack(*answer))) {
          ++answers_sent;
        } else {
          ++send_errors;
        }
      }
    });
  }
  const mav::TimeSyncStats& st = sync.stats();
  const mav::ParserStats& ps = parser.stats();
  std::cout << "{\"synced\":" << (sync.synced() ? "true" : "false") << ",\"offset_ns\":\""
            << sync.offset_ns() << "\""
            << ",\"rtt_s\":" << json_double(sync.rtt_s())
            << ",\"min_rtt_s\":" << json_double(sync.min_rtt_s())
            << ",\"last_rtt_s\":" << json_double(sync.last_rtt_s())
            << ",\"drift_ppm\":" << json_double(sync.drift_ppm())
            << ",\"stats\":{\"requests_sent\":" << st.requests_sent << ",\"answers\":" << st.answers
            << ",\"samples\":" << st.samples << ",\"rejected_rtt\":" << st.rejected_rtt
            << ",\"outliers\":" << st.outliers << ",\"resets\":" << st.resets
            << ",\"unmatched\":" << st.unmatched
            << ",\"requests_answered\":" << st.requests_answered << ",\"foreign\":" << st.foreign
            << "}"
            << ",\"answers_sent\":" << answers_sent << ",\"send_errors\":" << send_errors
            << ",\"link\":{\"local_port\":" << link->local().port << ",\"datagrams\":" << datagrams
            << ",\"rx_stamped\":" << stamped << ",\"from_others\":" << from_others
            << ",\"timesync_frames\":" << timesync_frames << ",\"other_frames\":" << other_frames
            << ",\"bad_crc\":" << ps.bad_crc << ",\"discarded_bytes\":" << ps.discarded_bytes
            << "}}\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "schema" && argc == 2) return schema();
  if (cmd == "encode" && (argc == 3 || argc == 4))
    return encode(argv[2], argc == 4 ? argv[3] : nullptr);
  if (cmd == "decode" && (argc == 3 || argc == 4))
    return decode(argv[2], argc == 4 ? argv[3] : nullptr);
  if (cmd == "timesync") return timesync(argc, argv);
  std::cerr << "usage: mavlink_interop_tool schema | encode OUT.bin [KEY] | decode IN.bin [KEY] |\n"
               "       timesync --port P [--seconds S] [--sysid N] [--compid N]\n"
               "                [--target-sysid N] [--target-compid N]\n";
  return 2;
}
