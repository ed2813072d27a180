#include "supertwist/sim/quadrotor_model.hpp"

#include <cmath>

#include "supertwist/math/rotation.hpp"

namespace supertwist::sim {

State make_state(const Vec3& x_W, const Vec3& v_W, const Vec3& euler, const Vec3& omega_B,
                 const Vec4& motor_thrust_N) noexcept {
  State x;
  x.segment<3>(kPos) = x_W;
  x.segment<3>(kVel) = v_W;
  const Quat q = math::quaternion_from_euler(euler);
  x.segment<4>(kQuat) << q.w(), q.x(), q.y(), q.z();
  x.segment<3>(kOmega) = omega_B;
  x.segment<4>(kMotor) = motor_thrust_N;
  return x;
}

QuadrotorModel::QuadrotorModel(const VehicleParams& p) : p_(p) {
  p_.validate();
  J_ = p_.inertia_kgm2;
  J_inv_ = J_.inverse();
  a_ = p_.arm_length_m / std::sqrt(2.0);
  inv_mass_ = 1.0 / p_.mass_kg;
  inv_tau_ = 1.0 / p_.motor_time_constant_s;
  horizontal_lift_ = p_.lift == LiftLaw::kHorizontal;
  const Mat3 off = J_ - Mat3(J_.diagonal().asDiagonal());
  const Mat3 off_inv = J_inv_ - Mat3(J_inv_.diagonal().asDiagonal());
  diagonal_inertia_ = (off.array() == 0.0).all() && (off_inv.array() == 0.0).all();
}

Vec3 QuadrotorModel::angular_acceleration(const Vec3& torque_B, const Vec3& w) const noexcept {
  // With exact zeros off the diagonal the products below are those of the full matrices, bit for
  // bit (the dropped terms are +-0).
  if (diagonal_inertia_) {
    const Vec3 Jw = J_.diagonal().cwiseProduct(w);
    return J_inv_.diagonal().cwiseProduct(torque_B - w.cross(Jw));
  }
  return J_inv_ * (torque_B - w.cross(J_ * w));
}

template <typename Derived>
void QuadrotorModel::rigid_derivative(const Eigen::MatrixBase<Derived>& x, const StageWrench& wr,
                                      const Vec3& wind_W, RigidState& xdot) const noexcept {
  const Scalar qw = x(kQuat), qx = x(kQuat + 1), qy = x(kQuat + 2), qz = x(kQuat + 3);
  const Vec3 v = x.template segment<3>(kVel);
  const Vec3 w = x.template segment<3>(kOmega);

  // Third column of R(q/|q|) = body z axis in the inertial frame, without forming R.
  const Scalar inv_n2 = 1.0 / (qw * qw + qx * qx + qy * qy + qz * qz);
  const Vec3 z_B_W(2.0 * (qx * qz + qw * qy) * inv_n2, 2.0 * (qy * qz - qw * qx) * inv_n2,
                   (qw * qw - qx * qx - qy * qy + qz * qz) * inv_n2);

  // (1b): lift and drag in the inertial frame, both subtracted, on the air-relative velocity.
  const Vec3 v_air = v - wind_W;
  const Scalar speed2 = v_air.x() * v_air.x() + v_air.y() * v_air.y() + v_air.z() * v_air.z();
  const Scalar speed = std::sqrt(speed2);
  const Scalar lift2 = horizontal_lift_ ? v_air.x() * v_air.x() + v_air.y() * v_air.y() : speed2;
  Vec3 accel = (wr.thrust_N * inv_mass_) * z_B_W - (p_.aero.c_drag * speed * inv_mass_) * v_air;
  accel.z() -= p_.aero.c_lift * lift2 * inv_mass_ + p_.gravity;

  xdot.template segment<3>(kPos) = v;            // (1a)
  xdot.template segment<3>(kVel) = accel;        // (1b)
  const Scalar p = w.x(), q = w.y(), r = w.z();  // (1c), quaternion form
  xdot(kQuat) = -0.5 * (qx * p + qy * q + qz * r);
  xdot(kQuat + 1) = 0.5 * (qw * p + qy * r - qz * q);
  xdot(kQuat + 2) = 0.5 * (qw * q + qz * p - qx * r);
  xdot(kQuat + 3) = 0.5 * (qw * r + qx * q - qy * p);
  xdot.template segment<3>(kOmega) = angular_acceleration(wr.torque_B, w);  // (1d)
}

QuadrotorModel::StepCoefficients QuadrotorModel::step_coefficients(Scalar h) const noexcept {
  StepCoefficients c;
  c.h = h;
  c.lag_half = std::exp(-0.5 * h * inv_tau_);
  c.lag_full = std::exp(-h * inv_tau_);
  return c;
}

QuadrotorModel::StepConstants QuadrotorModel::step_constants() const noexcept {
  StepConstants k;
  k.arm_a = a_;
  k.yaw_moment = p_.yaw_moment_coefficient_m;
  k.inv_mass = inv_mass_;
  k.c_drag = p_.aero.c_drag;
  k.c_lift = p_.aero.c_lift;
  k.gravity = p_.gravity;
  k.inertia = J_.diagonal();
  k.inv_inertia = J_inv_.diagonal();
  k.horizontal_lift = horizontal_lift_;
  k.diagonal_inertia = diagonal_inertia_;
  return k;
}

void QuadrotorModel::step(State& x, const PlantInput& u, const StepCoefficients& c) const noexcept {
  const Scalar h = c.h;
  const Vec4 F0 = x.segment<4>(kMotor);
  const Vec4& F_cmd = u.motor_thrust_cmd_N;
  const Vec4 F_half = F_cmd + (F0 - F_cmd) * c.lag_half;  // the lag's exact solution
  const Vec4 F_end = F_cmd + (F0 - F_cmd) * c.lag_full;
  StageWrench w0{}, w_half{}, w_end{};
  wrench(u.motor_effectiveness.cwiseProduct(F0), w0.torque_B, w0.thrust_N);
  wrench(u.motor_effectiveness.cwiseProduct(F_half), w_half.torque_B, w_half.thrust_N);
  wrench(u.motor_effectiveness.cwiseProduct(F_end), w_end.torque_B, w_end.thrust_N);

  const RigidState x0 = x.head<kRigidSize>();
  RigidState k1, k2, k3, k4;
  rigid_derivative(x0, w0, u.wind_W, k1);
  rigid_derivative(x0 + (0.5 * h) * k1, w_half, u.wind_W, k2);
  rigid_derivative(x0 + (0.5 * h) * k2, w_half, u.wind_W, k3);
  rigid_derivative(x0 + h * k3, w_end, u.wind_W, k4);
  x.head<kRigidSize>() = x0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  x.segment<4>(kMotor) = F_end;
  normalize(x);
}

void QuadrotorModel::derivative(const State& x, const PlantInput& u, State& xdot) const noexcept {
  const Vec4 F = x.segment<4>(kMotor);
  StageWrench w{};
  wrench(u.motor_effectiveness.cwiseProduct(F), w.torque_B, w.thrust_N);
  RigidState rigid;
  rigid_derivative(x.head<kRigidSize>(), w, u.wind_W, rigid);  // (1a)-(1d)
  xdot.head<kRigidSize>() = rigid;
  xdot.segment<4>(kMotor) = (u.motor_thrust_cmd_N - F) * inv_tau_;  // the motor lag
}

void QuadrotorModel::normalize(State& x) noexcept {
  // Eigen's normalize() with its SIMD order written out (the squares summed in pairs), so that the
  // order does not depend on the target (plant_batch.cpp repeats it).
  const Scalar w = x(kQuat), a = x(kQuat + 1), b = x(kQuat + 2), c = x(kQuat + 3);
  const Scalar n2 = (w * w + b * b) + (a * a + c * c);
  if (!(n2 > 0.0)) return;
  const Scalar n = std::sqrt(n2);
  for (int i = kQuat; i < kQuat + 4; ++i) x(i) /= n;
}

}  // namespace supertwist::sim
