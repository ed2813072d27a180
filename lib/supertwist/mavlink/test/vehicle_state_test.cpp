#include "supertwist/mavlink/vehicle_state.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <span>

#include "supertwist/math/rotation.hpp"
#include "supertwist/mavlink/frame_conversion.hpp"

namespace supertwist::mavlink {
namespace {

VehicleState sample_state() {
  VehicleState s;
  s.x_W = Vec3(1.0, 2.0, 1.5);  // 1 m east, 2 m north, 1.5 m up
  s.v_W = Vec3(0.5, -0.25, 0.125);
  s.q_WB = math::quaternion_from_euler(Vec3(0.1, -0.2, 0.7));
  s.omega_B = Vec3(0.3, -0.4, 0.5);
  return s;
}

void expect_near(const VehicleState& a, const VehicleState& b, Scalar tol) {
  EXPECT_LT((a.x_W - b.x_W).norm(), tol);
  EXPECT_LT((a.v_W - b.v_W).norm(), tol);
  EXPECT_LT(a.q_WB.angularDistance(b.q_WB), tol);
  EXPECT_LT((a.omega_B - b.omega_B).norm(), tol);
}

TEST(VehicleState, OdometryCarriesNedPositionAndFrdRates) {
  const Odometry m = odometry_from_state(sample_state(), 123, 4);
  EXPECT_FLOAT_EQ(m.x, 2.0f);   // north
  EXPECT_FLOAT_EQ(m.y, 1.0f);   // east
  EXPECT_FLOAT_EQ(m.z, -1.5f);  // down
  EXPECT_FLOAT_EQ(m.rollspeed, 0.3f);
  EXPECT_FLOAT_EQ(m.pitchspeed, 0.4f);
  EXPECT_FLOAT_EQ(m.yawspeed, -0.5f);
  EXPECT_EQ(m.frame_id, kMavFrameLocalNed);
  EXPECT_EQ(m.child_frame_id, kMavFrameBodyFrd);
  EXPECT_EQ(m.reset_counter, 4);
  EXPECT_TRUE(std::isnan(m.pose_covariance[0]));
}

TEST(VehicleState, OdometryRoundTripsWithBodyOrWorldVelocity) {
  for (const std::uint8_t child : {kMavFrameBodyFrd, kMavFrameLocalNed}) {
    const VehicleState in = sample_state();
    VehicleState out;
    ASSERT_EQ(state_from_odometry(odometry_from_state(in, 0, 0, child), out), StateStatus::kOk);
    expect_near(in, out, 1e-6);  // float on the wire
  }
}

TEST(VehicleState, BodyVelocityIsRotatedIntoTheWorld) {
  Odometry m;
  m.frame_id = kMavFrameLocalNed;
  m.child_frame_id = kMavFrameBodyFrd;
  m.q = wxyz_from_quat(math::quaternion_from_euler(Vec3(0, 0, kPi / 2)));  // facing east (NED)
  m.vx = 2.0f;                                                             // forward
  VehicleState s;
  ASSERT_EQ(state_from_odometry(m, s), StateStatus::kOk);
  EXPECT_NEAR(s.v_W.x(), 2.0, 1e-6);  // east in ENU
  EXPECT_NEAR(s.v_W.y(), 0.0, 1e-6);
  EXPECT_NEAR(math::euler_from_quaternion(s.q_WB).z(), 0.0, 1e-6);  // ENU yaw 0 = east
}

TEST(VehicleState, UnknownFramesAreRefused) {
  Odometry m;
  m.frame_id = kMavFrameLocalNed;
  m.child_frame_id = kMavFrameBodyNed;  // deprecated, ambiguous
  VehicleState s;
  EXPECT_EQ(state_from_odometry(m, s), StateStatus::kUnsupportedFrame);
  m.child_frame_id = kMavFrameBodyFrd;
  m.frame_id = 0;  // global
  EXPECT_EQ(state_from_odometry(m, s), StateStatus::kUnsupportedFrame);
}

TEST(VehicleState, NonFiniteOrUnnormalisedStateIsFlagged) {
  Odometry m = odometry_from_state(sample_state(), 0, 0);
  VehicleState s;
  m.vz = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(state_from_odometry(m, s), StateStatus::kNonFinite);
  m = odometry_from_state(sample_state(), 0, 0);
  m.q = {0.0f, 0.0f, 0.0f, 0.0f};
  EXPECT_EQ(state_from_odometry(m, s), StateStatus::kBadQuaternion);
}

TEST(VehicleState, LocalPositionAndAttitudeRoundTrip) {
  const VehicleState in = sample_state();
  VehicleState out;
  ASSERT_EQ(state_from_local_position(local_position_from_state(in, 10),
                                      attitude_from_state(in, 10), out),
            StateStatus::kOk);
  expect_near(in, out, 1e-6);
}

TEST(VehicleState, RatesThrustSetpointIsPx4OffboardRateMode) {
  const SetAttitudeTarget m = rates_thrust_setpoint({Vec3(0.1, 0.2, 0.3), 0.45}, 1, 1, 99);
  EXPECT_EQ(m.type_mask, kAttitudeTargetIgnoreAttitude);
  EXPECT_EQ(m.target_system, 1);
  EXPECT_EQ(m.target_component, 1);
  EXPECT_EQ(m.time_boot_ms, 99u);
  EXPECT_FLOAT_EQ(m.body_roll_rate, 0.1f);
  EXPECT_FLOAT_EQ(m.body_pitch_rate, -0.2f);
  EXPECT_FLOAT_EQ(m.body_yaw_rate, -0.3f);
  EXPECT_FLOAT_EQ(m.thrust, 0.45f);
  const RatesThrust back = rates_thrust_from_setpoint(m);
  EXPECT_LT((back.omega_B - Vec3(0.1, 0.2, 0.3)).norm(), 1e-7);
  EXPECT_NEAR(back.thrust, 0.45, 1e-7);
}

TEST(VehicleState, AttitudeThrustSetpointIsPx4OffboardAttitudeMode) {
  AttitudeThrust cmd;
  cmd.q_WB_d = math::quaternion_from_euler(Vec3(0.1, -0.2, 0.7));  // ours: ENU / FLU
  cmd.yaw_rate = 0.25;  // counter-clockwise seen from above
  cmd.thrust = 0.41;
  const SetAttitudeTarget m = attitude_thrust_setpoint(cmd, 1, 1, 123);
  // Roll and pitch rates ignored (1 | 2); the attitude, the yaw rate and the thrust used.
  EXPECT_EQ(m.type_mask, 3);
  EXPECT_EQ(m.type_mask & kAttitudeTargetIgnoreAttitude, 0);
  EXPECT_EQ(m.type_mask & kAttitudeTargetIgnoreYawRate, 0);
  EXPECT_EQ(m.target_system, 1);
  EXPECT_EQ(m.target_component, 1);
  EXPECT_EQ(m.time_boot_ms, 123u);
  // q is q_NED_FRD: PX4's Euler angles roll, -pitch, pi/2 - yaw.
  const Vec3 px4 = math::euler_from_quaternion(quat_from_wxyz(m.q));
  EXPECT_NEAR(px4.x(), 0.1, 1e-6);
  EXPECT_NEAR(px4.y(), 0.2, 1e-6);
  EXPECT_NEAR(px4.z(), kPi / 2 - 0.7, 1e-6);
  // The yaw rate is NED's (clockwise): negated; the body roll and pitch rates are zero.
  EXPECT_FLOAT_EQ(m.body_yaw_rate, -0.25f);
  EXPECT_EQ(m.body_roll_rate, 0.0f);
  EXPECT_EQ(m.body_pitch_rate, 0.0f);
  EXPECT_FLOAT_EQ(m.thrust, 0.41f);

  // Round trip through the wire format and the vehicle's decoding.
  std::array<std::uint8_t, SetAttitudeTarget::kSpec.length> payload{};
  encode_payload(m, std::span<std::uint8_t, SetAttitudeTarget::kSpec.length>(payload));
  SetAttitudeTarget wire;
  decode_payload(std::span<const std::uint8_t, SetAttitudeTarget::kSpec.length>(payload), wire);
  const AttitudeTargetCommand back = command_from_setpoint(wire);
  ASSERT_EQ(back.mode, AttitudeTargetMode::kAttitude);
  EXPECT_LT(back.attitude.q_WB_d.normalized().angularDistance(cmd.q_WB_d), 1e-6);
  EXPECT_NEAR(back.attitude.yaw_rate, 0.25, 1e-7);
  EXPECT_NEAR(back.attitude.thrust, 0.41, 1e-7);

  // Yaw rate ignored (bit 4): no feed-forward. Thrust from thrust_body (bit 32): -z of FRD.
  // Thrust ignored (bit 64): zero, as PX4 leaves it.
  SetAttitudeTarget other = m;
  other.type_mask = 3 | kAttitudeTargetIgnoreYawRate | kAttitudeTargetThrustBodySet;
  other.thrust_body = {0.0F, 0.0F, -0.37F};
  const AttitudeTargetCommand o = command_from_setpoint(other);
  EXPECT_EQ(o.mode, AttitudeTargetMode::kAttitude);
  EXPECT_EQ(o.attitude.yaw_rate, 0.0);
  EXPECT_NEAR(o.attitude.thrust, 0.37, 1e-7);
  other.type_mask = 3 | kAttitudeTargetIgnoreThrottle;
  EXPECT_EQ(command_from_setpoint(other).attitude.thrust, 0.0);

  // type_mask 128 is the rate mode, decoded as before.
  const SetAttitudeTarget r = rates_thrust_setpoint({Vec3(0.1, 0.2, 0.3), 0.45}, 1, 1, 99);
  const AttitudeTargetCommand rc = command_from_setpoint(r);
  ASSERT_EQ(rc.mode, AttitudeTargetMode::kRates);
  EXPECT_LT((rc.rates.omega_B - Vec3(0.1, 0.2, 0.3)).norm(), 1e-7);
  EXPECT_NEAR(rc.rates.thrust, 0.45, 1e-7);
}

TEST(VehicleState, AttitudeSetpointRoundTripsOverManyAttitudes) {
  for (int i = 0; i < 200; ++i) {
    const Vec3 e(0.03 * i - 3.0, 0.007 * i - 0.7, 0.031 * i - 3.1);
    AttitudeThrust cmd;
    cmd.q_WB_d = math::quaternion_from_euler(e);
    cmd.yaw_rate = 0.01 * i - 1.0;
    cmd.thrust = 0.005 * i;
    const AttitudeTargetCommand back =
        command_from_setpoint(attitude_thrust_setpoint(cmd, 1, 1, 0));
    ASSERT_EQ(back.mode, AttitudeTargetMode::kAttitude);
    EXPECT_LT(back.attitude.q_WB_d.normalized().angularDistance(cmd.q_WB_d), 1e-6) << i;
    EXPECT_NEAR(back.attitude.yaw_rate, cmd.yaw_rate, 1e-6) << i;
    EXPECT_NEAR(back.attitude.thrust, cmd.thrust, 1e-7) << i;
  }
}

TEST(VehicleState, HeartbeatModeAndArming) {
  Heartbeat hb;
  hb.custom_mode = 6u << 16;
  hb.base_mode = kMavModeFlagSafetyArmed | kMavModeFlagCustomModeEnabled;
  EXPECT_TRUE(is_offboard(hb));
  EXPECT_TRUE(is_armed(hb));
  hb.custom_mode = 3u << 16;  // POSCTL
  hb.base_mode = kMavModeFlagCustomModeEnabled;
  EXPECT_FALSE(is_offboard(hb));
  EXPECT_FALSE(is_armed(hb));
  EXPECT_EQ(px4_main_mode(hb), 3);
}

}  // namespace
}  // namespace supertwist::mavlink
