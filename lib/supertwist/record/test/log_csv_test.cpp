#include "supertwist/record/log_csv.hpp"

#include <gtest/gtest.h>

#include <string>

namespace supertwist::record {
namespace {

TEST(ResultsWriter, CsvHasTheDesignColumnsAndExactNumbers) {
  FlightLog log;
  LogRow r;
  r.t = 0.005;
  r.z = 1.5;
  r.f_loss_hat = 0.1 + 0.2;  // 0.30000000000000004 must survive
  log.rows.push_back(r);
  const std::string csv = log_csv(log);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,xd,yd,zd,ex,ey,ez,f_th,throttle,f_loss,f_loss_"
            "hat,dk_hat,e_v,"
            "phi_d,theta_d,psi_d,p_d,q_d,r_d,fault_active,comp_active,alarm");
  EXPECT_NE(csv.find("0.005,0,0,1.5,"), std::string::npos);
  EXPECT_NE(csv.find(",0.30000000000000004,"), std::string::npos);
}

}  // namespace
}  // namespace supertwist::record
