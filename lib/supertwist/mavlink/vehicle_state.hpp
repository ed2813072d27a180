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
