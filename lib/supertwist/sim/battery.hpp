// The battery, and how its sag takes thrust away (off by default: an ideal supply, as in the
// paper). A LiPo pack of `cells` in series:
//
//   open-circuit cell voltage  V_oc(SoC): a typical LiPo curve at rest, piecewise linear between
//                              (SoC, V) = (0, 3.27) (0.05, 3.61) (0.1, 3.69) (0.2, 3.73)
//                              (0.3, 3.77) (0.4, 3.79) (0.5, 3.82) (0.6, 3.87) (0.7, 3.92)
//                              (0.8, 3.98) (0.9, 4.06) (1, 4.2);
//   terminal voltage           V = n V_oc(SoC) - I R, R the pack's internal resistance;
//   power drawn                P = k sum_i F_i^{3/2} (momentum theory: a rotor's induced power
//   grows
//                              as thrust^{3/2}), k set so that hovering (four motors at M g / 4)
//                              draws hover_power; I = P / V, i.e. the root of R I^2 - n V_oc I + P;
//   charge                     dSoC/dt = -I / capacity;
//   thrust                     a motor's thrust at full throttle falls with the square of the
//                              voltage (thrust ~ speed^2, speed ~ voltage):
//                              F_max(V) = F_max (V / (n v_full))^2, F_max the vehicle's
//                              motor_max_thrust at v_full (4.2 V) per cell.
//
// So the motors lose 1 - (3.27 / 4.2)^2 = 39 % of their thrust at full throttle over a discharge
// (46 % under a hover load): a slow, real loss that is not a fault. PX4's battery compensation
// (MC_BAT_SCALE_EN, `px4_compensation`) multiplies the thrust and torque setpoints by its battery
// scale, clamp(BAT_V_CHARGED / cell voltage, 1, 1.3) (PX4's Battery::computeScale), the cell
// voltage low-passed with a 1 s time constant here; the product is clipped to 1 as PX4 clips it.
// The state is updated once per physics tick from the motors' thrust, after the RK4 step; nothing
// allocates. A charge that runs out holds at 0 (the curve's 3.27 V): the vehicle flies on as the
// voltage says, it is not cut off.
#pragma once

#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::sim {

struct BatteryParams {
  bool enabled = false;                    ///< Off: an ideal supply (the paper's).
  int cells = 4;                           ///< In series (4S), 1..16.
  Scalar capacity_mAh = 1500.0;            ///< > 0.
  Scalar initial_charge = 1.0;             ///< SoC at t = 0, [0, 1].
  Scalar internal_resistance_ohm = 0.06;   ///< The pack's [Ohm], >= 0.
  Scalar hover_power_W = 150.0;            ///< Electrical power to hover [W], > 0.
  Scalar full_cell_voltage = 4.2;          ///< v_full: the cell voltage of motor_max_thrust [V].
  bool px4_compensation = false;           ///< PX4's MC_BAT_SCALE_EN.
  Scalar px4_charged_cell_voltage = 4.05;  ///< PX4's BAT_V_CHARGED [V].
  void validate() const { fields::check_fields(*this); }

  static constexpr const char* kSection = "battery";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"enabled", "", {}}, p.enabled);
    v(Field{"cells", "", Range::closed(1, 16)}, p.cells);
    v(Field{"capacity", "mAh", Range::closed(1.0, 1e6)}, p.capacity_mAh);
    v(Field{"initial_charge", "", Range::closed(0.0, 1.0)}, p.initial_charge);
    v(Field{"internal_resistance", "Ohm", Range::non_negative(10.0)}, p.internal_resistance_ohm);
    v(Field{"hover_power", "W", Range::closed(1.0, 1e5)}, p.hover_power_W);
    v(Field{"full_cell_voltage", "V", Range::closed(3.5, 4.5)}, p.full_cell_voltage);
    v(Field{"px4_compensation", "", {}}, p.px4_compensation);
    v(Field{"px4_charged_cell_voltage", "V", Range::closed(3.0, 4.5)}, p.px4_charged_cell_voltage);
  }
};

/// Open-circuit voltage of one LiPo cell at state of charge soc (clamped to [0, 1]) [V].
Scalar lipo_open_circuit_voltage(Scalar soc) noexcept;

class Battery {
 public:
  /// hover_thrust_per_motor_N: M g / 4, for the power constant k.
  Battery(const BatteryParams& p, Scalar hover_thrust_per_motor_N);
  void reset() noexcept;
  /// One physics step of dt with the motors' thrust F [N] (their state, before effectiveness).
  void step(const Vec4& F, Scalar dt) noexcept;

  [[nodiscard]] Scalar soc() const noexcept { return soc_; }
  [[nodiscard]] Scalar voltage() const noexcept { return v_; }  ///< Pack, under load [V]
  [[nodiscard]] Scalar cell_voltage() const noexcept { return v_ / p_.cells; }
  [[nodiscard]] Scalar current() const noexcept { return i_; }  ///< [A]
  [[nodiscard]] Scalar used_mAh() const noexcept { return used_mAh_; }
  /// F_max(V) / F_max: what is left of the motors' thrust at full throttle.
  [[nodiscard]] Scalar thrust_ratio() const noexcept { return ratio_; }
  /// PX4's battery scale (1 without compensation).
  [[nodiscard]] Scalar px4_scale() const noexcept { return scale_; }
  [[nodiscard]] const BatteryParams& params() const noexcept { return p_; }

 private:
  void settle_voltage(Scalar power_W) noexcept;

  BatteryParams p_;
  Scalar k_;  ///< P = k sum F^{3/2}
  Scalar soc_ = 1.0, v_ = 0.0, i_ = 0.0, used_mAh_ = 0.0, ratio_ = 1.0, scale_ = 1.0;
  Scalar cell_filtered_ = 0.0;
  bool started_ = false;
};

}  // namespace supertwist::sim
