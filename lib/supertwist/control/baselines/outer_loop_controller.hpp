// The outer (position) controller the simulator and the PX4 bridge fly with: measured state and
// reference in, thrust and body-rate command out. The paper's method (FaultTolerantController) is
// one implementation; the baselines it is compared with are the others:
//   stc-sto       the paper: STO (7)-(8) in the body frame + STC (10)-(14) with compensation (13a);
//   stc-only      the same STC with the compensation always off (the observer runs, unused);
//   cascaded-pid  PX4's multicopter position controller (P position, PID velocity) + attitude P;
//   inertial-sto  a three-axis super-twisting disturbance observer in the inertial frame feeding
//                 the same STC (the alternative Remark 2 argues against).
// update() never allocates and never produces a non-finite command (it keeps the last one).
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "supertwist/control/fault_tolerant_controller.hpp"

namespace supertwist::control {

enum class ControllerKind { kStcSto, kStcOnly, kCascadedPid, kInertialSto };

/// "stc-sto", "stc-only", "cascaded-pid", "inertial-sto".
const char* controller_kind_name(ControllerKind k) noexcept;

class OuterLoopController {
 public:
  virtual ~OuterLoopController() = default;
  virtual void reset() noexcept = 0;
  /// One step at the controller rate; `compensation` is the schedule's flag (ignored by
  /// controllers without compensation). Returns false and keeps the last command on bad input.
  virtual bool update(const Measurement& y, const TrajectoryPoint& ref, bool compensation,
                      Scalar dt) noexcept = 0;
  /// One step with the observer and the controller on different measurements (the bridge's
  /// state-age compensation, control/state_predictor.hpp): the observer on y_observer, the sample
  /// as it was taken, with observer_thrust_N the thrust that acted at that instant; the controller
  /// on y_control, the state predicted to when the command takes effect. Controllers without an
  /// observer step on y_control.
  virtual bool update(const Measurement& y_observer, Scalar observer_thrust_N,
                      const Measurement& y_control, const TrajectoryPoint& ref, bool compensation,
                      Scalar dt) noexcept {
    (void)y_observer;
    (void)observer_thrust_N;
    return update(y_control, ref, compensation, dt);
  }
  [[nodiscard]] virtual const Command& command() const noexcept = 0;
  /// Newtons <-> normalised thrust, as the autopilot is fed.
  [[nodiscard]] virtual const ThrustNormalizer& normalizer() const noexcept = 0;
  /// True when command().f_loss_hat_N is a thrust-loss estimate (false for cascaded-pid).
  [[nodiscard]] virtual bool estimates_thrust_loss() const noexcept = 0;
  [[nodiscard]] virtual ControllerKind kind() const noexcept = 0;

  // Hover calibration (hover_calibration.hpp): only the controllers built on the paper's observer
  // (stc-sto, stc-only) support it.
  [[nodiscard]] virtual bool supports_hover_calibration() const noexcept { return false; }
  /// The loss the observer's last step compensates (or would: stc-only) [N]: v1 for the paper's
  /// design, f̂ for the adaptive one (ObserverOutput::compensated_N); NaN without the observer.
  [[nodiscard]] virtual Scalar compensated_loss_N() const noexcept {
    return std::numeric_limits<Scalar>::quiet_NaN();
  }
  /// The loss the thrust-margin failsafe watches (fault_monitor.hpp) [N]: the one the controller
  /// compensates where there is one (the paper design's v1, the adaptive design's f̂: the paper's
  /// f̂ = alpha sig(e) + v1 carries the measurement's noise through alpha sig(e), and the margin is
  /// about the thrust the controller really asks for), else the command's f̂_loss (inertial-sto's
  /// body-z estimate). The fault alarm watches the command's f̂_loss: v1 moves at most beta per
  /// second, too slowly to tell a step from its chatter in turbulence.
  [[nodiscard]] Scalar watched_loss_N() const noexcept {
    const Scalar c = compensated_loss_N();
    return std::isfinite(c) ? c : command().f_loss_hat_N;
  }
  /// Sets the normaliser's hover thrust and resets the observer
  /// (FaultTolerantController::recalibrate_hover); false when not supported or out of (0, 1).
  virtual bool recalibrate_hover(Scalar /*hover_thrust*/) noexcept { return false; }
};

struct CascadedPidParams;  // cascaded_pid_controller.hpp

/// Builds the outer controller of the given kind from the shared parameters (model, observer
/// gains, STC gains, normaliser) and the PID gains (cascaded-pid only). The switch over the kinds
/// has no default, so a kind added to ControllerKind without a case here is a -Wswitch warning.
std::unique_ptr<OuterLoopController> make_outer_loop_controller(
    ControllerKind kind, const FaultTolerantControllerParams& p, const CascadedPidParams& pid);

}  // namespace supertwist::control
