// The messages of PX4's offboard interface, converted to and from our frames (ENU/FLU, SI units),
// so that the bridge and the MAVLink vehicle never touch NED/FRD themselves. All conversions go
// through frame_conversion.hpp.
//
// ODOMETRY: the pose is taken in frame_id MAV_FRAME_LOCAL_NED (1) or MAV_FRAME_LOCAL_FRD (20)
// (both z down; LOCAL_FRD is PX4's frame without a north reference, treated as NED). The linear
// velocity is in child_frame_id: MAV_FRAME_BODY_FRD (12, PX4's ODOMETRY stream) is rotated into the
// world by the message's own attitude; LOCAL_NED / LOCAL_FRD are taken as world velocities (other
// PX4 versions). Any other frame is refused rather than guessed. Angular rates are body FRD.
#pragma once

#include <cstdint>

#include "supertwist/math/types.hpp"
#include "supertwist/mavlink/messages.hpp"

namespace supertwist::mavlink {

/// Kinematic state in our frames.
struct VehicleState {
  Vec3 x_W = Vec3::Zero();       ///< Position [m], world ENU.
  Vec3 v_W = Vec3::Zero();       ///< Velocity [m/s], world ENU.
  Quat q_WB = Quat::Identity();  ///< Attitude, body FLU -> world ENU.
  Vec3 omega_B = Vec3::Zero();   ///< Body rates [rad/s], FLU.
};

enum class StateStatus : std::uint8_t {
  kOk = 0,
  kUnsupportedFrame,  ///< frame_id / child_frame_id not one of those listed above.
  kNonFinite,         ///< A NaN or infinite value (the state is still converted, for the log).
  kBadQuaternion,     ///< Norm of q far from 1 (> 1e-3 off); the state carries q as received.
};

/// ODOMETRY -> our state. Returns kOk only for a finite state in supported frames.
StateStatus state_from_odometry(const Odometry& m, VehicleState& out) noexcept;

/// LOCAL_POSITION_NED + ATTITUDE_QUATERNION -> our state.
StateStatus state_from_local_position(const LocalPositionNed& pos, const AttitudeQuaternion& att,
                                      VehicleState& out) noexcept;

/// Our state -> ODOMETRY as PX4 streams it: frame_id LOCAL_NED, velocity in `child_frame_id`
/// (BODY_FRD by default, or LOCAL_NED), covariances unknown (NaN in element 0).
Odometry odometry_from_state(const VehicleState& s, std::uint64_t time_usec,
                             std::uint8_t reset_counter,
                             std::uint8_t child_frame_id = kMavFrameBodyFrd) noexcept;

/// Our state -> LOCAL_POSITION_NED.
LocalPositionNed local_position_from_state(const VehicleState& s,
                                           std::uint32_t time_boot_ms) noexcept;
/// Our state -> ATTITUDE_QUATERNION.
AttitudeQuaternion attitude_from_state(const VehicleState& s, std::uint32_t time_boot_ms) noexcept;

/// Body-rate and thrust command in our frames.
struct RatesThrust {
  Vec3 omega_B = Vec3::Zero();  ///< Body rates [rad/s], FLU.
  Scalar thrust = 0.0;          ///< Normalised collective thrust, 0..1.
};

/// SET_ATTITUDE_TARGET for PX4's offboard rate mode: type_mask 128 (attitude ignored), body
/// rates converted to FRD, thrust passed as it is (the caller limits it).
SetAttitudeTarget rates_thrust_setpoint(const RatesThrust& cmd, std::uint8_t target_system,
                                        std::uint8_t target_component,
                                        std::uint32_t time_boot_ms) noexcept;

/// The vehicle side: SET_ATTITUDE_TARGET -> our rates and thrust (rates back to FLU).
RatesThrust rates_thrust_from_setpoint(const SetAttitudeTarget& m) noexcept;

/// Attitude, yaw-rate feed-forward and thrust command in our frames.
struct AttitudeThrust {
  Quat q_WB_d = Quat::Identity();  ///< Desired attitude, body FLU -> world ENU.
  /// World-frame yaw-rate feed-forward [rad/s], about world z up (ENU: positive counter-clockwise
  /// seen from above).
  Scalar yaw_rate = 0.0;
  Scalar thrust = 0.0;  ///< Normalised collective thrust, 0..1.
};

/// SET_ATTITUDE_TARGET for PX4's offboard attitude mode: q = q_NED_FRD of q_WB_d
/// (frame_conversion.hpp), type_mask 3 (roll and pitch rates ignored; the attitude, the yaw rate
/// and the scalar thrust used), body_yaw_rate = the yaw-rate feed-forward in NED (-yaw_rate: NED's
/// yaw turns clockwise seen from above), thrust as it is (the caller limits it).
///
/// What PX4 (mavlink_receiver, PX4 1.12 on) does with each field when the attitude is not ignored:
///   q                 -> vehicle_attitude_setpoint.q_d, flown by mc_att_control (thrust direction
///                        first, MC_YAW_WEIGHT, MC_ROLL_P / MC_PITCH_P / MC_YAW_P, rate limits);
///                        in our simulator sim::AttitudeController.
///   body_roll_rate,   ignored whenever the attitude is used, whatever bits 1 and 2 say (with bit
///   body_pitch_rate   128 set and bits 1, 2 clear they are the rate setpoint instead).
///   body_yaw_rate     -> yaw_sp_move_rate, unless bit 4 is set (then NaN: no feed-forward). It is
///                        a world-frame yaw rate, which the attitude controller adds to its output
///                        mapped into the body.
///   thrust            -> thrust_body = [0, 0, -thrust] (multicopter), unless bit 32 or bit 64 is
///                        set; with bit 64 alone the thrust setpoint stays zero.
///   thrust_body       (extension) used instead of thrust only with bit 32.
///   type_mask         bit 128 clear: attitude mode (offboard_control_mode.attitude); bit 128 set
///                     with bits 1, 2 clear: body-rate mode; the setpoint is used only in OFFBOARD.
SetAttitudeTarget attitude_thrust_setpoint(const AttitudeThrust& cmd, std::uint8_t target_system,
                                           std::uint8_t target_component,
                                           std::uint32_t time_boot_ms) noexcept;

/// Which of PX4's two offboard SET_ATTITUDE_TARGET modes a message asks for.
enum class AttitudeTargetMode : std::uint8_t {
  kRates,     ///< type_mask bit 128 set: body rates + thrust (rates_thrust_from_setpoint).
  kAttitude,  ///< bit 128 clear: attitude + yaw-rate feed-forward + thrust.
};

/// The vehicle side of either mode, read as PX4 reads it (see attitude_thrust_setpoint).
struct AttitudeTargetCommand {
  AttitudeTargetMode mode = AttitudeTargetMode::kRates;
  RatesThrust rates;        ///< kRates: rates (FLU) and thrust.
  AttitudeThrust attitude;  ///< kAttitude: q_WB_d (as received, not normalised), the yaw-rate
                            ///< feed-forward (0 when bit 4 is set) and the thrust (-thrust_body z
                            ///< with bit 32, 0 with bit 64 alone, else thrust).
};
AttitudeTargetCommand command_from_setpoint(const SetAttitudeTarget& m) noexcept;

/// PX4's main mode from HEARTBEAT.custom_mode ((custom_mode >> 16) & 0xFF; 6 = OFFBOARD).
[[nodiscard]] constexpr std::uint8_t px4_main_mode(const Heartbeat& hb) noexcept {
  return static_cast<std::uint8_t>((hb.custom_mode >> 16) & 0xFFU);
}
[[nodiscard]] constexpr bool is_armed(const Heartbeat& hb) noexcept {
  return (hb.base_mode & kMavModeFlagSafetyArmed) != 0;
}
[[nodiscard]] constexpr bool is_offboard(const Heartbeat& hb) noexcept {
  return px4_main_mode(hb) == kPx4MainModeOffboard;
}

}  // namespace supertwist::mavlink
