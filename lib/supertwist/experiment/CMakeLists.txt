# Experiments: the closed loop (controller + simulator + fault), scenarios (YAML), the runner,
# summaries, results files, Table I, the reproduction checks and campaigns.
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# The shipped paper scenarios are embedded in the library, so `supertwist paper` runs anywhere.
set(_scenario_names abrupt_additive gradual_additive abrupt_effectiveness gradual_effectiveness nominal)
set(_embedded "")
set(_names "")
foreach(name ${_scenario_names})
  set(_file ${PROJECT_SOURCE_DIR}/scenarios/paper/${name}.yaml)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
  file(READ ${_file} _text)
  string(APPEND _embedded "    {\"${name}\", R\"supertwist_yaml(${_text})supertwist_yaml\"},\n")
endforeach()
configure_file(embedded_scenarios.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp @ONLY)

supertwist_add_library(supertwist_experiment experiment
  closed_loop.cpp
  scenario.cpp
  input_file.cpp
  summary.cpp
  results_writer.cpp
  output_lock.cpp
  runner.cpp
  table1.cpp
  reproduction.cpp
  campaign.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/embedded_scenarios.cpp
  PUBLIC_DEPS supertwist::sim supertwist::fault supertwist::baselines supertwist::reference supertwist::record
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
find_package(Threads REQUIRED)
target_link_libraries(supertwist_experiment PRIVATE Threads::Threads)
supertwist_install(supertwist_experiment experiment)

supertwist_add_test(experiment_test
  test/closed_loop_test.cpp
  test/scenario_test.cpp
  test/summary_test.cpp
  test/results_writer_test.cpp
  test/campaign_test.cpp
  test/field_table_test.cpp
  test/input_file_test.cpp
  test/output_lock_test.cpp
  test/calibration_test.cpp
  test/lockstep_test.cpp
  LIBS supertwist::experiment)
if(TARGET experiment_test)
  target_compile_definitions(experiment_test PRIVATE SUPERTWIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
