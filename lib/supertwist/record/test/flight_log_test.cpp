#include "supertwist/record/flight_log.hpp"

#include <gtest/gtest.h>

namespace supertwist::record {
namespace {

// Regression (cppcheck objectIndex): value(i) indexed from &t past the first member,
// which is undefined behaviour. It now goes through a table of members; every column must still
// map to the field of its name, both ways.
TEST(FlightLog, ValueReadsAndWritesTheFieldOfEachColumnName) {
  LogRow r;
  for (std::size_t i = 0; i < LogRow::kColumnCount; ++i)
    r.value(i) = 100.0 + static_cast<double>(i);
  const LogRow& c = r;
  const std::pair<std::string_view, double> fields[] = {{"t", r.t},
                                                        {"x", r.x},
                                                        {"y", r.y},
                                                        {"z", r.z},
                                                        {"vx", r.vx},
                                                        {"vy", r.vy},
                                                        {"vz", r.vz},
                                                        {"phi", r.phi},
                                                        {"theta", r.theta},
                                                        {"psi", r.psi},
                                                        {"p", r.p},
                                                        {"q", r.q},
                                                        {"r", r.r},
                                                        {"xd", r.xd},
                                                        {"yd", r.yd},
                                                        {"zd", r.zd},
                                                        {"ex", r.ex},
                                                        {"ey", r.ey},
                                                        {"ez", r.ez},
                                                        {"f_th", r.f_th},
                                                        {"throttle", r.throttle},
                                                        {"f_loss", r.f_loss},
                                                        {"f_loss_hat", r.f_loss_hat},
                                                        {"dk_hat", r.dk_hat},
                                                        {"e_v", r.e_v},
                                                        {"phi_d", r.phi_d},
                                                        {"theta_d", r.theta_d},
                                                        {"psi_d", r.psi_d},
                                                        {"p_d", r.p_d},
                                                        {"q_d", r.q_d},
                                                        {"r_d", r.r_d},
                                                        {"fault_active", r.fault_active},
                                                        {"comp_active", r.comp_active},
                                                        {"alarm", r.alarm}};
  ASSERT_EQ(std::size(fields), LogRow::kColumnCount);
  for (std::size_t i = 0; i < LogRow::kColumnCount; ++i) {
    EXPECT_EQ(LogRow::kColumns[i], fields[i].first) << i;
    EXPECT_EQ(fields[i].second, 100.0 + static_cast<double>(i)) << fields[i].first;
    EXPECT_EQ(c.value(i), fields[i].second) << fields[i].first;
  }
}

}  // namespace
}  // namespace supertwist::record
