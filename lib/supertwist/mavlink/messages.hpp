// The MAVLink messages supertwist speaks (MAVLink common.xml / minimal.xml), as plain structs.
//
// Each struct lists its fields once, in MAVLink wire order (base fields sorted by type size,
// largest first, then the extension fields in declaration order), in visit_fields(). That one list
// drives encoding, decoding, the interoperability dump and the CRC_EXTRA self-check in the tests,
// so the layout cannot disagree with itself. Field types are the wire types (float, not double):
// nothing is converted here; frames and units are converted in frame_conversion.hpp.
// Values are taken as they are: a NaN or infinite float is sent and received bit-exactly.
//
// Lengths and CRC_EXTRA bytes were checked against the mavlink-mappings package (node-mavlink's
// definitions, generated from common.xml), and CRC_EXTRA is recomputed from the field list in
// test/messages_test.cpp.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>
#include <type_traits>

namespace supertwist::mavlink {

/// What the codec needs to know about one message id.
struct MessageSpec {
  std::uint32_t id;
  const char* name;
  std::uint8_t crc_extra;
  std::uint8_t base_length;  ///< Payload bytes of the base fields [bytes].
  std::uint8_t length;       ///< Payload bytes including the extension fields [bytes].
};

// ---- Payload serialisation: little-endian, byte by byte, independent of the host's order ----

/// Writes fields at increasing offsets into a payload buffer (visitor for visit_fields()).
class PayloadWriter {
 public:
  explicit PayloadWriter(std::uint8_t* out) noexcept : p_(out) {}
  template <class T>
  void operator()(const char* /*name*/, const T& v) noexcept {
    if constexpr (std::is_array_v<T> || requires { std::tuple_size<T>::value; }) {
      for (const auto& e : v) put(e);
    } else {
      put(v);
    }
  }
  void extensions() noexcept {}
  [[nodiscard]] std::size_t size() const noexcept { return n_; }

 private:
  template <class T>
  void put(T v) noexcept {
    using U = std::make_unsigned_t<
        std::conditional_t<std::is_same_v<T, float>, std::int32_t,
                           std::conditional_t<std::is_same_v<T, double>, std::int64_t, T>>>;
    U u = std::bit_cast<U>(v);
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      p_[n_++] = static_cast<std::uint8_t>(u & 0xFFU);
      if constexpr (sizeof(T) > 1) u = static_cast<U>(u >> 8);
    }
  }
  std::uint8_t* p_;
  std::size_t n_ = 0;
};

/// Reads fields at increasing offsets from a (zero-filled) payload buffer.
class PayloadReader {
 public:
  explicit PayloadReader(const std::uint8_t* in) noexcept : p_(in) {}
  template <class T>
  void operator()(const char* /*name*/, T& v) noexcept {
    if constexpr (requires { std::tuple_size<T>::value; }) {
      for (auto& e : v) get(e);
    } else {
      get(v);
    }
  }
  void extensions() noexcept {}
  [[nodiscard]] std::size_t size() const noexcept { return n_; }

 private:
  template <class T>
  void get(T& v) noexcept {
    using U = std::make_unsigned_t<
        std::conditional_t<std::is_same_v<T, float>, std::int32_t,
                           std::conditional_t<std::is_same_v<T, double>, std::int64_t, T>>>;
    U u = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      u = static_cast<U>(u | (static_cast<U>(p_[n_++]) << (8 * i)));
    }
    v = std::bit_cast<T>(u);
  }
  const std::uint8_t* p_;
  std::size_t n_ = 0;
};

// ---- Enumerations and constants used by the bridge ----

inline constexpr std::uint8_t kMavTypeQuadrotor = 2;
inline constexpr std::uint8_t kMavTypeOnboardController = 18;
inline constexpr std::uint8_t kMavAutopilotGeneric = 0;
inline constexpr std::uint8_t kMavAutopilotPx4 = 12;
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;
inline constexpr std::uint8_t kMavModeFlagCustomModeEnabled = 1;
inline constexpr std::uint8_t kMavModeFlagSafetyArmed = 128;
inline constexpr std::uint8_t kMavStateStandby = 3;
inline constexpr std::uint8_t kMavStateActive = 4;
inline constexpr std::uint8_t kPx4MainModeOffboard = 6;  ///< (custom_mode >> 16) & 0xFF.
inline constexpr std::uint16_t kMavCmdDoSetMode = 176;
inline constexpr std::uint16_t kMavCmdComponentArmDisarm = 400;
inline constexpr std::uint8_t kMavResultAccepted = 0;
inline constexpr std::uint8_t kMavResultTemporarilyRejected = 1;
inline constexpr std::uint8_t kMavResultDenied = 2;
inline constexpr std::uint8_t kMavResultUnsupported = 3;
inline constexpr std::uint8_t kMavResultFailed = 4;
/// SET_ATTITUDE_TARGET type_mask bit: ignore the attitude quaternion (body rates + thrust).
inline constexpr std::uint8_t kAttitudeTargetIgnoreAttitude = 128;
/// SET_ATTITUDE_TARGET type_mask bits (ATTITUDE_TARGET_TYPEMASK): ignore body_roll_rate,
/// body_pitch_rate, body_yaw_rate; use thrust_body instead of thrust; ignore the thrust.
inline constexpr std::uint8_t kAttitudeTargetIgnoreRollRate = 1;
inline constexpr std::uint8_t kAttitudeTargetIgnorePitchRate = 2;
inline constexpr std::uint8_t kAttitudeTargetIgnoreYawRate = 4;
inline constexpr std::uint8_t kAttitudeTargetThrustBodySet = 32;
inline constexpr std::uint8_t kAttitudeTargetIgnoreThrottle = 64;
inline constexpr std::uint8_t kMavFrameLocalNed = 1;
inline constexpr std::uint8_t kMavFrameBodyNed = 8;
inline constexpr std::uint8_t kMavFrameBodyFrd = 12;
inline constexpr std::uint8_t kMavFrameLocalFrd = 20;
inline constexpr std::uint8_t kMavSeverityEmergency = 0;
inline constexpr std::uint8_t kMavSeverityInfo = 6;

// ---- Messages ----

/// HEARTBEAT (minimal.xml, id 0).
struct Heartbeat {
  static constexpr MessageSpec kSpec{0, "HEARTBEAT", 50, 9, 9};
  std::uint32_t custom_mode = 0;   ///< Autopilot-specific mode (PX4: main mode in bits 16..23).
  std::uint8_t type = 0;           ///< MAV_TYPE.
  std::uint8_t autopilot = 0;      ///< MAV_AUTOPILOT.
  std::uint8_t base_mode = 0;      ///< MAV_MODE_FLAG bits (128 = armed).
  std::uint8_t system_status = 0;  ///< MAV_STATE.
  std::uint8_t mavlink_version = 3;

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("custom_mode", m.custom_mode);
    v("type", m.type);
    v("autopilot", m.autopilot);
    v("base_mode", m.base_mode);
    v("system_status", m.system_status);
    v("mavlink_version", m.mavlink_version);
  }
};

/// ATTITUDE_QUATERNION (id 31): attitude q_NED_FRD (w, x, y, z) and body rates FRD.
struct AttitudeQuaternion {
  static constexpr MessageSpec kSpec{31, "ATTITUDE_QUATERNION", 246, 32, 48};
  std::uint32_t time_boot_ms = 0;                     ///< [ms]
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;               ///< w, x, y, z of q_NED_FRD.
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  ///< [rad/s] FRD.
  std::array<float, 4> repr_offset_q{};               ///< Extension. Zero = no offset.

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("q1", m.q1);
    v("q2", m.q2);
    v("q3", m.q3);
    v("q4", m.q4);
    v("rollspeed", m.rollspeed);
    v("pitchspeed", m.pitchspeed);
    v("yawspeed", m.yawspeed);
    v.extensions();
    v("repr_offset_q", m.repr_offset_q);
  }
};

/// LOCAL_POSITION_NED (id 32).
struct LocalPositionNed {
  static constexpr MessageSpec kSpec{32, "LOCAL_POSITION_NED", 185, 28, 28};
  std::uint32_t time_boot_ms = 0;  ///< [ms]
  float x = 0, y = 0, z = 0;       ///< [m] NED.
  float vx = 0, vy = 0, vz = 0;    ///< [m/s] NED.

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("x", m.x);
    v("y", m.y);
    v("z", m.z);
    v("vx", m.vx);
    v("vy", m.vy);
    v("vz", m.vz);
  }
};

/// COMMAND_LONG (id 76).
struct CommandLong {
  static constexpr MessageSpec kSpec{76, "COMMAND_LONG", 152, 33, 33};
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  std::uint16_t command = 0;  ///< MAV_CMD.
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("param1", m.param1);
    v("param2", m.param2);
    v("param3", m.param3);
    v("param4", m.param4);
    v("param5", m.param5);
    v("param6", m.param6);
    v("param7", m.param7);
    v("command", m.command);
    v("target_system", m.target_system);
    v("target_component", m.target_component);
    v("confirmation", m.confirmation);
  }
};

/// COMMAND_ACK (id 77).
struct CommandAck {
  static constexpr MessageSpec kSpec{77, "COMMAND_ACK", 143, 3, 10};
  std::uint16_t command = 0;          ///< MAV_CMD being acknowledged.
  std::uint8_t result = 0;            ///< MAV_RESULT (0 = accepted).
  std::uint8_t progress = 0;          ///< Extension [%].
  std::int32_t result_param2 = 0;     ///< Extension.
  std::uint8_t target_system = 0;     ///< Extension.
  std::uint8_t target_component = 0;  ///< Extension.

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("command", m.command);
    v("result", m.result);
    v.extensions();
    v("progress", m.progress);
    v("result_param2", m.result_param2);
    v("target_system", m.target_system);
    v("target_component", m.target_component);
  }
};

/// SET_ATTITUDE_TARGET (id 82): attitude q_NED_FRD, body rates FRD [rad/s], thrust 0..1.
struct SetAttitudeTarget {
  static constexpr MessageSpec kSpec{82, "SET_ATTITUDE_TARGET", 49, 39, 51};
  std::uint32_t time_boot_ms = 0;                                    ///< [ms]
  std::array<float, 4> q{1, 0, 0, 0};                                ///< w, x, y, z of q_NED_FRD.
  float body_roll_rate = 0, body_pitch_rate = 0, body_yaw_rate = 0;  ///< [rad/s] FRD.
  float thrust = 0;  ///< Normalised collective thrust, 0..1.
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t type_mask = 0;          ///< ATTITUDE_TARGET_TYPEMASK bits (128 = ignore attitude).
  std::array<float, 3> thrust_body{};  ///< Extension: thrust vector in FRD, normalised.

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("time_boot_ms", m.time_boot_ms);
    v("q", m.q);
    v("body_roll_rate", m.body_roll_rate);
    v("body_pitch_rate", m.body_pitch_rate);
    v("body_yaw_rate", m.body_yaw_rate);
    v("thrust", m.thrust);
    v("target_system", m.target_system);
    v("target_component", m.target_component);
    v("type_mask", m.type_mask);
    v.extensions();
    v("thrust_body", m.thrust_body);
  }
};

/// TIMESYNC (id 111): tc1 = 0 asks the peer to answer with tc1 = its time, ts1 echoed.
struct Timesync {
  static constexpr MessageSpec kSpec{111, "TIMESYNC", 34, 16, 18};
  std::int64_t tc1 = 0;               ///< [ns]
  std::int64_t ts1 = 0;               ///< [ns]
  std::uint8_t target_system = 0;     ///< Extension (0 = broadcast).
  std::uint8_t target_component = 0;  ///< Extension.

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("tc1", m.tc1);
    v("ts1", m.ts1);
    v.extensions();
    v("target_system", m.target_system);
    v("target_component", m.target_component);
  }
};

/// STATUSTEXT (id 253). The text is not NUL-terminated when it fills all 50 characters.
struct Statustext {
  static constexpr MessageSpec kSpec{253, "STATUSTEXT", 83, 51, 54};
  static constexpr std::size_t kTextLength = 50;
  std::uint8_t severity = 0;  ///< MAV_SEVERITY.
  std::array<char, kTextLength> text{};
  std::uint16_t id = 0;        ///< Extension: message id of a multi-chunk text (0 = single).
  std::uint8_t chunk_seq = 0;  ///< Extension.

  /// Copies `s` into text (cut at 50 characters, the rest zero).
  void set_text(std::string_view s) noexcept {
    text.fill('\0');
    std::copy_n(s.begin(), std::min(s.size(), kTextLength), text.begin());
  }
  /// The text up to its first NUL (or all 50 characters).
  [[nodiscard]] std::string_view text_view() const noexcept {
    const auto end = std::find(text.begin(), text.end(), '\0');
    return {text.data(), static_cast<std::size_t>(end - text.begin())};
  }

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("severity", m.severity);
    v("text", m.text);
    v.extensions();
    v("id", m.id);
    v("chunk_seq", m.chunk_seq);
  }
};

/// ODOMETRY (id 331): pose in frame_id, velocities and rates in child_frame_id (see
/// frame_conversion.hpp for PX4's choices).
struct Odometry {
  static constexpr MessageSpec kSpec{331, "ODOMETRY", 91, 230, 233};
  std::uint64_t time_usec = 0;                        ///< [us]
  float x = 0, y = 0, z = 0;                          ///< [m]
  std::array<float, 4> q{1, 0, 0, 0};                 ///< w, x, y, z.
  float vx = 0, vy = 0, vz = 0;                       ///< [m/s]
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  ///< [rad/s]
  std::array<float, 21> pose_covariance{};            ///< Upper triangle; NaN in [0] = unknown.
  std::array<float, 21> velocity_covariance{};        ///< Upper triangle; NaN in [0] = unknown.
  std::uint8_t frame_id = 0;                          ///< MAV_FRAME of the pose.
  std::uint8_t child_frame_id = 0;                    ///< MAV_FRAME of velocity and rates.
  std::uint8_t reset_counter = 0;   ///< Extension: changes when the estimator jumps.
  std::uint8_t estimator_type = 0;  ///< Extension: MAV_ESTIMATOR_TYPE.
  std::int8_t quality = 0;          ///< Extension [%], -1 = failed, 0 = unknown.

  template <class Self, class V>
  static void visit_fields(Self& m, V& v) {
    v("time_usec", m.time_usec);
    v("x", m.x);
    v("y", m.y);
    v("z", m.z);
    v("q", m.q);
    v("vx", m.vx);
    v("vy", m.vy);
    v("vz", m.vz);
    v("rollspeed", m.rollspeed);
    v("pitchspeed", m.pitchspeed);
    v("yawspeed", m.yawspeed);
    v("pose_covariance", m.pose_covariance);
    v("velocity_covariance", m.velocity_covariance);
    v("frame_id", m.frame_id);
    v("child_frame_id", m.child_frame_id);
    v.extensions();
    v("reset_counter", m.reset_counter);
    v("estimator_type", m.estimator_type);
    v("quality", m.quality);
  }
};

/// Every message the codec knows, for the parser's CRC_EXTRA look-up.
inline constexpr std::array<MessageSpec, 9> kKnownMessages{
    Heartbeat::kSpec,   AttitudeQuaternion::kSpec, LocalPositionNed::kSpec,
    CommandLong::kSpec, CommandAck::kSpec,         SetAttitudeTarget::kSpec,
    Timesync::kSpec,    Statustext::kSpec,         Odometry::kSpec};

/// The spec of `msgid`, or nullptr if the codec does not know it.
[[nodiscard]] constexpr const MessageSpec* find_message_spec(std::uint32_t msgid) noexcept {
  for (const MessageSpec& s : kKnownMessages) {
    if (s.id == msgid) return &s;
  }
  return nullptr;
}

/// Serialises all fields of `msg` (extensions included) into `out` (M::kSpec.length bytes).
template <class M>
void encode_payload(const M& msg, std::span<std::uint8_t, M::kSpec.length> out) noexcept {
  PayloadWriter w(out.data());
  M::visit_fields(msg, w);
}

/// Reads all fields of M from a zero-filled payload of at least M::kSpec.length bytes.
template <class M>
void decode_payload(std::span<const std::uint8_t, M::kSpec.length> in, M& msg) noexcept {
  PayloadReader r(in.data());
  M::visit_fields(msg, r);
}

}  // namespace supertwist::mavlink
