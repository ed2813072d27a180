// State-age compensation: a measured state is old when the controller uses it (the vehicle's
// estimator, the link), and the command computed from it acts later still (the link back). The
// predictor carries the sample forward, from the instant it was taken to the instant the command
// will take effect, with the controller's own vehicle model (VehicleModel: (1a)-(1c) with the
// lift and drag of (1b)), the commands already sent that act over that interval and the current
// thrust-loss estimate:
//   M v' = (f_th - f_loss) R e3 - M g e3 - (L + D),   x' = v,   R' = R [omega]x,
// where f_th and omega are the command in effect at each instant (CommandHistory: the one sent
// command_delay earlier) and f_loss is held. The body rates are taken as tracked at once (the
// autopilot's rate loop is several times faster than the outer loop); the attitude is integrated
// from them. An attitude command is flown as the autopilot's proportional attitude loop would:
// omega = K (2 vec(q^-1 q_d)) + the yaw feed-forward mapped into the body, with K the
// attitude_gain (PX4's MC_ROLL_P, MC_PITCH_P, MC_YAW_P; without its thrust-first yaw weighting).
// Semi-implicit Euler in steps of at most max_step_s. No allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "supertwist/control/measurement.hpp"
#include "supertwist/control/vehicle_model.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

/// One command as sent: when [ns, the owner's clock], the thrust the controller computed [N], and
/// either the body rates [rad/s, FLU] or (attitude) the attitude and a world yaw-rate
/// feed-forward [rad/s].
struct SentCommand {
  std::int64_t t_ns = 0;
  Scalar f_th_N = 0.0;
  Vec3 omega_B = Vec3::Zero();
  bool attitude = false;
  Quat q_WB_d = Quat::Identity();
  Scalar yaw_rate = 0.0;
};

/// The commands sent over the last kCapacity periods (2.56 s at 200 Hz), oldest overwritten.
class CommandHistory {
 public:
  static constexpr std::size_t kCapacity = 512;
  void clear() noexcept { size_ = 0; }
  /// Appends a command; times must not go backwards (an earlier one is ignored).
  void push(const SentCommand& c) noexcept;
  /// The command in effect for a send time t: the latest sent at or before t; the oldest kept when
  /// t is earlier than all of them; nullptr when empty.
  [[nodiscard]] const SentCommand* at(std::int64_t t_ns) const noexcept;
  /// When the first command after t was sent; INT64_MAX when none was.
  [[nodiscard]] std::int64_t next_after(std::int64_t t_ns) const noexcept;
  [[nodiscard]] std::size_t size() const noexcept { return size_; }

 private:
  [[nodiscard]] const SentCommand& nth(std::size_t i) const noexcept {  // 0 = oldest
    return ring_[(head_ + kCapacity - size_ + i) % kCapacity];
  }
  /// Index of the last command sent at or before t (0 when t is earlier than all); size_ > 0.
  [[nodiscard]] std::size_t index_at(std::int64_t t_ns) const noexcept;
  std::array<SentCommand, kCapacity> ring_{};
  std::size_t head_ = 0;  ///< Where the next one goes
  std::size_t size_ = 0;
};

struct PredictionRequest {
  Measurement sample;                 ///< The state as measured (x_W, v_W, euler, omega_B).
  std::int64_t sample_ns = 0;         ///< When it was taken [ns, the history's clock].
  std::int64_t until_ns = 0;          ///< Predict to this instant [ns] (>= sample_ns).
  std::int64_t command_delay_ns = 0;  ///< A command sent at s acts from s + this [ns], >= 0.
  Scalar f_loss_N = 0.0;              ///< The thrust loss held over the interval [N].
  Scalar max_step_s = 0.005;          ///< Integration step at most [s], > 0.
  Vec3 attitude_gain{6.5, 6.5, 2.8};  ///< For attitude commands [1/s].
};

/// The sample carried to until_ns (see the top of this file): position, velocity, attitude (as
/// euler) and body rates (the last command's). With no history, or until_ns <= sample_ns, the
/// sample itself. Never non-finite for finite input: a non-finite result gives the sample back.
[[nodiscard]] Measurement predict_state(const VehicleModel& model, const PredictionRequest& r,
                                        const CommandHistory& history) noexcept;

}  // namespace supertwist::control
