#include "supertwist/sim/plant_batch.hpp"

#include <algorithm>
#include <array>

namespace supertwist::sim {

namespace {

// Each line below mirrors one of QuadrotorModel::step (quadrotor_model.cpp) and keeps its order
// of operations: the motor thrusts and the quaternion's squares summed in pairs, (a0 + a2) +
// (a1 + a3), the air speed's squares from the left, as the scalar code writes them out. A change
// there must be made here too; the test that compares the two lane by lane says when it is not.
using Lane = Eigen::Array<Scalar, kPlantLanes, 1>;

struct Wrench {
  Lane thrust, tx, ty, tz;
};

struct Constants {  // StepConstants and StepCoefficients, one lane each
  Lane a, c_yaw, inv_mass, c_drag, c_lift, gravity, jx, jy, jz, ix, iy, iz, h;
  Lane lag_half, lag_full;
  Eigen::Array<bool, kPlantLanes, 1> horizontal;
};

Lane sum4(const Lane& a0, const Lane& a1, const Lane& a2, const Lane& a3) {
  return (a0 + a2) + (a1 + a3);
}

// QuadrotorModel::wrench of the delivered thrusts e_i F_i.
Wrench wrench(const std::array<Lane, 4>& F, const Constants& k) {
  Wrench w;
  w.thrust = sum4(F[0], F[1], F[2], F[3]);
  w.tx = k.a * (-F[0] + F[1] + F[2] - F[3]);
  w.ty = -k.a * (F[0] - F[1] + F[2] - F[3]);
  w.tz = k.c_yaw * (-F[0] - F[1] + F[2] + F[3]);
  return w;
}

// QuadrotorModel::rigid_derivative on the 13 rigid-body states.
using Rigid = std::array<Lane, kMotor>;

void rigid_derivative(const Rigid& x, const Wrench& wr, const std::array<Lane, 3>& wind,
                      const Constants& k, Rigid& xdot) {
  const Lane &qw = x[kQuat], &qx = x[kQuat + 1], &qy = x[kQuat + 2], &qz = x[kQuat + 3];
  const Lane &vx = x[kVel], &vy = x[kVel + 1], &vz = x[kVel + 2];
  const Lane &p = x[kOmega], &q = x[kOmega + 1], &r = x[kOmega + 2];

  const Lane inv_n2 = 1.0 / (qw * qw + qx * qx + qy * qy + qz * qz);
  const Lane zx = 2.0 * (qx * qz + qw * qy) * inv_n2;
  const Lane zy = 2.0 * (qy * qz - qw * qx) * inv_n2;
  const Lane zz = (qw * qw - qx * qx - qy * qy + qz * qz) * inv_n2;

  const Lane ax = vx - wind[0], ay = vy - wind[1], az = vz - wind[2];
  const Lane speed2 = ax * ax + ay * ay + az * az;
  const Lane speed = speed2.sqrt();
  const Lane lift2 = k.horizontal.select(ax * ax + ay * ay, speed2);
  const Lane thrust_acc = wr.thrust * k.inv_mass;
  const Lane drag_acc = k.c_drag * speed * k.inv_mass;

  xdot[kPos] = vx;
  xdot[kPos + 1] = vy;
  xdot[kPos + 2] = vz;
  xdot[kVel] = thrust_acc * zx - drag_acc * ax;
  xdot[kVel + 1] = thrust_acc * zy - drag_acc * ay;
  xdot[kVel + 2] = thrust_acc * zz - drag_acc * az;
  xdot[kVel + 2] -= k.c_lift * lift2 * k.inv_mass + k.gravity;
  xdot[kQuat] = -0.5 * (qx * p + qy * q + qz * r);
  xdot[kQuat + 1] = 0.5 * (qw * p + qy * r - qz * q);
  xdot[kQuat + 2] = 0.5 * (qw * q + qz * p - qx * r);
  xdot[kQuat + 3] = 0.5 * (qw * r + qx * q - qy * p);
  // J^-1 (tau - omega x J omega), diagonal J (QuadrotorModel::angular_acceleration).
  const Lane jp = k.jx * p, jq = k.jy * q, jr = k.jz * r;
  xdot[kOmega] = k.ix * (wr.tx - (q * jr - r * jq));
  xdot[kOmega + 1] = k.iy * (wr.ty - (r * jp - p * jr));
  xdot[kOmega + 2] = k.iz * (wr.tz - (p * jq - q * jp));
}

Rigid stage(const Rigid& x0, const Lane& s, const Rigid& k) {  // x0 + s k
  Rigid x;
  for (int i = 0; i < kMotor; ++i) x[i] = x0[i] + s * k[i];
  return x;
}

// At most kPlantLanes lanes.
void step_batch(std::span<const PlantLane> lanes) noexcept {
  const int n = static_cast<int>(lanes.size());
  // Gather (an unused lane repeats the first: computed and dropped).
  Constants k;
  Rigid x0;
  std::array<Lane, 4> F0, F_cmd, e;
  std::array<Lane, 3> wind;
  for (int l = 0; l < kPlantLanes; ++l) {
    const PlantLane& in = lanes[static_cast<std::size_t>(l < n ? l : 0)];
    const QuadrotorModel::StepConstants& c = *in.k;
    k.a(l) = c.arm_a;
    k.c_yaw(l) = c.yaw_moment;
    k.inv_mass(l) = c.inv_mass;
    k.c_drag(l) = c.c_drag;
    k.c_lift(l) = c.c_lift;
    k.gravity(l) = c.gravity;
    k.jx(l) = c.inertia.x();
    k.jy(l) = c.inertia.y();
    k.jz(l) = c.inertia.z();
    k.ix(l) = c.inv_inertia.x();
    k.iy(l) = c.inv_inertia.y();
    k.iz(l) = c.inv_inertia.z();
    k.horizontal(l) = c.horizontal_lift;
    k.h(l) = in.c->h;
    k.lag_half(l) = in.c->lag_half;
    k.lag_full(l) = in.c->lag_full;
    const State& x = *in.x;
    for (int i = 0; i < kMotor; ++i) x0[i](l) = x(i);
    for (int i = 0; i < 4; ++i) {
      F0[i](l) = x(kMotor + i);
      F_cmd[i](l) = in.u->motor_thrust_cmd_N(i);
      e[i](l) = in.u->motor_effectiveness(i);
    }
    for (int i = 0; i < 3; ++i) wind[i](l) = in.u->wind_W(i);
  }

  // The motor lag's exact solution and the wrench at t, t + h/2 and t + h.
  std::array<Lane, 4> F_half, F_end, d0, d_half, d_end;
  for (int i = 0; i < 4; ++i) {
    F_half[i] = F_cmd[i] + (F0[i] - F_cmd[i]) * k.lag_half;
    F_end[i] = F_cmd[i] + (F0[i] - F_cmd[i]) * k.lag_full;
    d0[i] = e[i] * F0[i];
    d_half[i] = e[i] * F_half[i];
    d_end[i] = e[i] * F_end[i];
  }
  const Wrench w0 = wrench(d0, k), w_half = wrench(d_half, k), w_end = wrench(d_end, k);

  // RK4 on the rigid body.
  const Lane half_h = 0.5 * k.h;
  Rigid k1, k2, k3, k4;
  rigid_derivative(x0, w0, wind, k, k1);
  rigid_derivative(stage(x0, half_h, k1), w_half, wind, k, k2);
  rigid_derivative(stage(x0, half_h, k2), w_half, wind, k, k3);
  rigid_derivative(stage(x0, k.h, k3), w_end, wind, k, k4);
  const Lane sixth_h = k.h / 6.0;
  Rigid x1;
  for (int i = 0; i < kMotor; ++i)
    x1[i] = x0[i] + sixth_h * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);

  // The quaternion renormalised as QuadrotorModel::normalize does: divided by the root of its
  // squared norm (summed in pairs) when that is positive.
  const Lane n2 = sum4(x1[kQuat] * x1[kQuat], x1[kQuat + 1] * x1[kQuat + 1],
                       x1[kQuat + 2] * x1[kQuat + 2], x1[kQuat + 3] * x1[kQuat + 3]);
  const Lane norm = n2.sqrt();
  for (int i = kQuat; i < kQuat + 4; ++i) x1[i] = (n2 > 0.0).select(x1[i] / norm, x1[i]);

  // Scatter.
  for (int l = 0; l < n; ++l) {
    State& x = *lanes[static_cast<std::size_t>(l)].x;
    for (int i = 0; i < kMotor; ++i) x(i) = x1[i](l);
    for (int i = 0; i < 4; ++i) x(kMotor + i) = F_end[i](l);
  }
}

}  // namespace

void step_plants(std::span<const PlantLane> lanes) noexcept {
  for (std::size_t first = 0; first < lanes.size(); first += kPlantLanes) {
    step_batch(lanes.subspan(first, std::min<std::size_t>(kPlantLanes, lanes.size() - first)));
  }
}

}  // namespace supertwist::sim
