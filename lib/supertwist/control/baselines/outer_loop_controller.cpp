#include "supertwist/control/baselines/outer_loop_controller.hpp"

#include "supertwist/control/baselines/cascaded_pid_controller.hpp"
#include "supertwist/control/baselines/inertial_sto_controller.hpp"

namespace supertwist::control {

// Both switches below cover every ControllerKind and have no default: a new kind without a case
// is a -Wswitch warning. The return after each switch is reached only by a value cast from outside
// the enum, which gets the paper's controller.

const char* controller_kind_name(ControllerKind k) noexcept {
  switch (k) {
    case ControllerKind::kStcSto:
      return "stc-sto";
    case ControllerKind::kStcOnly:
      return "stc-only";
    case ControllerKind::kCascadedPid:
      return "cascaded-pid";
    case ControllerKind::kInertialSto:
      return "inertial-sto";
  }
  return "stc-sto";
}

namespace {
/// stc-sto and stc-only: the paper's FaultTolerantController; stc-only never compensates.
class StcController final : public OuterLoopController {
 public:
  StcController(const FaultTolerantControllerParams& p, bool compensate)
      : ftc_(p), compensate_(compensate) {}
  void reset() noexcept override { ftc_.reset(); }
  bool update(const Measurement& y, const TrajectoryPoint& ref, bool compensation,
              Scalar dt) noexcept override {
    return ftc_.update(y, ref, compensate_ && compensation, dt);
  }
  bool update(const Measurement& y_observer, Scalar observer_thrust_N, const Measurement& y_control,
              const TrajectoryPoint& ref, bool compensation, Scalar dt) noexcept override {
    return ftc_.update(y_observer, observer_thrust_N, y_control, ref, compensate_ && compensation,
                       dt);
  }
  [[nodiscard]] const Command& command() const noexcept override { return ftc_.command(); }
  [[nodiscard]] const ThrustNormalizer& normalizer() const noexcept override {
    return ftc_.normalizer();
  }
  [[nodiscard]] bool estimates_thrust_loss() const noexcept override { return true; }
  [[nodiscard]] ControllerKind kind() const noexcept override {
    return compensate_ ? ControllerKind::kStcSto : ControllerKind::kStcOnly;
  }
  [[nodiscard]] bool supports_hover_calibration() const noexcept override { return true; }
  [[nodiscard]] Scalar compensated_loss_N() const noexcept override {
    return ftc_.observer().output().compensated_N;
  }
  bool recalibrate_hover(Scalar hover_thrust) noexcept override {
    return ftc_.recalibrate_hover(hover_thrust);
  }

 private:
  FaultTolerantController ftc_;
  bool compensate_;
};
}  // namespace

std::unique_ptr<OuterLoopController> make_outer_loop_controller(
    ControllerKind kind, const FaultTolerantControllerParams& p, const CascadedPidParams& pid) {
  switch (kind) {
    case ControllerKind::kStcSto:
      return std::make_unique<StcController>(p, true);
    case ControllerKind::kStcOnly:
      return std::make_unique<StcController>(p, false);
    case ControllerKind::kCascadedPid:
      return std::make_unique<CascadedPidController>(p, pid);
    case ControllerKind::kInertialSto:
      return std::make_unique<InertialStoController>(p);
  }
  return std::make_unique<StcController>(p, true);
}

}  // namespace supertwist::control
