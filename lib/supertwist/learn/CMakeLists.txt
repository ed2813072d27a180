# Learning from recorded flights: a flight read from a PX4 ULog or a log.csv (flight_data.hpp),
# the observer replayed on it and the hover thrust it implies (replay.hpp), and the hover thrust,
# lift and drag of (1b) fitted to it (identify.hpp). Behind `supertwist replay`, `calibrate` and
# `identify`.
find_package(nlohmann_json 3.10 REQUIRED)
supertwist_add_library(supertwist_learn learn
  flight_data.cpp
  identify.cpp
  replay.cpp
  PUBLIC_DEPS supertwist::control supertwist::ulog supertwist::math
  PRIVATE_DEPS supertwist::mavlink supertwist::record nlohmann_json::nlohmann_json)
supertwist_install(supertwist_learn learn)

supertwist_add_test(learn_test
  test/replay_test.cpp
  test/identify_test.cpp
  LIBS supertwist::learn supertwist::record supertwist::experiment)
if(TARGET learn_test)
  target_compile_definitions(learn_test PRIVATE SUPERTWIST_ULOG_DATA="${SUPERTWIST_ULOG_DATA}"
    SUPERTWIST_FLIGHT_LOG="${PROJECT_SOURCE_DIR}/examples/logs/px4_sitl_hover.ulg")
endif()
