# Area tests live beside their areas (lib/supertwist/<area>/test). This folder holds the shared
# test support and the whole-product tests (installed package, CLI, integration).
add_test(NAME install.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS "integration" TIMEOUT 300)

if(TARGET supertwist::experiment)
  supertwist_add_test(baselines_test integration/baselines_test.cpp LIBS supertwist::experiment LABELS integration)
  supertwist_add_test(paper_reproduction_test integration/paper_reproduction_test.cpp
                      LIBS supertwist::experiment LABELS integration)
  # End-to-end CLI tests: a shortened scenario through `supertwist run`, and malformed scenarios.
  add_test(NAME cli.run_end_to_end
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_end_to_end.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_run_e2e)
  add_test(NAME cli.malformed_scenarios
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/malformed_scenarios.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_malformed)
  set_tests_properties(cli.run_end_to_end cli.malformed_scenarios PROPERTIES LABELS integration TIMEOUT 120)
endif()

if(TARGET supertwist_cli)
  find_program(SUPERTWIST_MPIRUN NAMES mpirun)
  set(_mpirun "")
  if(SUPERTWIST_MPIRUN AND SUPERTWIST_WITH_MPI AND MPI_CXX_FOUND)
    set(_mpirun ${SUPERTWIST_MPIRUN})
  endif()
  add_test(NAME cli.sweep
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_sweep ${_mpirun})
  set_tests_properties(cli.sweep PROPERTIES LABELS integration TIMEOUT 300)
  if(_mpirun)
    set_tests_properties(cli.sweep PROPERTIES PASS_REGULAR_EXPRESSION "mpi: identical")
  endif()
endif()

if(TARGET supertwist::bridge AND TARGET supertwist_cli)
  # `sitl` + `fly` on loopback in real time (issue 6): a shortened flight compared with `run`, fly
  # killed mid-flight, the vehicle's ODOMETRY stream stopped, Ctrl-C, no vehicle. One at a time
  # (RESOURCE_LOCK): each runs two real-time processes whose timing it checks.
  foreach(case flight kill pause sigint novehicle)
    add_test(NAME cli.fly_sitl_${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fly_sitl_end_to_end.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_fly_sitl_${case} ${case})
    set_tests_properties(cli.fly_sitl_${case} PROPERTIES LABELS "integration;realtime" TIMEOUT 120
                         RESOURCE_LOCK realtime_loopback)
  endforeach()
endif()
