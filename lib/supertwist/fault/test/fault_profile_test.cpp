#include "supertwist/fault/fault_profile.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace supertwist::fault {
namespace {

TEST(FaultProfile, AbruptAdditiveGivesMassTimesAccelerationAtSampledTimes) {
  ThrustFault f{FaultType::kAdditive, Profile::abrupt(1.0, 15.0, 45.0)};  // paper: 1.0 m/s^2
  const Scalar M = 0.8;
  EXPECT_DOUBLE_EQ(f.loss_N(0.0, 7.848, M), 0.0);
  EXPECT_DOUBLE_EQ(f.loss_N(14.999, 7.848, M), 0.0);
  EXPECT_DOUBLE_EQ(f.loss_N(15.0, 7.848, M), 0.0);
  EXPECT_NEAR(f.loss_N(15.05, 7.848, M), 0.4, 1e-12);  // half way up the 0.1 s ramp
  EXPECT_NEAR(f.loss_N(15.1, 7.848, M), 0.8, 1e-12);
  EXPECT_DOUBLE_EQ(f.loss_N(30.0, 7.848, M), 0.8);
  EXPECT_DOUBLE_EQ(f.loss_N(44.9, 7.848, M), 0.8);
  EXPECT_NEAR(f.loss_N(44.95, 7.848, M), 0.4, 1e-12);
  EXPECT_DOUBLE_EQ(f.loss_N(45.0, 7.848, M), 0.0);
  EXPECT_DOUBLE_EQ(f.loss_N(50.0, 7.848, M), 0.0);
  // additive: independent of the commanded thrust
  EXPECT_DOUBLE_EQ(f.loss_N(20.0, 3.0, M), 0.8);
  EXPECT_NEAR(f.inject(20.0, 8.0, M), 7.2, 1e-12);
}

TEST(FaultProfile, AbruptEffectivenessScalesWithCommandedThrust) {
  ThrustFault f{FaultType::kEffectiveness, Profile::abrupt(0.10, 15.0, 45.0)};  // paper: 10 %
  EXPECT_DOUBLE_EQ(f.loss_N(10.0, 8.0, 0.8), 0.0);
  EXPECT_NEAR(f.loss_N(20.0, 8.0, 0.8), 0.8, 1e-12);
  EXPECT_NEAR(f.loss_N(20.0, 6.0, 0.8), 0.6, 1e-12);
  EXPECT_NEAR(f.loss_N(15.025, 8.0, 0.8), 0.2, 1e-12);  // quarter of the ramp
}

TEST(FaultProfile, GradualPaperProfileIsTriangleOverWindow) {
  // Paper: 0 -> 1.0 m/s^2 over 15 s from 15 s, and back at the same rate until 45 s.
  const Profile p = Profile::gradual(1.0, 15.0, 45.0, 15.0);
  EXPECT_DOUBLE_EQ(p.value(15.0), 0.0);
  EXPECT_NEAR(p.value(18.0), 0.2, 1e-12);
  EXPECT_NEAR(p.value(22.5), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(p.value(30.0), 1.0);
  EXPECT_NEAR(p.value(37.5), 0.5, 1e-12);
  EXPECT_NEAR(p.value(42.0), 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(p.value(45.0), 0.0);
  // gradual effectiveness 100 % -> 90 %: dk = 0.1 at 30 s
  ThrustFault f{FaultType::kEffectiveness, Profile::gradual(0.1, 15.0, 45.0, 15.0)};
  EXPECT_NEAR(f.loss_N(30.0, 8.0, 0.8), 0.8, 1e-12);
  EXPECT_NEAR(f.loss_N(22.5, 8.0, 0.8), 0.4, 1e-12);
}

TEST(FaultProfile, TrapezoidWithHoldRampsUpHoldsAndRampsDown) {
  const Profile p = Profile::gradual(2.0, 10.0, 30.0, 5.0);
  EXPECT_NEAR(p.value(12.5), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.value(15.0), 2.0);
  EXPECT_DOUBLE_EQ(p.value(20.0), 2.0);
  EXPECT_NEAR(p.value(27.5), 1.0, 1e-12);
  EXPECT_TRUE(p.active(10.0));
  EXPECT_TRUE(p.active(29.99));
  EXPECT_FALSE(p.active(30.0));
  EXPECT_FALSE(p.active(9.99));
}

TEST(FaultProfile, NoneTypeNeverLoses) {
  ThrustFault f;
  f.profile = Profile::abrupt(1.0, 0.0, 100.0);
  EXPECT_DOUBLE_EQ(f.loss_N(50.0, 8.0, 0.8), 0.0);
  EXPECT_FALSE(f.active(50.0));
}

TEST(FaultProfile, CompensationWindowPaperDefaultIsOnUntil30s) {
  CompensationWindow w;
  EXPECT_TRUE(w.active(0.0));
  EXPECT_TRUE(w.active(29.995));
  EXPECT_FALSE(w.active(30.0));
  EXPECT_FALSE(w.active(59.0));
}

TEST(FaultProfile, MotorFaultsGiveEffectivenessPerMotor) {
  MotorFaults m;
  EXPECT_FALSE(m.any());
  m.dk[2] = Profile::abrupt(0.25, 15.0, 45.0);
  EXPECT_TRUE(m.any());
  const Vec4 e0 = m.effectiveness(10.0);
  EXPECT_EQ(e0, Vec4::Ones());
  const Vec4 e1 = m.effectiveness(20.0);
  EXPECT_DOUBLE_EQ(e1(0), 1.0);
  EXPECT_DOUBLE_EQ(e1(1), 1.0);
  EXPECT_DOUBLE_EQ(e1(2), 0.75);
  EXPECT_DOUBLE_EQ(e1(3), 1.0);
  EXPECT_TRUE(m.active(20.0));
  EXPECT_FALSE(m.active(50.0));
}

TEST(FaultProfile, ValidateRejectsBadValuesNamingTheField) {
  ThrustFault f{FaultType::kAdditive, Profile::abrupt(1.0, 15.0, 45.0, 0.0)};
  try {
    f.validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fault.ramp"), std::string::npos) << e.what();
  }
  ThrustFault g{FaultType::kEffectiveness, Profile::abrupt(1.5, 15.0, 45.0)};
  EXPECT_THROW(g.validate(), std::invalid_argument);
  ThrustFault h{FaultType::kAdditive, Profile::abrupt(1.0, 45.0, 15.0)};
  EXPECT_THROW(h.validate(), std::invalid_argument);
  CompensationWindow w{10.0, 5.0};
  EXPECT_THROW(w.validate(), std::invalid_argument);
  CompensationWindow forever{0.0, std::numeric_limits<Scalar>::infinity()};
  EXPECT_NO_THROW(forever.validate());
  MotorFaults m;
  m.dk[1].magnitude = -0.1;
  EXPECT_THROW(m.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace supertwist::fault
