# Simulator: plant, PX4-like inner loop (rate controller, mixer), sensors, wind, battery, scheduler, random numbers
# and the Simulator that steps them. It takes normalised thrust and body rates, as PX4 does, and
# knows nothing of the controllers or the faults (the closed loop, experiment/closed_loop.hpp, brings
# them together).
supertwist_add_library(supertwist_sim sim
  vehicle_params.cpp
  quadrotor_model.cpp
  plant_batch.cpp
  mixer.cpp
  rate_controller.cpp
  attitude_controller.cpp
  sensors.cpp
  scheduler.cpp
  simulator.cpp
  wind.cpp
  battery.cpp
  PUBLIC_DEPS supertwist::math)
supertwist_install(supertwist_sim sim)

supertwist_add_test(sim_test
  test/quadrotor_model_test.cpp
  test/plant_batch_test.cpp
  test/mixer_test.cpp
  test/rate_controller_test.cpp
  test/attitude_controller_test.cpp
  test/random_test.cpp
  test/scheduler_test.cpp
  test/simulator_test.cpp
  test/wind_test.cpp
  test/ground_test.cpp
  test/battery_test.cpp
  LIBS supertwist::sim)
