// Python bindings of the control library: the observer, the position controller and the full
// fault-tolerant step, each constructed from keyword parameters (the paper's defaults) and stepped
// with update(...). Vectors cross as numpy arrays (any sequence of 3 floats is accepted).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>
#include <string>

#include "bindings.hpp"
#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/control/position_controller.hpp"
#include "supertwist/control/thrust_loss_observer.hpp"
#include "supertwist/experiment/scenario.hpp"

namespace py = pybind11;
using namespace pybind11::literals;

namespace supertwist::python {

namespace {

using control::FaultTolerantController;
using control::FaultTolerantControllerParams;
using control::ObserverParams;
using control::PositionController;
using control::PositionControllerParams;
using control::ThrustLossObserver;
using control::VehicleModel;

constexpr Scalar kDeg = kPi / 180.0;
constexpr Scalar kPaperDt = 1.0 / 200.0;  // the paper's controller rate

VehicleModel make_model(Scalar mass, Scalar gravity, Scalar c_lift, Scalar c_drag) {
  VehicleModel m;
  m.mass_kg = mass;
  m.gravity = gravity;
  m.aero.c_lift = c_lift;
  m.aero.c_drag = c_drag;
  return m;
}

PositionControllerParams make_controller_params(const Vec3& lambda, Scalar lambda_omega,
                                                const std::optional<Vec3>& k1,
                                                const std::optional<Vec3>& k2,
                                                const std::optional<Vec3>& d1, Scalar max_tilt_deg,
                                                Scalar min_vertical_accel, Scalar thrust_min,
                                                Scalar thrust_max, Scalar w_limit,
                                                Scalar max_body_rate_deg) {
  PositionControllerParams p;
  p.lambda = lambda;
  p.lambda_omega = lambda_omega;
  if (d1) {
    if (k1 || k2) throw py::value_error("give either d1 or k1/k2, not both");
    p.set_gains_from_d1(*d1);
  }
  if (k1) p.k1 = *k1;
  if (k2) p.k2 = *k2;
  p.max_tilt_rad = max_tilt_deg * kDeg;
  p.min_vertical_accel = min_vertical_accel;
  p.thrust_min_N = thrust_min;
  p.thrust_max_N = thrust_max;
  p.w_limit = w_limit;
  p.max_body_rate = max_body_rate_deg * kDeg;
  return p;
}

control::TrajectoryPoint make_reference(const Vec3& x_d, const Vec3& v_d, const Vec3& a_d,
                                        Scalar yaw_d) {
  control::TrajectoryPoint ref;
  ref.position = x_d;
  ref.velocity = v_d;
  ref.acceleration = a_d;
  ref.yaw = yaw_d;
  return ref;
}

const VehicleModel kModel{};
const ObserverParams kObs{};
const PositionControllerParams kCtl{};
const control::ThrustNormalizerParams kNorm{};

// Shared parameter docs (units in brackets), reused in the docstrings below.
constexpr const char* kModelDoc =
    "    mass: vehicle mass M [kg], > 0 (default 0.80, the assumed QAV250-class vehicle).\n"
    "    gravity: g [m/s^2], > 0 (default 9.81).\n"
    "    c_lift: lift coefficient C_L [N s^2/m^2], >= 0 (paper: 1.2).\n"
    "    c_drag: drag coefficient C_D [N s^2/m^2], >= 0 (paper: 0.04).\n";
constexpr const char* kControllerDoc =
    "    lambda_: lambda_x,y,z of the sliding surfaces (10) [1/s], > 0 (paper: [4, 4, 4]).\n"
    "    lambda_omega: lambda_omega of the rate law (14) [1/s], > 0 (paper: 1.0).\n"
    "    k1: super-twisting gain k1 of (11) per axis [m^(1/2)/s^(3/2)] (default: Remark 1 with\n"
    "        d1 = [0.1, 0.1, 0.05]).\n"
    "    k2: super-twisting gain k2 of (11) per axis [m/s^3] (default: as k1).\n"
    "    d1: disturbance-rate bound per axis [m/s^3]; sets k1 = 1.5 sqrt(d1), k2 = 1.1 d1 (Remark "
    "1).\n"
    "        Give either d1 or k1/k2.\n"
    "    max_tilt_deg: tilt limit [deg], in (0, 90) (default 45).\n"
    "    min_vertical_accel: lower bound of u_z [m/s^2], in (0, g) (default 1.0).\n"
    "    thrust_min, thrust_max: limits of f_th [N] (default 0.5, 25.0).\n"
    "    w_limit: bound of the super-twisting integrators |w_i| [m/s^2] (default 5.0).\n"
    "    max_body_rate_deg: body-rate command limit per axis [deg/s] (default 220).\n";

/// design ("paper" or "adaptive") and the adaptive table's keys (as in a scenario's observer
/// section) into p; a wrong name or key raises ValueError.
void set_design(ObserverParams& p, const std::string& design, const py::dict& adaptive) {
  if (design == "paper") {
    p.design = control::ObserverDesign::kPaper;
  } else if (design == "adaptive") {
    p.design = control::ObserverDesign::kAdaptive;
  } else {
    throw py::value_error("design: '" + design + "' is not one of: paper, adaptive");
  }
  if (!adaptive.empty() && p.design != control::ObserverDesign::kAdaptive)
    throw py::value_error("adaptive: belongs to design='adaptive'");
  py::dict left = adaptive.attr("copy")();
  control::AdaptiveObserverParams::visit_fields(p.adaptive, [&](const fields::Field& f, auto& v) {
    if (!left.contains(f.key)) return;
    v = left[f.key].template cast<std::decay_t<decltype(v)>>();
    left.attr("pop")(f.key);
  });
  if (!left.empty()) {
    throw py::value_error(
        "adaptive: unknown key '" +
        py::str(left.attr("keys")().attr("__iter__")().attr("__next__")()).cast<std::string>() +
        "'");
  }
}

}  // namespace

void bind_control(py::module_& m) {
  // ---- ThrustLossObserver ---------------------------------------------------------------------
  py::class_<ThrustLossObserver>(
      m, "ThrustLossObserver",
      "Super-twisting thrust-loss observer (STO) of the paper, eq. (7)-(8).\n\n"
      "Estimates the thrust loss f_loss [N] along body z from the measured velocity, attitude and\n"
      "body rates and the thrust the controller commanded over the step that just ended.\n"
      "design='paper' (default): explicit Euler at the controller rate with fixed gains, as in "
      "the\n"
      "paper. design='adaptive': adaptive gains, implicit Euler, the motor lag and the sample's\n"
      "age in the prediction (thrust_loss_observer.hpp documents both and the order of updates).\n"
      "Invalid parameters raise ValueError naming the field.")
      .def(
          py::init([](Scalar mass, Scalar gravity, Scalar c_lift, Scalar c_drag, Scalar alpha,
                      Scalar beta, Scalar v1_limit_ratio, Scalar initial_loss,
                      const std::string& design, const py::dict& adaptive) {
            ObserverParams p;
            p.alpha = alpha;
            p.beta = beta;
            p.v1_limit_ratio = v1_limit_ratio;
            p.initial_loss_N = initial_loss;
            set_design(p, design, adaptive);
            return ThrustLossObserver(make_model(mass, gravity, c_lift, c_drag), p);
          }),
          py::kw_only(), "mass"_a = kModel.mass_kg, "gravity"_a = kModel.gravity,
          "c_lift"_a = kModel.aero.c_lift, "c_drag"_a = kModel.aero.c_drag, "alpha"_a = kObs.alpha,
          "beta"_a = kObs.beta, "v1_limit_ratio"_a = kObs.v1_limit_ratio,
          "initial_loss"_a = kObs.initial_loss_N, "design"_a = "paper", "adaptive"_a = py::dict(),
          (std::string("Creates an observer; every parameter has the paper's default.\n\nArgs:\n") +
           kModelDoc +
           "    alpha: STO gain alpha of (8a) [N^(1/2) s^(-1/2)], > 0 (paper: 1.30).\n"
           "    beta: STO gain beta of (8b) [N/s], > 0 (paper: 0.825).\n"
           "    v1_limit_ratio: guard |v1| <= v1_limit_ratio * M g [-], > 0 (default 1.0).\n"
           "    initial_loss: v1 at the first step [N] (default 0).\n"
           "    design: 'paper' (default) or 'adaptive'.\n"
           "    adaptive: design='adaptive' only: its parameters by their scenario keys, e.g.\n"
           "        {'gain_max': 50.0, 'implicit': False} (the others keep their defaults).\n")
              .c_str())
      .def(
          "update",
          [](ThrustLossObserver& o, const Vec3& v_W, const Vec3& euler, const Vec3& omega_B,
             Scalar f_th, Scalar dt, Scalar sample_age, bool fresh) {
            control::ObserverInput in;
            in.v_W = v_W;
            in.euler = euler;
            in.omega_B = omega_B;
            in.f_th_N = f_th;
            in.sample_age_s = sample_age;
            in.fresh = fresh;
            return o.update(in, dt);
          },
          "v_W"_a, "euler"_a, "omega_B"_a, "f_th"_a, "dt"_a = kPaperDt, "sample_age"_a = 0.0,
          "fresh"_a = true,
          "One step of (7)-(8) in the design's order.\n\n"
          "Args:\n"
          "    v_W: measured inertial velocity [m/s] (z up), 3 floats.\n"
          "    euler: measured attitude [phi, theta, psi] [rad] (ZYX, eq. (2a)).\n"
          "    omega_B: measured body rates [p, q, r] [rad/s].\n"
          "    f_th: thrust commanded over the step that just ended [N] (before any fault).\n"
          "    dt: step [s], > 0 (default 0.005, the paper's 200 Hz).\n"
          "    sample_age: how old v_W and euler are [s], >= 0 (design 'adaptive' uses it).\n"
          "    fresh: False when v_W, euler are a sample already given (design 'adaptive' does "
          "not\n"
          "        correct with it twice).\n\n"
          "Returns:\n"
          "    True on success; False (state and outputs unchanged) on a non-finite input or bad "
          "dt.")
      .def("reset", &ThrustLossObserver::reset,
           "Forgets the state; the next update() re-initialises from its measurement.")
      .def_property_readonly(
          "f_loss_hat", [](const ThrustLossObserver& o) { return o.output().f_loss_hat_N; },
          "Estimated thrust loss f̂_loss of (8a) [N].")
      .def_property_readonly(
          "e_v", [](const ThrustLossObserver& o) { return o.output().e_v_Ns; },
          "Innovation e_v = M (v̂ - v_z^B) [N s].")
      .def_property_readonly(
          "v1", [](const ThrustLossObserver& o) { return o.output().v1_N; },
          "Integral part v1 of (8) [N] (design 'paper': = f̂_loss - alpha sig(e_v)).")
      .def_property_readonly(
          "compensated", [](const ThrustLossObserver& o) { return o.output().compensated_N; },
          "The loss to compensate in (13a) [N]: v1 (design 'paper'), f̂_loss ('adaptive'). Pass\n"
          "it as PositionController.update(v1=...).")
      .def_property_readonly(
          "v_hat_z", [](const ThrustLossObserver& o) { return o.output().v_hat_z; },
          "Predicted body-z velocity v̂ [m/s].")
      .def_property_readonly(
          "initialized", &ThrustLossObserver::initialized,
          "Whether the observer has taken its first measurement since construction/reset.")
      .def_property_readonly(
          "alpha", [](const ThrustLossObserver& o) { return o.params().alpha; },
          "Gain alpha [N^(1/2) s^(-1/2)].")
      .def_property_readonly(
          "beta", [](const ThrustLossObserver& o) { return o.params().beta; }, "Gain beta [N/s].")
      .def_property_readonly(
          "mass", [](const ThrustLossObserver& o) { return o.model().mass_kg; },
          "Model mass M [kg].")
      .def_property_readonly(
          "design",
          [](const ThrustLossObserver& o) {
            return std::string(control::observer_design_name(o.params().design));
          },
          "'paper' or 'adaptive'.")
      .def_property_readonly(
          "adaptive",
          [](const ThrustLossObserver& o) {
            py::dict d;
            control::AdaptiveObserverParams::visit_fields(
                o.params().adaptive, [&](const fields::Field& f, const auto& v) { d[f.key] = v; });
            return d;
          },
          "The adaptive design's parameters by their scenario keys (used by design 'adaptive').")
      .def_property_readonly(
          "gain_L", [](const ThrustLossObserver& o) { return o.output().gain_L; },
          "design 'adaptive': the gain bound L [N/s] alpha and beta follow (0 otherwise).")
      .def_static(
          "gains_from_fault_rate_bound",
          [](Scalar f1_bar) {
            const ObserverParams p = ObserverParams::from_fault_rate_bound(f1_bar);
            return py::make_tuple(p.alpha, p.beta);
          },
          "f1_bar"_a,
          "Remark 1: (alpha, beta) = (1.5 sqrt(f̄1), 1.1 f̄1) for a fault-rate bound f̄1 [N/s].")
      .def("__repr__", [](const ThrustLossObserver& o) {
        return "ThrustLossObserver(design='" +
               std::string(control::observer_design_name(o.params().design)) +
               "', alpha=" + py::repr(py::float_(o.params().alpha)).cast<std::string>() +
               ", beta=" + py::repr(py::float_(o.params().beta)).cast<std::string>() +
               ", f_loss_hat=" + py::repr(py::float_(o.output().f_loss_hat_N)).cast<std::string>() +
               ")";
      });

  // ---- PositionController ---------------------------------------------------------------------
  py::class_<PositionController>(
      m, "PositionController",
      "Super-twisting position controller (STC) of the paper, eq. (10)-(14).\n\n"
      "From the measured position, velocity and attitude, the reference and the observer's "
      "output,\n"
      "computes the thrust f_th (13a), the desired attitude (13c,d) and body rates (14). Guards\n"
      "(tilt and thrust limits, anti-windup) as documented in position_controller.hpp.")
      .def(py::init([](Scalar mass, Scalar gravity, Scalar c_lift, Scalar c_drag,
                       const Vec3& lambda, Scalar lambda_omega, std::optional<Vec3> k1,
                       std::optional<Vec3> k2, std::optional<Vec3> d1, Scalar max_tilt_deg,
                       Scalar min_vertical_accel, Scalar thrust_min, Scalar thrust_max,
                       Scalar w_limit, Scalar max_body_rate_deg) {
             return PositionController(
                 make_model(mass, gravity, c_lift, c_drag),
                 make_controller_params(lambda, lambda_omega, k1, k2, d1, max_tilt_deg,
                                        min_vertical_accel, thrust_min, thrust_max, w_limit,
                                        max_body_rate_deg));
           }),
           py::kw_only(), "mass"_a = kModel.mass_kg, "gravity"_a = kModel.gravity,
           "c_lift"_a = kModel.aero.c_lift, "c_drag"_a = kModel.aero.c_drag,
           "lambda_"_a = kCtl.lambda, "lambda_omega"_a = kCtl.lambda_omega, "k1"_a = py::none(),
           "k2"_a = py::none(), "d1"_a = py::none(), "max_tilt_deg"_a = kCtl.max_tilt_rad / kDeg,
           "min_vertical_accel"_a = kCtl.min_vertical_accel, "thrust_min"_a = kCtl.thrust_min_N,
           "thrust_max"_a = kCtl.thrust_max_N, "w_limit"_a = kCtl.w_limit,
           "max_body_rate_deg"_a = kCtl.max_body_rate / kDeg,
           (std::string(
                "Creates a controller; every parameter has the paper's default.\n\nArgs:\n") +
            kModelDoc + kControllerDoc)
               .c_str())
      .def(
          "update",
          [](PositionController& c, const Vec3& x_W, const Vec3& v_W, const Vec3& euler,
             const Vec3& x_d, const Vec3& v_d, const Vec3& a_d, Scalar yaw_d, Scalar v1,
             bool compensation, Scalar dt) {
            control::ControllerInput in;
            in.x_W = x_W;
            in.v_W = v_W;
            in.euler = euler;
            in.reference = make_reference(x_d, v_d, a_d, yaw_d);
            in.v1_N = v1;
            in.compensation = compensation;
            return c.update(in, dt);
          },
          "x_W"_a, "v_W"_a, "euler"_a, "x_d"_a, "v_d"_a = Vec3::Zero().eval(),
          "a_d"_a = Vec3::Zero().eval(), "yaw_d"_a = 0.0, "v1"_a = 0.0, "compensation"_a = true,
          "dt"_a = kPaperDt,
          "One step of (10)-(14).\n\n"
          "Args:\n"
          "    x_W: measured position [m] (inertial, z up), 3 floats.\n"
          "    v_W: measured velocity [m/s].\n"
          "    euler: measured attitude [phi, theta, psi] [rad].\n"
          "    x_d, v_d, a_d: reference position [m], velocity [m/s], acceleration [m/s^2].\n"
          "    yaw_d: reference yaw psi_d [rad].\n"
          "    v1: the compensation of (13a) [N]: ThrustLossObserver.compensated, i.e. the\n"
          "        observer's integral part v1 of (8), f̂_loss - alpha sig(e_v) (design 'paper'),\n"
          "        or its estimate (design 'adaptive').\n"
          "    compensation: add v1 to the thrust (13a).\n"
          "    dt: step [s], > 0 (default 0.005).\n\n"
          "Returns:\n"
          "    True on success; False (the last command kept) on a non-finite input or bad dt.")
      .def("reset", &PositionController::reset,
           "Zeroes the integrators w and restores the hover command.")
      .def(
          "set_integrators_frozen", &PositionController::set_integrators_frozen, "frozen"_a,
          "Stops (True) or restarts (False) the super-twisting integrators; commands still update.")
      .def_property_readonly(
          "f_th", [](const PositionController& c) { return c.output().f_th_N; },
          "Commanded thrust f_th of (13a), after limits [N].")
      .def_property_readonly(
          "f_nom", [](const PositionController& c) { return c.output().f_nom; },
          "f_nom = |u| of (13b) [m/s^2].")
      .def_property_readonly(
          "u_W", [](const PositionController& c) { return c.output().u_W; },
          "u of (11a) after the u_z and tilt guards [m/s^2].")
      .def_property_readonly(
          "euler_d", [](const PositionController& c) { return c.output().euler_d; },
          "Desired attitude [phi_d, theta_d, psi_d] of (13c,d) [rad].")
      .def_property_readonly(
          "omega_d_B", [](const PositionController& c) { return c.output().omega_d_B; },
          "Desired body rates of (14), after the rate limit [rad/s].")
      .def_property_readonly(
          "sigma", [](const PositionController& c) { return c.output().sigma; },
          "Sliding variables sigma of (10) [m/s].")
      .def_property_readonly(
          "w", [](const PositionController& c) { return c.output().w; },
          "Super-twisting integrators w used in this step [m/s^2].")
      .def_property_readonly(
          "integrators", [](const PositionController& c) { return c.integrators(); },
          "Super-twisting integrators w for the next step [m/s^2].")
      .def_property_readonly(
          "thrust_limited", [](const PositionController& c) { return c.output().thrust_limited; },
          "f_th hit thrust_min or thrust_max in this step.")
      .def_property_readonly(
          "tilt_limited", [](const PositionController& c) { return c.output().tilt_limited; },
          "|u_xy| was scaled down to the tilt limit in this step.")
      .def_property_readonly(
          "vertical_limited",
          [](const PositionController& c) { return c.output().vertical_limited; },
          "u_z was raised to min_vertical_accel in this step.");

  // ---- FaultTolerantController ----------------------------------------------------------------
  py::class_<FaultTolerantController>(
      m, "FaultTolerantController",
      "One full 200 Hz step of the paper's method: the STO (7)-(8), then the STC (10)-(14) with\n"
      "compensation, then thrust normalisation for the autopilot (the hover scaling factor).\n"
      "This is what the simulator and the PX4 bridge call. The observer sees the thrust this\n"
      "controller computed at the previous step, never a fault-reduced one.")
      .def(py::init([](Scalar mass, Scalar gravity, Scalar c_lift, Scalar c_drag, Scalar alpha,
                       Scalar beta, Scalar v1_limit_ratio, Scalar initial_loss, const Vec3& lambda,
                       Scalar lambda_omega, std::optional<Vec3> k1, std::optional<Vec3> k2,
                       std::optional<Vec3> d1, Scalar max_tilt_deg, Scalar min_vertical_accel,
                       Scalar thrust_min, Scalar thrust_max, Scalar w_limit,
                       Scalar max_body_rate_deg, Scalar hover_thrust, Scalar min_thrust,
                       Scalar max_thrust) {
             FaultTolerantControllerParams p;
             p.model = make_model(mass, gravity, c_lift, c_drag);
             p.observer.alpha = alpha;
             p.observer.beta = beta;
             p.observer.v1_limit_ratio = v1_limit_ratio;
             p.observer.initial_loss_N = initial_loss;
             p.controller = make_controller_params(lambda, lambda_omega, k1, k2, d1, max_tilt_deg,
                                                   min_vertical_accel, thrust_min, thrust_max,
                                                   w_limit, max_body_rate_deg);
             p.normalizer.hover_thrust = hover_thrust;
             p.normalizer.min_thrust = min_thrust;
             p.normalizer.max_thrust = max_thrust;
             return FaultTolerantController(p);
           }),
           py::kw_only(), "mass"_a = kModel.mass_kg, "gravity"_a = kModel.gravity,
           "c_lift"_a = kModel.aero.c_lift, "c_drag"_a = kModel.aero.c_drag, "alpha"_a = kObs.alpha,
           "beta"_a = kObs.beta, "v1_limit_ratio"_a = kObs.v1_limit_ratio,
           "initial_loss"_a = kObs.initial_loss_N, "lambda_"_a = kCtl.lambda,
           "lambda_omega"_a = kCtl.lambda_omega, "k1"_a = py::none(), "k2"_a = py::none(),
           "d1"_a = py::none(), "max_tilt_deg"_a = kCtl.max_tilt_rad / kDeg,
           "min_vertical_accel"_a = kCtl.min_vertical_accel, "thrust_min"_a = kCtl.thrust_min_N,
           "thrust_max"_a = kCtl.thrust_max_N, "w_limit"_a = kCtl.w_limit,
           "max_body_rate_deg"_a = kCtl.max_body_rate / kDeg, "hover_thrust"_a = kNorm.hover_thrust,
           "min_thrust"_a = kNorm.min_thrust, "max_thrust"_a = kNorm.max_thrust,
           (std::string(
                "Creates the full step; every parameter has the paper's default.\n\nArgs:\n") +
            kModelDoc +
            "    alpha, beta: observer gains [N^(1/2) s^(-1/2)], [N/s] (paper: 1.30, 0.825); the\n"
            "        compensation of (13a) is the observer's v1.\n"
            "    v1_limit_ratio, initial_loss: observer guard [-] and initial v1 [N].\n" +
            kControllerDoc +
            "    hover_thrust: normalised thrust that hovers the vehicle, in (0, 1) (default "
            "0.2803).\n"
            "    min_thrust, max_thrust: limits of the normalised thrust [0..1] (default 0.02, "
            "0.95).\n")
               .c_str())
      .def_static(
          "_from_scenario_text",
          [](const std::string& yaml_text, const std::string& source) {
            return FaultTolerantController(
                experiment::parse_scenario(yaml_text, source).config.controller);
          },
          "yaml_text"_a, "source"_a,
          "The controller a scenario (YAML text) flies with; use "
          "FaultTolerantController.from_scenario().")
      .def(
          "update",
          [](FaultTolerantController& c, const Vec3& x_W, const Vec3& v_W, const Vec3& euler,
             const Vec3& omega_B, const Vec3& x_d, const Vec3& v_d, const Vec3& a_d, Scalar yaw_d,
             bool compensation, Scalar dt) {
            control::Measurement y;
            y.x_W = x_W;
            y.v_W = v_W;
            y.euler = euler;
            y.omega_B = omega_B;
            return c.update(y, make_reference(x_d, v_d, a_d, yaw_d), compensation, dt);
          },
          "x_W"_a, "v_W"_a, "euler"_a, "omega_B"_a, "x_d"_a, "v_d"_a = Vec3::Zero().eval(),
          "a_d"_a = Vec3::Zero().eval(), "yaw_d"_a = 0.0, "compensation"_a = true,
          "dt"_a = kPaperDt,
          "One step: observer, controller, normalisation.\n\n"
          "Args:\n"
          "    x_W, v_W: measured position [m] and velocity [m/s] (inertial, z up).\n"
          "    euler: measured attitude [phi, theta, psi] [rad]; omega_B: body rates [rad/s].\n"
          "    x_d, v_d, a_d: reference position [m], velocity [m/s], acceleration [m/s^2].\n"
          "    yaw_d: reference yaw [rad].\n"
          "    compensation: include the observer's estimate in the thrust (13a).\n"
          "    dt: step [s], > 0 (default 0.005).\n\n"
          "Returns:\n"
          "    True on success; False (the last command kept) on a non-finite input.")
      .def("reset", &FaultTolerantController::reset, "Forgets the observer and controller state.")
      .def_property_readonly(
          "f_th", [](const FaultTolerantController& c) { return c.command().f_th_N; },
          "Thrust the controller computed (13a) [N], before any fault.")
      .def_property_readonly(
          "thrust_norm", [](const FaultTolerantController& c) { return c.command().thrust_norm; },
          "Normalised collective thrust for the autopilot [0..1].")
      .def_property_readonly(
          "euler_d", [](const FaultTolerantController& c) { return c.command().euler_d; },
          "Desired attitude [rad].")
      .def_property_readonly(
          "omega_d_B", [](const FaultTolerantController& c) { return c.command().omega_d_B; },
          "Desired body rates of (14) [rad/s].")
      .def_property_readonly(
          "f_loss_hat", [](const FaultTolerantController& c) { return c.command().f_loss_hat_N; },
          "Observer estimate f̂_loss [N].")
      .def_property_readonly(
          "e_v", [](const FaultTolerantController& c) { return c.command().e_v_Ns; },
          "Observer innovation e_v = M (v̂ - v_z^B) [N s].")
      .def_property_readonly(
          "dk_hat", [](const FaultTolerantController& c) { return c.command().dk_hat; },
          "Estimated effectiveness loss Δk̂ = f̂_loss / f_th, both of this step [-]\n"
          "(0 when |f_th| < 1e-6 N).")
      .def_property_readonly(
          "v1", [](const FaultTolerantController& c) { return c.observer().output().v1_N; },
          "Observer integrator v1 [N].")
      .def_property_readonly(
          "compensation", [](const FaultTolerantController& c) { return c.command().compensation; },
          "Whether the last thrust included the compensation terms.")
      .def_property_readonly(
          "sigma", [](const FaultTolerantController& c) { return c.controller().output().sigma; },
          "Sliding variables of (10) [m/s].");
}

}  // namespace supertwist::python
