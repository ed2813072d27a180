// Baseline for Remark 2: a three-axis super-twisting disturbance observer in the INERTIAL frame
// feeding the paper's STC, instead of the paper's one-axis observer in the body frame.
//   dv̂/dt = (R e3 f_th - L - D)/M - g e3 - d̂/M,   e = M (v̂ - v),
//   d̂_i = alpha sig(e_i) + v1_i,   dv1_i/dt = beta sign(e_i)        (i = x, y, z)
// d̂ is the force the vehicle is missing (a thrust loss f_loss appears as d = R e3 f_loss, spread
// over the three axes). The controller compensates with the integral part, as (13a) does:
// M u is replaced by M u + v1 before the thrust and attitude of (13b)-(13d) are computed -- done
// by handing the paper's STC the reference acceleration a_d + v1/M, which its feed-forward (12)
// adds to u, with the STC's own body-z compensation of (13a) off. For the log,
// the body-z projection f̂_loss = (R^T d̂)_z is reported. Same alpha, beta as the paper's observer,
// same explicit Euler order as ThrustLossObserver.
#pragma once

#include "supertwist/control/baselines/outer_loop_controller.hpp"

namespace supertwist::control {

class InertialDisturbanceObserver {
 public:
  InertialDisturbanceObserver(const VehicleModel& model, const ObserverParams& p);
  void reset() noexcept;
  /// One step with the measurement and the thrust commanded over the last step [N].
  bool update(const Vec3& v_W, const Vec3& euler, Scalar f_th_N, Scalar dt) noexcept;
  [[nodiscard]] const Vec3& estimate_N() const noexcept { return d_hat_; }  ///< d̂ [N]
  [[nodiscard]] const Vec3& integral_N() const noexcept { return v1_; }     ///< v1 [N]
  [[nodiscard]] const Vec3& innovation() const noexcept { return e_; }      ///< e [N]

 private:
  VehicleModel model_;
  ObserverParams p_;
  bool initialized_ = false;
  Vec3 v_hat_ = Vec3::Zero(), v1_ = Vec3::Zero(), d_hat_ = Vec3::Zero(), e_ = Vec3::Zero();
  Vec3 a_known_ = Vec3::Zero();  // (R e3 f_th - L - D)/M - g e3 without the f_th part, step k-1
  Vec3 thrust_dir_ = Vec3::UnitZ();
  Scalar v1_limit_ = 0.0;
};

class InertialStoController final : public OuterLoopController {
 public:
  explicit InertialStoController(const FaultTolerantControllerParams& p);
  void reset() noexcept override;
  bool update(const Measurement& y, const TrajectoryPoint& ref, bool compensation,
              Scalar dt) noexcept override;
  bool update(const Measurement& y_observer, Scalar observer_thrust_N, const Measurement& y_control,
              const TrajectoryPoint& ref, bool compensation, Scalar dt) noexcept override;
  [[nodiscard]] const Command& command() const noexcept override { return cmd_; }
  [[nodiscard]] const ThrustNormalizer& normalizer() const noexcept override { return normalizer_; }
  [[nodiscard]] bool estimates_thrust_loss() const noexcept override { return true; }
  [[nodiscard]] ControllerKind kind() const noexcept override {
    return ControllerKind::kInertialSto;
  }
  [[nodiscard]] const InertialDisturbanceObserver& observer() const noexcept { return observer_; }

 private:
  InertialDisturbanceObserver observer_;
  PositionController controller_;
  ThrustNormalizer normalizer_;
  Command cmd_{};
};

}  // namespace supertwist::control
