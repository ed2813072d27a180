#include "supertwist/sim/plant_batch.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "alloc_counter.hpp"
#include "supertwist/sim/simulator.hpp"

namespace supertwist::sim {
namespace {

// Bit for bit: the same 17 doubles (a NaN included, which == would not call equal).
::testing::AssertionResult same_bits(const State& a, const State& b) {
  if (std::memcmp(a.data(), b.data(), sizeof(Scalar) * kStateSize) == 0)
    return ::testing::AssertionSuccess();
  auto r = ::testing::AssertionFailure();
  for (int i = 0; i < kStateSize; ++i) {
    if (std::memcmp(&a(i), &b(i), sizeof(Scalar)) != 0)
      r << "state " << i << ": " << a(i) << " vs " << b(i) << " (diff " << a(i) - b(i) << ")\n";
  }
  return r;
}

struct Vehicle {
  QuadrotorModel model;
  QuadrotorModel::StepCoefficients c;
  QuadrotorModel::StepConstants k;
};

Vehicle random_vehicle(std::mt19937_64& g) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VehicleParams p;
  p.mass_kg = 0.3 + 3.0 * u(g);
  p.inertia_kgm2 = Vec3(1e-3 + 1e-2 * u(g), 1e-3 + 1e-2 * u(g), 2e-3 + 2e-2 * u(g)).asDiagonal();
  p.arm_length_m = 0.08 + 0.3 * u(g);
  p.max_thrust_per_motor_N = 4.0 * p.mass_kg * p.gravity / 4.0 * (1.0 + u(g));
  p.motor_time_constant_s = 0.01 + 0.05 * u(g);
  p.yaw_moment_coefficient_m = 0.03 * u(g);
  p.aero.c_lift = 2.0 * u(g);
  p.aero.c_drag = 0.2 * u(g);
  p.lift = u(g) < 0.5 ? LiftLaw::kPaper : LiftLaw::kHorizontal;
  Vehicle v{QuadrotorModel(p), {}, {}};
  const int hz[] = {250, 500, 1000, 2000, 4000};
  v.c = v.model.step_coefficients(1.0 / hz[g() % 5]);
  v.k = v.model.step_constants();
  return v;
}

State random_state(std::mt19937_64& g) {
  std::normal_distribution<double> n(0.0, 1.0);
  State x;
  for (int i = 0; i < kStateSize; ++i) x(i) = n(g);
  x.segment<3>(kPos) *= 20.0;
  x.segment<3>(kVel) *= 8.0;
  x.segment<3>(kOmega) *= 6.0;
  x.segment<4>(kMotor) = x.segment<4>(kMotor).cwiseAbs() * 3.0;
  return x;  // the quaternion left off unit: a step renormalises it
}

PlantInput random_input(std::mt19937_64& g) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PlantInput in;
  for (int i = 0; i < 4; ++i) {
    in.motor_thrust_cmd_N(i) = 10.0 * u(g);
    in.motor_effectiveness(i) = u(g) < 0.3 ? u(g) : 1.0;
  }
  if (u(g) < 0.5) in.wind_W = Vec3(10.0 * u(g) - 5.0, 10.0 * u(g) - 5.0, 2.0 * u(g) - 1.0);
  return in;
}

TEST(PlantBatch, EachLaneIsBitForBitTheModelsOwnStep) {
  std::mt19937_64 g(20261224);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = 1 + trial % kPlantLanes;  // full and partial batches
    std::vector<Vehicle> v;
    std::vector<State> x, expected;
    std::vector<PlantInput> in;
    for (int l = 0; l < n; ++l) {
      v.push_back(random_vehicle(g));
      x.push_back(random_state(g));
      in.push_back(random_input(g));
    }
    std::array<PlantLane, kPlantLanes> lanes{};
    for (int l = 0; l < n; ++l) {
      State e = x[l];
      v[l].model.step(e, in[l], v[l].c);
      expected.push_back(e);
      lanes[l] = PlantLane{&x[l], &in[l], &v[l].c, &v[l].k};
    }
    for (int step = 0; step < 3; ++step) {  // and on from where a batch left them
      step_plants(std::span<const PlantLane>(lanes).first(static_cast<std::size_t>(n)));
      for (int l = 0; l < n; ++l) {
        ASSERT_TRUE(same_bits(x[l], expected[l])) << "trial " << trial << " lane " << l;
        v[l].model.step(expected[l], in[l], v[l].c);
      }
    }
  }
}

TEST(PlantBatch, ANonFiniteLaneLeavesTheOthersAlone) {
  std::mt19937_64 g(7);
  std::array<Vehicle, kPlantLanes> v{random_vehicle(g), random_vehicle(g), random_vehicle(g),
                                     random_vehicle(g)};
  std::array<State, kPlantLanes> x{};
  std::array<PlantInput, kPlantLanes> in{};
  std::array<PlantLane, kPlantLanes> lanes{};
  for (int l = 0; l < kPlantLanes; ++l) {
    x[l] = random_state(g);
    in[l] = random_input(g);
    lanes[l] = PlantLane{&x[l], &in[l], &v[l].c, &v[l].k};
  }
  x[1](kVel) = std::numeric_limits<Scalar>::quiet_NaN();
  x[2].segment<4>(kQuat).setZero();  // no attitude at all: NaNs, as in the scalar step
  std::array<State, kPlantLanes> expected = x;
  for (int l = 0; l < kPlantLanes; ++l) v[l].model.step(expected[l], in[l], v[l].c);
  step_plants(lanes);
  for (int l = 0; l < kPlantLanes; ++l) EXPECT_TRUE(same_bits(x[l], expected[l])) << "lane " << l;
  EXPECT_TRUE(x[0].allFinite());
  EXPECT_TRUE(x[3].allFinite());
}

// Simulators of different vehicles, rates, winds, batteries, grounds and setpoints (one with a
// full inertia, which is stepped alone), advanced together and each alone: the same bits.
std::vector<SimulatorParams> mixed_fleet() {
  std::vector<SimulatorParams> fleet(7);
  fleet[1].vehicle.mass_kg = 1.3;
  fleet[1].rates.physics_hz = 2000;
  fleet[2].wind.mean_mps = Vec3(3.0, -1.0, 0.0);
  fleet[2].wind.turbulence.level = TurbulenceLevel::kLight;
  fleet[3].battery.enabled = true;
  fleet[3].battery.px4_compensation = true;
  fleet[4].vehicle.inertia_kgm2(0, 1) = fleet[4].vehicle.inertia_kgm2(1, 0) = 2e-4;
  fleet[5].ground.contact = true;
  fleet[5].vehicle.lift = LiftLaw::kHorizontal;
  fleet[6].sensors.gyro.sigma_radps = 0.0;
  return fleet;
}

TEST(PlantBatch, SimulatorsAdvancedTogetherAreBitForBitThoseAdvancedAlone) {
  const std::vector<SimulatorParams> fleet = mixed_fleet();
  std::vector<Simulator> together, alone;
  for (std::size_t i = 0; i < fleet.size(); ++i) {
    const State x0 = make_state(Vec3(0, 0, i == 5 ? 0.0 : 1.0), Vec3::Zero(), Vec3::Zero(),
                                Vec3::Zero(), Vec4::Constant(1.9));
    together.emplace_back(fleet[i], x0, 100 + i);
    alone.emplace_back(fleet[i], x0, 100 + i);
  }
  std::vector<Simulator*> ptrs;
  for (Simulator& s : together) ptrs.push_back(&s);
  for (int tick = 0; tick < 3000; ++tick) {
    for (std::size_t i = 0; i < fleet.size(); ++i) {
      const Scalar t = static_cast<Scalar>(tick) * 1e-3;
      const RateSetpoint sp{0.30 + 0.05 * std::sin(3.0 * t + static_cast<Scalar>(i)),
                            Vec3(0.3 * std::sin(5.0 * t), 0.2 * std::cos(4.0 * t), 0.1)};
      for (Simulator* s : {&together[i], &alone[i]}) {
        if (i == 3 && tick == 1500) s->set_motor_effectiveness(Vec4(0.6, 1.0, 1.0, 1.0));
        if (i == 6) {
          s->set_attitude_setpoint({sp.thrust, Quat(Eigen::AngleAxisd(0.2, Vec3::UnitX())), 0.1});
        } else {
          s->set_setpoint(sp);
        }
        s->sample_sensors();
      }
      alone[i].advance();
    }
    Simulator::advance_together(ptrs);
    for (std::size_t i = 0; i < fleet.size(); ++i) {
      ASSERT_TRUE(same_bits(together[i].state(), alone[i].state()))
          << "simulator " << i << " at tick " << tick;
      ASSERT_EQ(together[i].tick(), alone[i].tick());
    }
  }
}

TEST(PlantBatch, AllocatesNothing) {
  const std::vector<SimulatorParams> fleet = mixed_fleet();
  std::vector<Simulator> sims;
  for (std::size_t i = 0; i < fleet.size(); ++i)
    sims.emplace_back(
        fleet[i],
        make_state(Vec3(0, 0, 1), Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), Vec4::Constant(1.9)),
        i);
  std::vector<Simulator*> ptrs;
  for (Simulator& s : sims) ptrs.push_back(&s);
  const test::AllocationCounter allocations;
  for (int tick = 0; tick < 500; ++tick) {
    for (Simulator* s : ptrs) s->sample_sensors();
    Simulator::advance_together(ptrs);
  }
  EXPECT_EQ(allocations.count(), 0u);
}

}  // namespace
}  // namespace supertwist::sim
