# The simulator as a MAVLink vehicle behind `supertwist sitl`: sim::Simulator behind PX4's offboard
# interface (sitl_vehicle.hpp), its real-time loop (sitl_runtime.hpp) and a bad network between it
# and its client (link_impairment.hpp). It takes what it simulates as plain parts (simulator
# parameters, initial state, motor faults, the autopilot's controller): `supertwist sitl` takes them
# from a scenario.
find_package(nlohmann_json 3.10 REQUIRED)
supertwist_add_library(supertwist_sitl sitl
  sitl_vehicle.cpp
  sitl_runtime.cpp
  link_impairment.cpp
  PUBLIC_DEPS supertwist::mavlink supertwist::sim supertwist::fault supertwist::baselines
              supertwist::control supertwist::math
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
supertwist_install(supertwist_sitl sitl)

supertwist_add_test(sitl_test test/sitl_vehicle_test.cpp test/link_impairment_test.cpp
  LIBS supertwist::sitl supertwist::experiment)
if(TARGET sitl_test)
  # The vehicle flies the shipped short scenario (examples/fly_short.yaml), turned into its parts as
  # `supertwist sitl` does (experiment).
  target_compile_definitions(sitl_test PRIVATE SUPERTWIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
