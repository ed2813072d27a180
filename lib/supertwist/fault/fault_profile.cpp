#include "supertwist/fault/fault_profile.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "supertwist/math/params_check.hpp"
#include "supertwist/math/scalar_math.hpp"

namespace supertwist::fault {

Profile Profile::abrupt(Scalar magnitude, Scalar t0, Scalar t1, Scalar ramp_s) noexcept {
  return Profile{magnitude, t0, t1, ramp_s};
}

Profile Profile::gradual(Scalar magnitude, Scalar t0, Scalar t1, Scalar ramp_s) noexcept {
  return Profile{magnitude, t0, t1, ramp_s};
}

Scalar Profile::value(Scalar t) const noexcept {
  if (magnitude == 0.0 || t < t_start_s || t > t_end_s) return 0.0;
  const Scalar up = (t - t_start_s) / ramp_s;
  const Scalar down = (t_end_s - t) / ramp_s;
  return magnitude * math::clamp(std::min(up, down), 0.0, 1.0);
}

void Profile::validate(const char* section, const char* magnitude_key) const {
  const std::string f(section);
  check::finite(f + "." + magnitude_key, magnitude);
  check::finite(f + ".start", t_start_s);
  check::finite(f + ".end", t_end_s);
  if (t_end_s < t_start_s) check::fail(f + ".end", t_end_s, "must be >= " + f + ".start");
  check::positive(f + ".ramp", ramp_s);
}

Scalar ThrustFault::loss_N(Scalar t, Scalar f_th_N, Scalar sizing_mass_kg) const noexcept {
  switch (type) {
    case FaultType::kAdditive:
      return sizing_mass_kg * profile.value(t);
    case FaultType::kEffectiveness:
      return profile.value(t) * f_th_N;
    case FaultType::kNone:
    default:
      return 0.0;
  }
}

void ThrustFault::validate() const {
  profile.validate("fault");
  if (type == FaultType::kEffectiveness) {
    check::in_range("fault.magnitude", profile.magnitude, 0.0, 1.0);
  }
}

void CompensationWindow::validate() const {
  check::finite("compensation.on", t_on_s);
  if (std::isnan(t_off_s) || t_off_s < t_on_s) {
    check::fail("compensation.off", t_off_s, "must be >= compensation.on");
  }
}

bool MotorFaults::any() const noexcept {
  return std::any_of(dk.begin(), dk.end(), [](const Profile& p) { return p.magnitude != 0.0; });
}

Vec4 MotorFaults::effectiveness(Scalar t) const noexcept {
  return {1.0 - dk[0].value(t), 1.0 - dk[1].value(t), 1.0 - dk[2].value(t), 1.0 - dk[3].value(t)};
}

bool MotorFaults::active(Scalar t) const noexcept {
  return std::any_of(dk.begin(), dk.end(), [t](const Profile& p) { return p.active(t); });
}

void MotorFaults::validate() const {
  for (std::size_t i = 0; i < dk.size(); ++i) {
    const std::string f = "motor_faults[motor " + std::to_string(i + 1) + "]";
    dk[i].validate(f.c_str(), "dk");
    check::in_range(f + ".dk", dk[i].magnitude, 0.0, 1.0);
  }
}

}  // namespace supertwist::fault
