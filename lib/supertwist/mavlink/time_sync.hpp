// MAVLink time synchronisation (TIMESYNC, id 111), the exchange PX4 runs with a companion
// computer, on either end of the link. No I/O and no clock of its own: the owner hands it the
// TIMESYNC messages it received with their arrival times, and sends what it returns.
//
// The exchange (MAVLink's TIMESYNC protocol, both directions):
//   request  tc1 = 0, ts1 = the sender's time now [ns];
//   answer   tc1 = the answerer's time when it answers [ns], ts1 = the request's ts1, echoed.
// An answer to one of our requests, arriving at our time t_rx, gives one sample:
//   round trip  rtt    = t_rx - ts1;
//   offset      offset = (ts1 + t_rx) / 2 - tc1   (our time minus the peer's time),
// which assumes the link takes as long each way. On a link with delays d_out (peer -> us) and
// d_in (us -> peer) the offset is off by (d_out - d_in) / 2, so a peer time mapped to ours (and
// so the age of a sample it stamped) is off by as much; the sum age + rtt / 2 does not depend on
// the asymmetry (only on how long the peer takes to answer, which shifts both), and that is what
// the bridge's state prediction uses (bridge/offboard_bridge.hpp).
//
// The filter follows PX4's (its Timesync class): the first sample sets the offset; later ones go
// through an alpha-beta filter of the offset and its drift, whose offset gain falls from
// alpha_initial to alpha_final over convergence_samples samples; a sample
// deviating from the filter's prediction by more than max_deviation_s is skipped, and
// max_consecutive_outliers of them in a row reset the filter (the peer's clock jumped, e.g. a
// reboot). Where we differ from PX4, for a link PX4's numbers do not fit:
//   - PX4 drops every sample with a round trip over 10 ms (a wired link); here the bound is
//     max_rtt_s (1 s), so a 100 ms radio or WiFi link still synchronises;
//   - a sample whose round trip is longer than the shortest seen so far by more than
//     rtt_excess_s is skipped: the extra time was spent queueing, most likely on one leg only,
//     which would bias the offset (20 such answers in a row: the link got slower for good, and
//     the shortest round trip starts again from the latest);
//   - the offset is usable (synced()) after usable_after_samples samples, not only after PX4's
//     full convergence window;
//   - the drift gain is the critically damped one for the offset gain,
//     beta = 2 (2 - alpha) - 4 sqrt(1 - alpha), where PX4 takes beta = alpha: with that, a few
//     milliseconds of jitter move PX4's drift estimate by hundreds of ppm from one sample to the
//     next;
//   - only answers to our own recent requests are taken (ts1 must be one we sent), so a third
//     party's answers or a replayed one cannot move the offset.
// A message addressed to another system (target_system neither 0 nor ours) is ignored.
// Allocation-free.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "supertwist/math/types.hpp"
#include "supertwist/mavlink/messages.hpp"

namespace supertwist::mavlink {

struct TimeSyncParams {
  Scalar request_period_s = 0.1;     ///< Our requests, 10 Hz (as PX4 streams TIMESYNC) [s], > 0.
  Scalar max_rtt_s = 1.0;            ///< Samples with a longer round trip are not used [s], > 0.
  Scalar rtt_excess_s = 0.02;        ///< ... nor those this much over the shortest [s], > 0.
  Scalar max_deviation_s = 0.1;      ///< A larger deviation from the filter is an outlier [s].
  int max_consecutive_outliers = 5;  ///< This many in a row reset the filter, >= 1.
  int usable_after_samples = 5;      ///< synced() after this many samples, >= 1.
  int convergence_samples = 500;     ///< Gains reach their final values after this many, >= 1.
  Scalar alpha_initial = 0.05, alpha_final = 0.01;  ///< Offset gains, in (0, 1].
  Scalar rtt_filter = 0.1;  ///< Weight of a new sample in the round-trip average, in (0, 1].
  void validate() const;    ///< Throws std::invalid_argument naming the bad field.
};

struct TimeSyncStats {
  std::uint64_t requests_sent = 0;
  std::uint64_t answers = 0;            ///< Answers to our requests received.
  std::uint64_t samples = 0;            ///< ... used by the filter.
  std::uint64_t rejected_rtt = 0;       ///< ... skipped for their round trip.
  std::uint64_t outliers = 0;           ///< ... skipped as outliers.
  std::uint64_t resets = 0;             ///< Filter resets after consecutive outliers.
  std::uint64_t unmatched = 0;          ///< Answers to no request of ours (ignored).
  std::uint64_t requests_answered = 0;  ///< The peer's requests we answered.
  std::uint64_t foreign = 0;            ///< Addressed to another system (ignored).
  /// f(name, value) for each counter, in this order (the names of summary.json and `sitl`'s
  /// "link" event).
  template <class F>
  void for_each(F&& f) const {
    f("requests_sent", requests_sent);
    f("answers", answers);
    f("samples", samples);
    f("rejected_rtt", rejected_rtt);
    f("outliers", outliers);
    f("resets", resets);
    f("unmatched", unmatched);
    f("requests_answered", requests_answered);
    f("foreign", foreign);
  }
};

class TimeSync {
 public:
  /// `own_sysid`: messages addressed to another system are ignored. Throws on bad parameters.
  explicit TimeSync(const TimeSyncParams& p = {}, std::uint8_t own_sysid = 0);

  /// True when a request is due at our time `now_ns`.
  [[nodiscard]] bool request_due(std::int64_t now_ns) const noexcept;
  /// A request stamped now_ns (remembered, so that its answer can be matched), addressed to
  /// target_system/target_component.
  Timesync make_request(std::int64_t now_ns, std::uint8_t target_system,
                        std::uint8_t target_component) noexcept;
  /// A received TIMESYNC from sysid/compid, arrived at our time rx_ns, handled at now_ns: a
  /// request gives the answer to send (tc1 = now_ns); an answer to one of ours updates the
  /// estimate and gives nothing.
  std::optional<Timesync> handle(const Timesync& m, std::uint8_t sysid, std::uint8_t compid,
                                 std::int64_t rx_ns, std::int64_t now_ns) noexcept;

  /// The offset is usable (usable_after_samples samples since the last reset).
  [[nodiscard]] bool synced() const noexcept { return filtered_ >= p_.usable_after_samples; }
  /// Our time minus the peer's [ns] (0 before the first sample).
  [[nodiscard]] std::int64_t offset_ns() const noexcept;
  /// The peer's time -> ours [ns] (the offset at that time, with the drift since the last sample).
  [[nodiscard]] std::int64_t local_from_remote_ns(std::int64_t remote_ns) const noexcept;
  /// The round trip: filtered, shortest, latest [s] (NaN before the first answer).
  [[nodiscard]] Scalar rtt_s() const noexcept { return rtt_s_; }
  [[nodiscard]] Scalar min_rtt_s() const noexcept { return min_rtt_s_; }
  [[nodiscard]] Scalar last_rtt_s() const noexcept { return last_rtt_s_; }
  /// Drift of the peer's clock against ours [parts per million]: positive when ours runs faster.
  [[nodiscard]] Scalar drift_ppm() const noexcept { return drift_ * 1e6; }
  /// Our time of the latest sample used [ns] (0 before one).
  [[nodiscard]] std::int64_t last_sample_ns() const noexcept { return last_sample_ns_; }
  [[nodiscard]] const TimeSyncStats& stats() const noexcept { return stats_; }
  [[nodiscard]] const TimeSyncParams& params() const noexcept { return p_; }
  /// Forgets the estimate (not the counters).
  void reset() noexcept;

 private:
  void add_sample(Scalar offset_ns, std::int64_t t_ns) noexcept;

  TimeSyncParams p_;
  std::uint8_t own_sysid_;
  static constexpr std::size_t kPending = 16;  ///< Requests remembered for matching
  std::array<std::int64_t, kPending> pending_{};
  std::size_t next_pending_ = 0;
  std::int64_t last_request_ns_ = 0;
  bool requested_ = false;
  // Filter.
  int filtered_ = 0;
  int consecutive_outliers_ = 0;
  int consecutive_slow_ = 0;  ///< Answers in a row over the shortest round trip + rtt_excess_s
  static constexpr int kSlowRunToRestartMin = 20;
  Scalar offset_ = 0.0;  ///< [ns], as a double: sub-ns arithmetic of the filter
  Scalar drift_ = 0.0;   ///< d offset / dt [ns per ns]
  std::int64_t last_sample_ns_ = 0;
  Scalar rtt_s_, min_rtt_s_, last_rtt_s_;
  TimeSyncStats stats_{};
};

}  // namespace supertwist::mavlink
