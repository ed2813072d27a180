// Hovering at the reference must command the weight: proves headers, library and Eigen
// dependency all arrived through the installed package.
#include <cmath>
#include <cstdio>

#include "supertwist/control/fault_tolerant_controller.hpp"
#include "supertwist/control/reference/trajectory.hpp"

int main() {
  supertwist::control::FaultTolerantController ftc;
  supertwist::control::Measurement y;
  y.x_W = supertwist::Vec3(0.0, 0.0, 1.5);
  const supertwist::control::HoverTrajectory hover(y.x_W);
  if (!ftc.update(y, hover.sample(0.0), true, 0.005)) return 1;
  const double f = ftc.command().f_th_N;
  std::printf("consumer: f_th = %.6f N\n", f);
  return std::abs(f - 0.8 * 9.81) < 1e-9 ? 0 : 1;
}
