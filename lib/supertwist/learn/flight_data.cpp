#include "supertwist/learn/flight_data.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <span>
#include <sstream>

#include "supertwist/math/rotation.hpp"
#include "supertwist/mavlink/frame_conversion.hpp"
#include "supertwist/ulog/ulog.hpp"

namespace supertwist::learn {
namespace {

// ---- ULog ----

/// The first of `candidates` (each "topic" + its fields) the log subscribes with messages and
/// whose format has every field; nullptr when none does.
struct Candidate {
  const char* topic;
  std::vector<std::string> fields;
  const char* label;  // how sources describes it
};

bool has_fields(const ulog::Summary& s, const Candidate& c) {
  const ulog::TopicStats* t = s.topic(c.topic);
  if (t == nullptr || t->messages == 0) return false;
  const auto f = s.formats.find(std::string_view(c.topic));
  if (f == s.formats.end()) return false;
  return std::all_of(c.fields.begin(), c.fields.end(),
                     [&](const std::string& leaf) { return f->second.find(leaf) != nullptr; });
}

const Candidate* pick(const ulog::Summary& s, std::span<const Candidate> candidates) {
  for (const Candidate& c : candidates) {
    if (has_fields(s, c)) return &c;
  }
  return nullptr;
}

std::string names(std::span<const Candidate> candidates) {
  std::string out;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (i > 0) out += i + 1 == candidates.size() ? " or " : ", ";
    out += candidates[i].label;
  }
  return out;
}

bool has_field(const ulog::Summary& s, const char* topic, const char* field) {
  const auto f = s.formats.find(std::string_view(topic));
  return f != s.formats.end() && f->second.find(field) != nullptr;
}

/// The request of a candidate, with timestamp_sample when the format has it.
ulog::ColumnRequest request_of(const ulog::Summary& s, const Candidate& c, bool* with_sample) {
  ulog::ColumnRequest r{c.topic, 0, c.fields};
  *with_sample = has_field(s, c.topic, "timestamp_sample");
  if (*with_sample) r.fields.emplace_back("timestamp_sample");
  return r;
}

struct Clock {
  std::uint64_t origin_us = 0;
  [[nodiscard]] Scalar seconds(double us) const {
    return (us - static_cast<double>(origin_us)) * 1e-6;
  }
};

/// Arrival and sample times of row i of a topic.
std::pair<Scalar, Scalar> times(const ulog::TopicColumns& t, std::size_t i, bool with_sample,
                                const Clock& clock) {
  const Scalar arrival = clock.seconds(static_cast<double>(t.timestamp[i]));
  if (!with_sample) return {arrival, arrival};
  const double ts = t.columns.back().number(i);
  // A zero timestamp_sample is "not set" in PX4; a sample cannot be newer than its message.
  if (!(ts > 0.0)) return {arrival, arrival};
  return {arrival, std::min(arrival, clock.seconds(ts))};
}

}  // namespace

FlightData load_ulog(const std::string& path, std::string* warning) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  return load_ulog(in, path, warning);
}

FlightData load_ulog(std::istream& in, const std::string& path, std::string* warning) {
  // Three passes over the log: its summary, then the columns (the vehicle type, the signals).
  // Every field it asks for must hold numbers: a log may declare any type under a known name.
  auto columns = [&](const std::vector<ulog::ColumnRequest>& req) {
    in.clear();
    in.seekg(0);
    ulog::Columns c = ulog::read_columns(in, path, req);
    for (const ulog::TopicColumns& t : c.topics) {
      for (const ulog::Column& col : t.columns) {
        if (col.type == ulog::BaseType::Char) {
          throw DataError(path + ": " + t.topic + "." + col.field + " is text (" +
                          std::string(ulog::base_name(col.type)) + "), not a number");
        }
      }
    }
    return c;
  };
  const ulog::Summary s = ulog::summarize(in, path);
  if (warning != nullptr) *warning = s.result.warning;

  // A multicopter? vehicle_status says so in every log that has it (vehicle_type 1: rotary wing;
  // older logs: is_rotary_wing).
  if (const ulog::TopicStats* st = s.topic("vehicle_status"); st != nullptr && st->messages > 0) {
    const char* field = has_field(s, "vehicle_status", "vehicle_type")     ? "vehicle_type"
                        : has_field(s, "vehicle_status", "is_rotary_wing") ? "is_rotary_wing"
                                                                           : nullptr;
    if (field != nullptr) {
      const std::vector<ulog::ColumnRequest> req{{"vehicle_status", 0, {field}}};
      const ulog::Columns c = columns(req);
      const ulog::Column& col = c.topics[0].columns[0];
      const bool rotary = col.size() > 0 && col.number(col.size() - 1) == 1.0;
      if (!rotary) {
        throw DataError(
            path + ": no multicopter flight: vehicle_status." + field + " is " +
            (col.size() > 0 ? std::to_string(static_cast<int>(col.number(0))) : "empty") +
            ", not a rotary-wing vehicle");
      }
    }
  }

  const std::vector<Candidate> position{{"vehicle_local_position",
                                         {"x", "y", "z", "vx", "vy", "vz"},
                                         "vehicle_local_position (x, y, z, vx, vy, vz)"}};
  const std::vector<Candidate> attitude{
      {"vehicle_attitude", {"q[0]", "q[1]", "q[2]", "q[3]"}, "vehicle_attitude (q)"}};
  const std::vector<Candidate> rates{
      {"vehicle_angular_velocity", {"xyz[0]", "xyz[1]", "xyz[2]"}, "vehicle_angular_velocity"},
      {"vehicle_attitude",
       {"rollspeed", "pitchspeed", "yawspeed"},
       "vehicle_attitude (rollspeed, pitchspeed, yawspeed)"}};
  const std::vector<Candidate> thrust{
      {"vehicle_thrust_setpoint", {"xyz[2]"}, "vehicle_thrust_setpoint"},
      {"vehicle_rates_setpoint", {"thrust_body[2]"}, "vehicle_rates_setpoint (thrust_body)"},
      {"vehicle_rates_setpoint", {"thrust"}, "vehicle_rates_setpoint (thrust)"},
      {"actuator_controls_0", {"control[3]"}, "actuator_controls_0 (control[3])"}};
  const std::vector<Candidate> landed{
      {"vehicle_land_detected", {"landed"}, "vehicle_land_detected (landed)"}};

  struct Need {
    const char* what;
    const std::vector<Candidate>* candidates;
    const Candidate* chosen = nullptr;
  };
  std::vector<Need> needs{{"position and velocity", &position},
                          {"attitude", &attitude},
                          {"body rates", &rates},
                          {"thrust", &thrust},
                          {"landing state", &landed}};
  for (Need& n : needs) {
    n.chosen = pick(s, *n.candidates);
    if (n.chosen == nullptr) {
      throw DataError(path + ": no " + n.what + ": the log has no messages of " +
                      names(*n.candidates));
    }
  }
  const bool with_hte = s.topic("hover_thrust_estimate") != nullptr &&
                        s.topic("hover_thrust_estimate")->messages > 0 &&
                        has_field(s, "hover_thrust_estimate", "hover_thrust") &&
                        has_field(s, "hover_thrust_estimate", "valid");

  std::vector<ulog::ColumnRequest> req;
  std::vector<bool> with_sample;
  for (const Need& n : needs) {
    bool ws = false;
    req.push_back(request_of(s, *n.chosen, &ws));
    with_sample.push_back(ws);
  }
  if (with_hte) {
    bool ws = false;
    req.push_back(request_of(s, {"hover_thrust_estimate", {"hover_thrust", "valid"}, ""}, &ws));
    with_sample.push_back(ws);
  }
  const ulog::Columns cols = columns(req);
  const Clock clock{s.header.timestamp};

  FlightData d;
  d.source = path;
  d.format = "ulog";
  for (const Need& n : needs) d.sources.push_back(std::string(n.what) + ": " + n.chosen->label);

  auto end_of = [&](const ulog::TopicColumns& t) {
    if (!t.timestamp.empty()) {
      d.end_s = std::max(d.end_s, clock.seconds(static_cast<double>(t.timestamp.back())));
    }
  };

  {  // position and velocity, NED -> ENU
    const ulog::TopicColumns& t = cols.topics[0];
    for (std::size_t i = 0; i < t.timestamp.size(); ++i) {
      const auto [arr, smp] = times(t, i, with_sample[0], clock);
      const Vec3 x{t.columns[0].number(i), t.columns[1].number(i), t.columns[2].number(i)};
      const Vec3 v{t.columns[3].number(i), t.columns[4].number(i), t.columns[5].number(i)};
      d.position_W.push(arr, smp, mavlink::enu_from_ned(x));
      d.velocity_W.push(arr, smp, mavlink::enu_from_ned(v));
    }
    end_of(t);
  }
  {  // attitude: q_NED_FRD -> q_ENU_FLU -> Phi
    const ulog::TopicColumns& t = cols.topics[1];
    for (std::size_t i = 0; i < t.timestamp.size(); ++i) {
      const auto [arr, smp] = times(t, i, with_sample[1], clock);
      const Quat q_ned(t.columns[0].number(i), t.columns[1].number(i), t.columns[2].number(i),
                       t.columns[3].number(i));
      if (!(q_ned.norm() > 0.5)) continue;  // not yet initialised (all zero)
      d.euler.push(
          arr, smp,
          math::euler_from_quaternion(mavlink::q_enu_flu_from_ned_frd(q_ned.normalized())));
    }
    end_of(t);
  }
  {  // body rates, FRD -> FLU
    const ulog::TopicColumns& t = cols.topics[2];
    for (std::size_t i = 0; i < t.timestamp.size(); ++i) {
      const auto [arr, smp] = times(t, i, with_sample[2], clock);
      const Vec3 w{t.columns[0].number(i), t.columns[1].number(i), t.columns[2].number(i)};
      d.omega_B.push(arr, smp, mavlink::flu_from_frd(w));
    }
  }
  {  // thrust: body z of FRD is down, so up thrust is -z; the old scalar fields are up already
    const ulog::TopicColumns& t = cols.topics[3];
    const std::string& field = needs[3].chosen->fields[0];
    const Scalar sign = field.ends_with("[2]") ? -1.0 : 1.0;
    for (std::size_t i = 0; i < t.timestamp.size(); ++i) {
      const auto [arr, smp] = times(t, i, with_sample[3], clock);
      d.thrust.push(arr, smp, sign * t.columns[0].number(i));
    }
  }
  {  // airborne intervals from the landed flag
    const ulog::TopicColumns& t = cols.topics[4];
    bool air = false;
    bool from_ground = true;
    Scalar start = 0.0;
    for (std::size_t i = 0; i < t.timestamp.size(); ++i) {
      const Scalar at = clock.seconds(static_cast<double>(t.timestamp[i]));
      const bool landed_now = t.columns[0].number(i) != 0.0;
      if (!air && !landed_now) {
        air = true;
        from_ground = i > 0;  // the first message airborne: logging started in the air
        start = at;
      } else if (air && landed_now) {
        air = false;
        d.airborne.push_back({start, at, from_ground});
      }
    }
    if (air) d.airborne.push_back({start, d.end_s, from_ground});
  }
  if (with_hte) {
    const ulog::TopicColumns& t = cols.topics[5];
    for (std::size_t i = 0; i < t.timestamp.size(); ++i) {
      if (t.columns[1].number(i) == 0.0) continue;  // not valid
      const auto [arr, smp] = times(t, i, with_sample[5], clock);
      d.px4_hover.push(arr, smp, t.columns[0].number(i));
    }
    d.sources.emplace_back("PX4's hover thrust estimate: hover_thrust_estimate (valid)");
  }
  if (const ulog::Parameter* p = s.parameter("MPC_THR_HOVER"); p != nullptr) {
    d.configured_hover = p->value.number();
    d.configured_hover_from = "MPC_THR_HOVER";
  }
  if (d.airborne.empty()) {
    throw DataError(path +
                    ": no multicopter flight: vehicle_land_detected never reports the vehicle "
                    "airborne (landed throughout)");
  }
  return d;
}

// ---- log.csv ----

/// The bridge's phase number of "flying the mission" (bridge::BridgePhase::kMission).
constexpr double kFlyMissionPhase = 4.0;

FlightData load_log_csv(const std::string& path, const LogCsvThrust& th) {
  std::ifstream in(path);
  if (!in) throw DataError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw DataError(path + ": empty (no header line)");
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string name;
    while (std::getline(ss, name, ',')) header.push_back(name);
  }
  const std::vector<std::string> wanted{"t",   "x",     "y",   "z", "vx", "vy", "vz",
                                        "phi", "theta", "psi", "p", "q",  "r",  "f_th"};
  std::vector<std::size_t> col;
  for (const std::string& w : wanted) {
    const auto it = std::find(header.begin(), header.end(), w);
    if (it == header.end()) {
      throw DataError(path + ": no column " + w + " (not a log.csv of supertwist run or fly)");
    }
    col.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  FlightData d;
  d.source = path;
  d.format = "log.csv";
  d.sources = {"position and velocity: x, y, z, vx, vy, vz", "attitude: phi, theta, psi",
               "body rates: p, q, r", "thrust: f_th (before any injected fault), normalised"};
  // fly's extra columns (docs/design.md): the state's age and the bridge's phase.
  const auto optional_col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t age_col = optional_col("state_age");
  const std::size_t phase_col = optional_col("phase");
  const std::size_t fault_col = optional_col("fault_active");
  bool in_fault = false;
  bool in_air = false;
  std::vector<double> v(header.size());
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::size_t field = 0;
    const char* p = line.data();
    const char* end = p + line.size();
    while (field < header.size()) {
      const char* comma = std::find(p, end, ',');
      auto [ptr, ec] = std::from_chars(p, comma, v[field]);
      if (ec != std::errc() || ptr != comma) {
        // fly's extra columns may hold text; only the wanted ones must be numbers
        if (std::find(col.begin(), col.end(), field) != col.end()) {
          throw DataError(path + ":" + std::to_string(line_no) + ": column " + header[field] +
                          ": not a number");
        }
        v[field] = std::nan("");
      }
      ++field;
      if (comma == end) break;
      p = comma + 1;
    }
    if (field < header.size()) {
      throw DataError(path + ":" + std::to_string(line_no) + ": " + std::to_string(field) +
                      " values, the header has " + std::to_string(header.size()) +
                      " (a cut or malformed line)");
    }
    const Scalar t = v[col[0]];
    // fly's log: the state's age at the step gives when it was measured.
    const Scalar age = age_col < header.size() && v[age_col] >= 0.0 ? v[age_col] : 0.0;
    const Scalar ts = t - age;
    d.position_W.push(t, ts, {v[col[1]], v[col[2]], v[col[3]]});
    d.velocity_W.push(t, ts, {v[col[4]], v[col[5]], v[col[6]]});
    d.euler.push(t, ts, {v[col[7]], v[col[8]], v[col[9]]});
    d.omega_B.push(t, t, {v[col[10]], v[col[11]], v[col[12]]});
    const Scalar u =
        std::clamp(v[col[13]] * th.hover_thrust / th.weight_N, th.min_thrust, th.max_thrust);
    d.thrust.push(t, t, u);
    // fly's log: airborne under our control while the phase is the mission.
    const bool air = phase_col >= header.size() || v[phase_col] == kFlyMissionPhase;
    if (air && !in_air) d.airborne.push_back({t, t, false});
    if (air) d.airborne.back().end_s = t;
    in_air = air;
    const bool fault = fault_col < header.size() && v[fault_col] != 0.0;
    if (fault && !in_fault) d.injected_fault.push_back({t, t, false});
    if (fault) d.injected_fault.back().end_s = t;
    in_fault = fault;
  }
  if (d.velocity_W.empty()) throw DataError(path + ": no rows after the header");
  if (d.airborne.empty()) {
    throw DataError(path + ": no flight: no row in the mission phase (column phase)");
  }
  d.end_s = d.velocity_W.arrival_s.back();
  d.configured_hover = th.hover_thrust;
  d.configured_hover_from = "thrust.hover";
  return d;
}

}  // namespace supertwist::learn
