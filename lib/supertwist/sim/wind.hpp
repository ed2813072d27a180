// Wind in the simulator: a mean wind vector, Dryden turbulence and a discrete (1 - cos) gust,
// all in the inertial frame (z up), all describing where the air moves to (a mean of [3, 0, 0]
// blows along +x). The plant's aerodynamic forces of (1b) act on the velocity relative to the air,
// v_air = v - w (quadrotor_model.hpp); the sensors, and so the controller and the observer, keep
// seeing the ground velocity, as on a real vehicle.
//
// Turbulence: the Dryden forms of MIL-F-8785C (MIL-HDBK-1797's are the same with L_v, L_w halved),
// a frozen field the vehicle moves through at its speed relative to the mean air, V (at least
// kMinDrydenAirspeed: hovering in still air, the field would never change). Per component, with
// tau = L / V and p = 1 / tau,
//   u (longitudinal)       H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + tau_u s)
//   v, w (lateral, vertical) H(s) = sigma sqrt(L / (pi V)) (1 + sqrt(3) tau s) / (1 + tau s)^2
// so that R_u(xi) = sigma_u^2 exp(-xi / L_u) and R_v(xi) = sigma_v^2 exp(-xi / L_v)(1 - xi / 2L_v)
// over a distance xi = V dt. u is a first-order Gauss-Markov process; v and w are the output
// sqrt(3) x1 + (1 - sqrt(3)) x2 of two lags in cascade, x1' = p (n - x1), x2' = p (x1 - x2). Each
// is discretised exactly for the step dt (its transition e^{A dt} and the covariance of its noise
// over the step), so the statistics do not depend on the rate it is stepped at, and V and L may
// change from one step to the next. The processes are kept at unit variance and scaled by sigma.
// Axes: u along the horizontal mean wind (inertial x when there is none), v to its left, w up.
//
// Intensities and scale lengths: explicit (sigma [m/s], length [m] per component), or a level of
// the low-altitude model, from the wind speed at 20 ft, W20 = 15 / 30 / 45 kt (light / moderate /
// severe), at height h above the ground in feet (clamped to [10, 1000] ft, the model's range):
//   L_w = h,   L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
//   sigma_w = 0.1 W20,   sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4.
// At 1.5 m (10 ft after the clamp): L_w 3.05 m, L_u = L_v 23.0 m; sigma_w 0.77 / 1.54 / 2.32 m/s,
// sigma_u 1.51 / 3.03 / 4.54 m/s.
//
// Gust: w_g(t) = A/2 (1 - cos(2 pi (t - t0) / T)) along the unit direction d for t0 <= t <= t0 + T
// (zero outside): it rises from 0 to the amplitude A at t0 + T/2 and falls back by t0 + T. In
// time, not distance: a hovering vehicle crosses no gust front.
//
// Random numbers: the turbulence draws from its own generator, seeded from the run's seed
// (turbulence_seed), so switching wind on or off leaves the sensor noise of a run as it was. Five
// normal draws per step with turbulence, none without. Nothing allocates after construction.
#pragma once

#include <cstdint>

#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"
#include "supertwist/sim/random.hpp"

namespace supertwist::sim {

enum class TurbulenceLevel { kNone, kLight, kModerate, kSevere, kExplicit };
/// "none", "light", "moderate", "severe", "explicit".
const char* turbulence_level_name(TurbulenceLevel level) noexcept;
/// W20 of a level of the low-altitude model [m/s] (15, 30, 45 kt); 0 for none and explicit.
Scalar turbulence_w20_mps(TurbulenceLevel level) noexcept;

/// The slowest the vehicle is taken to move through the turbulence field [m/s].
inline constexpr Scalar kMinDrydenAirspeed = 1.0;

/// Intensities and scale lengths of the three components (u, v, w).
struct DrydenScales {
  Vec3 sigma_mps = Vec3::Zero();  ///< sigma_u, sigma_v, sigma_w [m/s]
  Vec3 length_m = Vec3::Ones();   ///< L_u, L_v, L_w [m]
};
/// MIL-F-8785C's low-altitude intensities and lengths at height_m above the ground (see the top).
DrydenScales low_altitude_dryden(Scalar w20_mps, Scalar height_m) noexcept;

struct TurbulenceParams {
  TurbulenceLevel level = TurbulenceLevel::kNone;
  DrydenScales scales;  ///< level explicit only: sigma >= 0, length > 0.

  /// The fields of an explicit turbulence ("wind.turbulence.sigma").
  static constexpr const char* kSection = "wind.turbulence";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"sigma", "m/s", Range::non_negative(50.0)}, p.scales.sigma_mps);
    v(Field{"length", "m", Range::closed(0.01, 1e5)}, p.scales.length_m);
  }
};

struct GustParams {
  Scalar amplitude_mps = 0.0;     ///< A, the peak [m/s] (0: no gust), >= 0.
  Vec3 direction{1.0, 0.0, 0.0};  ///< Where the gust blows to; normalised on use, non-zero.
  Scalar start_s = 0.0;           ///< t0 [s], >= 0.
  Scalar length_s = 1.0;          ///< T [s], > 0.

  static constexpr const char* kSection = "wind.gust";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"amplitude", "m/s", Range::non_negative(50.0)}, p.amplitude_mps);
    v(Field{"direction", "", Range::closed(-1e3, 1e3)}, p.direction);
    v(Field{"start", "s", Range::non_negative(1e6)}, p.start_s);
    v(Field{"length", "s", Range::closed(1e-3, 1e5)}, p.length_s);
  }
};

struct WindParams {
  Vec3 mean_mps = Vec3::Zero();  ///< Mean wind [m/s], inertial frame.
  TurbulenceParams turbulence;
  GustParams gust;

  /// Anything but still air.
  [[nodiscard]] bool any() const noexcept {
    return !mean_mps.isZero(0.0) || turbulence.level != TurbulenceLevel::kNone ||
           gust.amplitude_mps > 0.0;
  }
  /// The tables, and a gust with a direction. Throws fields::FieldError ("wind.gust.direction").
  void validate() const;

  static constexpr const char* kSection = "wind";
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    v(fields::Field{"mean", "m/s", fields::Range::closed(-50.0, 50.0)}, p.mean_mps);
  }
};

/// The seed of the turbulence's generator for a run seed (a SplitMix64 step of it).
std::uint64_t turbulence_seed(std::uint64_t run_seed) noexcept;

class Wind {
 public:
  explicit Wind(const WindParams& p = {}, std::uint64_t run_seed = 1);

  /// Back to the start: the turbulence drawn afresh from its stationary distribution.
  void reset(std::uint64_t run_seed) noexcept;

  /// The wind for the step [t, t + dt] of a vehicle at height_m above the ground moving at v_W
  /// (ground velocity): mean + gust(t) + turbulence, the turbulence first advanced by dt (not on
  /// the first call after reset: the step starts from the drawn state). Allocation-free.
  const Vec3& update(Scalar t, Scalar dt, Scalar height_m, const Vec3& v_W) noexcept;

  [[nodiscard]] const Vec3& velocity() const noexcept { return w_W_; }  ///< Last update [m/s].
  [[nodiscard]] const Vec3& turbulence_W() const noexcept { return turb_W_; }
  /// The turbulence's components u, v, w at the last update [m/s] (its axes, see the top).
  [[nodiscard]] const Vec3& turbulence_uvw() const noexcept { return uvw_; }
  [[nodiscard]] const DrydenScales& scales() const noexcept { return scales_; }
  [[nodiscard]] Scalar gust(Scalar t) const noexcept;  ///< Gust speed at t [m/s].
  [[nodiscard]] const WindParams& params() const noexcept { return p_; }

 private:
  void draw_stationary() noexcept;
  void advance(Scalar dt, Scalar airspeed) noexcept;

  WindParams p_;
  Vec3 gust_dir_ = Vec3::UnitX();
  Vec3 u_axis_ = Vec3::UnitX();  // turbulence axes in the inertial frame
  Vec3 v_axis_ = Vec3::UnitY();
  Random rng_;
  Scalar u_ = 0.0;              // unit-variance u
  Scalar v1_ = 0.0, v2_ = 0.0;  // the two lags of v
  Scalar w1_ = 0.0, w2_ = 0.0;  // and of w
  bool started_ = false;
  DrydenScales scales_;
  Vec3 uvw_ = Vec3::Zero();
  Vec3 turb_W_ = Vec3::Zero();
  Vec3 w_W_ = Vec3::Zero();
};

/// One exact step of the unit-variance Dryden processes over dt at pole p = V / L [1/s]:
/// u' = a u + sqrt(1 - a^2) n (first order), and the transition and noise covariance of the
/// two-lag cascade (x1, x2). Exposed for the tests.
struct DrydenStep {
  Scalar a = 1.0;                    ///< e^{-p dt}
  Scalar phi21 = 0;                  ///< e^{-p dt} p dt: x2 += phi21 x1
  Scalar l11 = 0, l21 = 0, l22 = 0;  ///< Cholesky factor of the cascade's noise covariance
  Scalar q11 = 0, q12 = 0, q22 = 0;  ///< that covariance
  Scalar u_noise = 0;                ///< sqrt(1 - a^2)
};
DrydenStep dryden_step(Scalar pole, Scalar dt) noexcept;

}  // namespace supertwist::sim
