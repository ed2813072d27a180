#include "supertwist/record/log_row.hpp"

namespace supertwist::record {

LogRow make_log_row(Scalar t, const Vec3& x_W, const Vec3& v_W, const Vec3& eul,
                    const Vec3& omega_B, const control::TrajectoryPoint& ref,
                    const control::Command& cmd, Scalar throttle, Scalar f_loss, bool fault_active,
                    bool comp_active, bool alarm) noexcept {
  LogRow r;
  r.t = t;
  r.x = x_W.x();
  r.y = x_W.y();
  r.z = x_W.z();
  r.vx = v_W.x();
  r.vy = v_W.y();
  r.vz = v_W.z();
  r.phi = eul.x();
  r.theta = eul.y();
  r.psi = eul.z();
  r.p = omega_B.x();
  r.q = omega_B.y();
  r.r = omega_B.z();
  r.xd = ref.position.x();
  r.yd = ref.position.y();
  r.zd = ref.position.z();
  r.ex = r.x - r.xd;
  r.ey = r.y - r.yd;
  r.ez = r.z - r.zd;
  r.f_th = cmd.f_th_N;
  r.throttle = throttle;
  r.f_loss = f_loss;
  r.f_loss_hat = cmd.f_loss_hat_N;
  r.dk_hat = cmd.dk_hat;
  r.e_v = cmd.e_v_Ns;
  r.phi_d = cmd.euler_d.x();
  r.theta_d = cmd.euler_d.y();
  r.psi_d = cmd.euler_d.z();
  r.p_d = cmd.omega_d_B.x();
  r.q_d = cmd.omega_d_B.y();
  r.r_d = cmd.omega_d_B.z();
  r.fault_active = fault_active ? 1.0 : 0.0;
  r.comp_active = comp_active ? 1.0 : 0.0;
  r.alarm = alarm ? 1.0 : 0.0;
  return r;
}

}  // namespace supertwist::record
