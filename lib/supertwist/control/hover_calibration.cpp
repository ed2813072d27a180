#include "supertwist/control/hover_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <stdexcept>

#include "supertwist/control/thrust_normalizer.hpp"

namespace supertwist::control {

HoverCalibrator::HoverCalibrator(Scalar configured, Scalar seconds, Scalar controller_hz)
    : configured_(configured), seconds_(seconds) {
  if (!(configured > 0.0 && configured < 1.0) || !(seconds > 0.0) || !(controller_hz > 0.0)) {
    throw std::invalid_argument(
        "HoverCalibrator: needs a hover thrust in (0, 1), seconds > 0 and a rate > 0");
  }
  samples_.reserve(static_cast<std::size_t>(std::ceil(seconds * controller_hz / 2.0)) + 2);
  scratch_.reserve(samples_.capacity());
}

namespace {
/// The median of [first, last) (sorted in place); not empty.
Scalar median_of(std::vector<Scalar>::iterator first, std::vector<Scalar>::iterator last) {
  std::sort(first, last);
  const std::ptrdiff_t n = last - first;
  const std::ptrdiff_t mid = n / 2;
  return n % 2 == 1 ? first[mid] : 0.5 * (first[mid - 1] + first[mid]);
}
}  // namespace

void HoverCalibrator::add(Scalar elapsed_s, Scalar f_th_N, Scalar compensated_loss_N) noexcept {
  if (!(elapsed_s >= 0.5 * seconds_) || samples_.size() == samples_.capacity()) return;
  const Scalar h = effective_hover_thrust(configured_, f_th_N, compensated_loss_N);
  if (std::isfinite(h)) samples_.push_back(h);
}

HoverCalibrationResult HoverCalibrator::finish() noexcept {
  HoverCalibrationResult r;
  r.seconds = seconds_;
  r.configured = configured_;
  r.samples = samples_.size();
  if (samples_.empty()) {
    r.refusal = HoverRefusal::kNoEstimate;
    return r;
  }
  const std::size_t n = samples_.size();
  scratch_.assign(samples_.begin(), samples_.end());  // within the reserved room
  const auto mid = scratch_.begin() + static_cast<std::ptrdiff_t>(n / 2);
  const Scalar first_half = n >= 2 ? median_of(scratch_.begin(), mid) : samples_[0];
  const Scalar second_half = median_of(mid, scratch_.end());
  r.hover_thrust = median_of(samples_.begin(), samples_.end());
  r.deviation = (r.hover_thrust - configured_) / configured_;
  r.drift = (second_half - first_half) / configured_;
  if (!(r.hover_thrust > 0.0 && r.hover_thrust < 1.0)) {
    r.refusal = HoverRefusal::kOutOfRange;
  } else if (std::abs(r.deviation) > kMaxHoverDeviation) {
    r.refusal = HoverRefusal::kDeviation;
  } else if (!(std::abs(r.drift) <= kMaxHoverDrift)) {
    r.refusal = HoverRefusal::kNotSettled;
  } else {
    r.accepted = true;
  }
  return r;
}

std::string refusal_text(const HoverCalibrationResult& r) {
  char buf[256];
  switch (r.refusal) {
    case HoverRefusal::kNone:
      return "";
    case HoverRefusal::kNoEstimate:
      return "no estimate: the observer gave no usable step in the second half of the hover";
    case HoverRefusal::kOutOfRange:
      std::snprintf(buf, sizeof buf, "estimated hover thrust %.4f is outside (0, 1)",
                    r.hover_thrust);
      return buf;
    case HoverRefusal::kDeviation:
      std::snprintf(buf, sizeof buf,
                    "estimated hover thrust %.4f is %+.1f %% from the configured %.4f (allowed "
                    "within %.0f %%)",
                    r.hover_thrust, 100.0 * r.deviation, r.configured, 100.0 * kMaxHoverDeviation);
      return buf;
    case HoverRefusal::kNotSettled:
      std::snprintf(buf, sizeof buf,
                    "the estimate had not settled: it moved by %+.1f %% of the configured %.4f "
                    "over the hover's second half (allowed within %.0f %%); hover longer",
                    100.0 * r.drift, r.configured, 100.0 * kMaxHoverDrift);
      return buf;
    case HoverRefusal::kCrashed:
      return std::string("the vehicle crashed during the calibration hover (") + r.detail + ")";
    case HoverRefusal::kInterrupted:
      return std::string("the calibration hover was cut short (") + r.detail + ")";
  }
  return "";
}

}  // namespace supertwist::control
