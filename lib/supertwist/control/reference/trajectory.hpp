// Reference trajectories x_d(t) with v_d = dx_d/dt and a_d = d^2x_d/dt^2, C^2 as Assumption 1
// requires, plus the desired yaw psi_d of (13c)-(13d); each sample is a TrajectoryPoint
// (measurement.hpp).
#pragma once

#include "supertwist/control/measurement.hpp"
#include "supertwist/math/field_table.hpp"
#include "supertwist/math/types.hpp"

namespace supertwist::control {

/// A reference the position controller tracks. sample() is const and allocation-free.
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  [[nodiscard]] virtual TrajectoryPoint sample(Scalar t) const noexcept = 0;
};

/// Constant set-point.
class HoverTrajectory final : public Trajectory {
 public:
  explicit HoverTrajectory(const Vec3& position, Scalar yaw = 0.0);
  [[nodiscard]] TrajectoryPoint sample(Scalar t) const noexcept override;

 private:
  Vec3 position_;
  Scalar yaw_;
};

struct CircleParams {
  Vec3 center{0.0, 0.0, 1.5};  ///< [m]
  Scalar radius = 1.0;         ///< [m], > 0
  Scalar angular_rate = 0.5;   ///< w [rad/s], != 0 (sign sets the direction)
  Scalar phase = 0.0;          ///< [rad]
  Scalar yaw = 0.0;            ///< psi_d [rad]
  /// The table, plus angular_rate != 0. Throws fields::FieldError ("trajectory.radius").
  void validate() const;

  static constexpr const char* kSection = "trajectory";  ///< With "type: circle".
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"center", "m", Range::closed(-1e5, 1e5)}, p.center);
    v(Field{"radius", "m", Range::positive(1e4)}, p.radius);
    v(Field{"angular_rate", "rad/s", Range::closed(-100.0, 100.0)}, p.angular_rate);
    v(Field{"phase", "rad", Range::closed(-100.0, 100.0)}, p.phase);
    v(Field{"yaw", "rad", Range::closed(-10.0, 10.0)}, p.yaw);
  }
};

/// Horizontal circle: x_d = c + r [cos(w t + phase), sin(w t + phase), 0].
/// The paper's reference (Section IV) is r = 1 m, w = 0.5 rad/s, c = [0, 0, 1.5] m.
class CircleTrajectory final : public Trajectory {
 public:
  using Params = CircleParams;
  explicit CircleTrajectory(const Params& p = Params{});
  [[nodiscard]] TrajectoryPoint sample(Scalar t) const noexcept override;

 private:
  Params p_;
};

struct LemniscateParams {
  Vec3 center{0.0, 0.0, 1.5};  ///< [m]
  Scalar half_width = 1.0;     ///< a [m], > 0
  Scalar period = 20.0;        ///< [s], > 0
  Scalar yaw = 0.0;            ///< psi_d [rad]
  void validate() const;       ///< The table; throws fields::FieldError ("trajectory.period").

  static constexpr const char* kSection = "trajectory";  ///< With "type: lemniscate".
  template <class Self, class V>
  static void visit_fields(Self& p, V&& v) {
    using fields::Field, fields::Range;
    v(Field{"center", "m", Range::closed(-1e5, 1e5)}, p.center);
    v(Field{"half_width", "m", Range::positive(1e4)}, p.half_width);
    v(Field{"period", "s", Range::positive(1e6)}, p.period);
    v(Field{"yaw", "rad", Range::closed(-10.0, 10.0)}, p.yaw);
  }
};

/// Figure-eight (lemniscate of Gerono): x_d = c + [a sin(w t), (a/2) sin(2 w t), 0],
/// w = 2 pi / period. Width 2a along x, height a along y.
class LemniscateTrajectory final : public Trajectory {
 public:
  using Params = LemniscateParams;
  explicit LemniscateTrajectory(const Params& p = Params{});
  [[nodiscard]] TrajectoryPoint sample(Scalar t) const noexcept override;

 private:
  Params p_;
  Scalar w_;
};

}  // namespace supertwist::control
