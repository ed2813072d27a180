#include "supertwist/mavlink/vehicle_state.hpp"

#include <cmath>
#include <limits>

#include "supertwist/math/scalar_math.hpp"
#include "supertwist/mavlink/frame_conversion.hpp"

namespace supertwist::mavlink {
namespace {

bool is_world_ned(std::uint8_t frame) noexcept {
  return frame == kMavFrameLocalNed || frame == kMavFrameLocalFrd;
}

StateStatus judge(const VehicleState& s, const Quat& q_raw) noexcept {
  if (!math::all_finite(s.x_W) || !math::all_finite(s.v_W) || !math::all_finite(s.omega_B) ||
      !math::all_finite(q_raw.coeffs())) {
    return StateStatus::kNonFinite;
  }
  if (std::abs(q_raw.norm() - 1.0) > 1e-3) return StateStatus::kBadQuaternion;
  return StateStatus::kOk;
}

Vec3 vec(float x, float y, float z) noexcept {
  return {static_cast<Scalar>(x), static_cast<Scalar>(y), static_cast<Scalar>(z)};
}

}  // namespace

StateStatus state_from_odometry(const Odometry& m, VehicleState& out) noexcept {
  const bool body_velocity = m.child_frame_id == kMavFrameBodyFrd;
  if (!is_world_ned(m.frame_id) || !(body_velocity || is_world_ned(m.child_frame_id))) {
    return StateStatus::kUnsupportedFrame;
  }
  const Quat q_NED_FRD = quat_from_wxyz(m.q);
  out.x_W = enu_from_ned(vec(m.x, m.y, m.z));
  out.q_WB = q_enu_flu_from_ned_frd(q_NED_FRD);
  const Vec3 v = vec(m.vx, m.vy, m.vz);
  // A body velocity is rotated by the measured attitude (normalised, so a slightly off q from
  // float rounding does not scale the velocity).
  out.v_W = body_velocity ? Vec3(out.q_WB.normalized() * flu_from_frd(v)) : enu_from_ned(v);
  out.omega_B = flu_from_frd(vec(m.rollspeed, m.pitchspeed, m.yawspeed));
  return judge(out, q_NED_FRD);
}

StateStatus state_from_local_position(const LocalPositionNed& pos, const AttitudeQuaternion& att,
                                      VehicleState& out) noexcept {
  const Quat q_NED_FRD = quat_from_wxyz({att.q1, att.q2, att.q3, att.q4});
  out.x_W = enu_from_ned(vec(pos.x, pos.y, pos.z));
  out.v_W = enu_from_ned(vec(pos.vx, pos.vy, pos.vz));
  out.q_WB = q_enu_flu_from_ned_frd(q_NED_FRD);
  out.omega_B = flu_from_frd(vec(att.rollspeed, att.pitchspeed, att.yawspeed));
  return judge(out, q_NED_FRD);
}

Odometry odometry_from_state(const VehicleState& s, std::uint64_t time_usec,
                             std::uint8_t reset_counter, std::uint8_t child_frame_id) noexcept {
  Odometry m;
  m.time_usec = time_usec;
  const Vec3 x = ned_from_enu(s.x_W);
  m.x = static_cast<float>(x.x());
  m.y = static_cast<float>(x.y());
  m.z = static_cast<float>(x.z());
  m.q = wxyz_from_quat(q_ned_frd_from_enu_flu(s.q_WB));
  const Vec3 v = child_frame_id == kMavFrameBodyFrd
                     ? frd_from_flu(s.q_WB.normalized().inverse() * s.v_W)
                     : ned_from_enu(s.v_W);
  m.vx = static_cast<float>(v.x());
  m.vy = static_cast<float>(v.y());
  m.vz = static_cast<float>(v.z());
  const Vec3 w = frd_from_flu(s.omega_B);
  m.rollspeed = static_cast<float>(w.x());
  m.pitchspeed = static_cast<float>(w.y());
  m.yawspeed = static_cast<float>(w.z());
  m.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  m.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  m.frame_id = kMavFrameLocalNed;
  m.child_frame_id = child_frame_id;
  m.reset_counter = reset_counter;
  return m;
}

LocalPositionNed local_position_from_state(const VehicleState& s,
                                           std::uint32_t time_boot_ms) noexcept {
  LocalPositionNed m;
  m.time_boot_ms = time_boot_ms;
  const Vec3 x = ned_from_enu(s.x_W), v = ned_from_enu(s.v_W);
  m.x = static_cast<float>(x.x());
  m.y = static_cast<float>(x.y());
  m.z = static_cast<float>(x.z());
  m.vx = static_cast<float>(v.x());
  m.vy = static_cast<float>(v.y());
  m.vz = static_cast<float>(v.z());
  return m;
}

AttitudeQuaternion attitude_from_state(const VehicleState& s, std::uint32_t time_boot_ms) noexcept {
  AttitudeQuaternion m;
  m.time_boot_ms = time_boot_ms;
  const auto q = wxyz_from_quat(q_ned_frd_from_enu_flu(s.q_WB));
  m.q1 = q[0];
  m.q2 = q[1];
  m.q3 = q[2];
  m.q4 = q[3];
  const Vec3 w = frd_from_flu(s.omega_B);
  m.rollspeed = static_cast<float>(w.x());
  m.pitchspeed = static_cast<float>(w.y());
  m.yawspeed = static_cast<float>(w.z());
  return m;
}

namespace {
/// A SET_ATTITUDE_TARGET addressed to target_system/target_component with this type_mask.
SetAttitudeTarget addressed_setpoint(std::uint8_t target_system, std::uint8_t target_component,
                                     std::uint32_t time_boot_ms, std::uint8_t type_mask) noexcept {
  SetAttitudeTarget m;
  m.time_boot_ms = time_boot_ms;
  m.target_system = target_system;
  m.target_component = target_component;
  m.type_mask = type_mask;
  return m;
}
}  // namespace

SetAttitudeTarget rates_thrust_setpoint(const RatesThrust& cmd, std::uint8_t target_system,
                                        std::uint8_t target_component,
                                        std::uint32_t time_boot_ms) noexcept {
  SetAttitudeTarget m = addressed_setpoint(target_system, target_component, time_boot_ms,
                                           kAttitudeTargetIgnoreAttitude);
  const Vec3 w = frd_from_flu(cmd.omega_B);
  m.body_roll_rate = static_cast<float>(w.x());
  m.body_pitch_rate = static_cast<float>(w.y());
  m.body_yaw_rate = static_cast<float>(w.z());
  m.thrust = static_cast<float>(cmd.thrust);
  return m;
}

RatesThrust rates_thrust_from_setpoint(const SetAttitudeTarget& m) noexcept {
  RatesThrust r;
  r.omega_B = flu_from_frd(vec(m.body_roll_rate, m.body_pitch_rate, m.body_yaw_rate));
  r.thrust = static_cast<Scalar>(m.thrust);
  return r;
}

SetAttitudeTarget attitude_thrust_setpoint(const AttitudeThrust& cmd, std::uint8_t target_system,
                                           std::uint8_t target_component,
                                           std::uint32_t time_boot_ms) noexcept {
  SetAttitudeTarget m =
      addressed_setpoint(target_system, target_component, time_boot_ms,
                         kAttitudeTargetIgnoreRollRate | kAttitudeTargetIgnorePitchRate);
  m.q = wxyz_from_quat(q_ned_frd_from_enu_flu(cmd.q_WB_d));
  m.body_roll_rate = 0.0F;
  m.body_pitch_rate = 0.0F;
  // A world yaw rate: about z down in NED, so its sign flips (psi_NED = pi/2 - psi_ENU).
  m.body_yaw_rate = static_cast<float>(-cmd.yaw_rate);
  m.thrust = static_cast<float>(cmd.thrust);
  return m;
}

AttitudeTargetCommand command_from_setpoint(const SetAttitudeTarget& m) noexcept {
  AttitudeTargetCommand c;
  if ((m.type_mask & kAttitudeTargetIgnoreAttitude) != 0) {
    c.mode = AttitudeTargetMode::kRates;
    c.rates = rates_thrust_from_setpoint(m);
    return c;
  }
  c.mode = AttitudeTargetMode::kAttitude;
  c.attitude.q_WB_d = q_enu_flu_from_ned_frd(quat_from_wxyz(m.q));
  c.attitude.yaw_rate = (m.type_mask & kAttitudeTargetIgnoreYawRate) != 0
                            ? 0.0
                            : -static_cast<Scalar>(m.body_yaw_rate);
  if ((m.type_mask & kAttitudeTargetThrustBodySet) != 0) {
    c.attitude.thrust = -static_cast<Scalar>(m.thrust_body[2]);  // FRD z is down
  } else if ((m.type_mask & kAttitudeTargetIgnoreThrottle) != 0) {
    c.attitude.thrust = 0.0;  // as PX4: the thrust setpoint is left at zero
  } else {
    c.attitude.thrust = static_cast<Scalar>(m.thrust);
  }
  return c;
}

}  // namespace supertwist::mavlink
