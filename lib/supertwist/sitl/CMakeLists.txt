# The simulator as a MAVLink vehicle behind `supertwist sitl`: sim::Simulator behind PX4's offboard
# interface (sitl_vehicle.hpp), its real-time loop (sitl_runtime.hpp) and a bad network between it
# and its client (link_impairment.hpp). It flies scenarios, so it sits on top of the experiment
# layer.
find_package(nlohmann_json 3.10 REQUIRED)
supertwist_add_library(supertwist_sitl sitl
  sitl_vehicle.cpp
  sitl_runtime.cpp
  link_impairment.cpp
  PUBLIC_DEPS supertwist::mavlink supertwist::experiment
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
supertwist_install(supertwist_sitl sitl)

supertwist_add_test(sitl_test test/sitl_vehicle_test.cpp test/link_impairment_test.cpp
  LIBS supertwist::sitl)
if(TARGET sitl_test)
  # The vehicle flies the shipped short scenario (examples/fly_short.yaml).
  target_compile_definitions(sitl_test PRIVATE SUPERTWIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
