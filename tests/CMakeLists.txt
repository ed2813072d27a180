# Area tests live beside their areas (lib/supertwist/<area>/test). This folder holds the shared
# test support and the whole-product tests (installed package, CLI, integration, layering).
add_test(NAME install.consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${PROJECT_BINARY_DIR}/install_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.cmake)
set_tests_properties(install.consumer PROPERTIES LABELS "integration" TIMEOUT 300)

# The layering of lib/supertwist (the table in layering/check_layers.sh): every include and every
# linked supertwist:: library names an allowed lower area; the self-test plants violations in a
# scratch copy and checks each is reported.
add_test(NAME layering.includes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.sh
                                        ${PROJECT_SOURCE_DIR}/lib/supertwist)
add_test(NAME layering.self_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layers.sh --self-test)
set_tests_properties(layering.includes layering.self_test PROPERTIES LABELS "layering" TIMEOUT 60)

if(TARGET supertwist::experiment)
  supertwist_add_test(baselines_integration_test integration/baselines_test.cpp LIBS supertwist::experiment LABELS integration)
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
  # replay and calibrate: the shipped PX4 flight, the other sample logs (SUPERTWIST_ULOG_DATA)
  # and a simulated flight.
  add_test(NAME cli.learn
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/learn.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_learn ${PROJECT_SOURCE_DIR}/examples/logs/px4_sitl_hover.ulg
                   ${SUPERTWIST_ULOG_DATA})
  set_tests_properties(cli.learn PROPERTIES LABELS integration TIMEOUT 300)
  # Bad input to every subcommand (table-driven).
  add_test(NAME cli.bad_input
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/bad_input.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_bad_input)
  set_tests_properties(cli.bad_input PROPERTIES LABELS integration TIMEOUT 300)
  # Two commands writing one output directory at once (real concurrent processes): refused.
  # Not in sanitizer builds: dozens of racing real processes take over 5 min there (the lock
  # itself runs under the sanitizers in the OutputLock unit tests).
  if(NOT SUPERTWIST_SANITIZE)
    add_test(NAME cli.output_lock
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/output_lock.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_output_lock)
    set_tests_properties(cli.output_lock PROPERTIES LABELS integration TIMEOUT 300)
  endif()
  # `identify`: a simulated flight's plant found, the fragment flown, hovers and bad logs refused,
  # the shipped PX4 hop.
  add_test(NAME cli.identify
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/identify.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_identify ${PROJECT_SOURCE_DIR}/examples/logs/px4_sitl_hover.ulg)
  set_tests_properties(cli.identify PROPERTIES LABELS integration TIMEOUT 120)
  # What a user reads: crashes, exit statuses, headings, --help types and defaults.
  add_test(NAME cli.honest_output
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/honest_output.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_honest_output)
  set_tests_properties(cli.honest_output PROPERTIES LABELS integration TIMEOUT 300)
  # `run` and `sweep` killed with SIGKILL at random moments (30 + 15 trials; 8 + 4 in the
  # instrumented build, where each flight is about ten times slower and the kills land in the
  # same code).
  if(SUPERTWIST_SANITIZE)
    set(_kill_trials 8 4)
  else()
    set(_kill_trials 30 15)
  endif()
  add_test(NAME cli.kill_safety
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/kill_safety.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_kill_safety ${_kill_trials})
  set_tests_properties(cli.kill_safety PROPERTIES LABELS integration TIMEOUT 600)
  # run, paper, compare, sweep give the same bytes (figures too) for any --jobs / shards. Not in
  # sanitizer builds (it flies the paper three times, over 2.5 min there): the same runner and
  # writers run instrumented in cli.sweep, cli.run_end_to_end and the experiment tests.
  if(NOT SUPERTWIST_SANITIZE)
    add_test(NAME cli.determinism
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/determinism.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_determinism)
    set_tests_properties(cli.determinism PROPERTIES LABELS integration TIMEOUT 600)
  endif()
  add_test(NAME cli.sweep
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_BINARY_DIR}/cli_sweep ${_mpirun})
  set_tests_properties(cli.sweep PROPERTIES LABELS integration TIMEOUT 300)
  if(_mpirun)
    set_tests_properties(cli.sweep PROPERTIES PASS_REGULAR_EXPRESSION "mpi: identical")
  endif()
  # Memory does not grow with a flight's length or a campaign's size (peak RSS of the children).
  # Not in sanitizer builds: their allocator's quarantine and shadow memory are not the binary's.
  find_program(SUPERTWIST_TEST_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(SUPERTWIST_TEST_PYTHON AND NOT SUPERTWIST_SANITIZE)
    add_test(NAME cli.constant_memory
             COMMAND ${SUPERTWIST_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/constant_memory.py
                     $<TARGET_FILE:supertwist_cli> ${PROJECT_BINARY_DIR}/cli_constant_memory)
    set_tests_properties(cli.constant_memory PROPERTIES LABELS integration TIMEOUT 300)
  endif()
  # campaigns/quick.yaml flies all its runs without a failure and leaves the documented files.
  add_test(NAME cli.quick_campaign
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/quick_campaign.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/cli_quick_campaign)
  set_tests_properties(cli.quick_campaign PROPERTIES LABELS integration TIMEOUT 120)
  # campaigns/envelope_quick.yaml: the per-cell envelope table, row by row.
  add_test(NAME cli.envelope_campaign
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/envelope_campaign.sh $<TARGET_FILE:supertwist_cli>
                   ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/cli_envelope_campaign)
  set_tests_properties(cli.envelope_campaign PROPERTIES LABELS integration TIMEOUT 120)
endif()

if(TARGET supertwist::bridge AND TARGET supertwist_cli)
  # `sitl` + `fly` on loopback in real time (examples/fly_short.yaml): a flight compared with `run`
  # against `sitl --once`, two flights in a row against one sitl, fly killed mid-flight, the
  # vehicle's ODOMETRY stream stopped, Ctrl-C, no vehicle. One at a time (RESOURCE_LOCK): each runs
  # two real-time processes whose timing it checks.
  foreach(case flight twoflights kill pause sigint novehicle)
    add_test(NAME cli.fly_sitl_${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fly_sitl_end_to_end.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_fly_sitl_${case} ${case})
    set_tests_properties(cli.fly_sitl_${case} PROPERTIES LABELS "integration;realtime" TIMEOUT 150
                         RESOURCE_LOCK realtime_loopback)
  endforeach()
  # The bridge under bad conditions: sitl drops/delays/duplicates its datagrams (loss),
  # then cuts the stream (cut), or floods fly with garbage (garbage); tests/cli/fly_sitl_impaired.sh.
  foreach(case loss cut garbage)
    add_test(NAME cli.fly_sitl_impaired_${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fly_sitl_impaired.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_fly_sitl_impaired_${case} ${case})
    set_tests_properties(cli.fly_sitl_impaired_${case} PROPERTIES LABELS "integration;realtime"
                         TIMEOUT 240 RESOURCE_LOCK realtime_loopback)
  endforeach()
  # A slow link: TIMESYNC, the states' ages and the prediction (age: 50 ms each way and a
  # drifting vehicle clock; delay: 100 ms from the vehicle); tests/cli/fly_sitl_delay.sh.
  foreach(case age delay)
    add_test(NAME cli.fly_sitl_delay_${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fly_sitl_delay.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_fly_sitl_delay_${case} ${case})
    set_tests_properties(cli.fly_sitl_delay_${case} PROPERTIES LABELS "integration;realtime"
                         TIMEOUT 240 RESOURCE_LOCK realtime_loopback)
  endforeach()
  # The link attacked by a third local process: floods of empty or junk datagrams at both ends
  # against a clean flight (empty, junk), a stranger trying to take sitl over (hijack), and a fall
  # that fly must report as a crash (hardland), both ends signing with one key (signed) or with
  # different keys (badkey); tests/cli/fly_sitl_hostile.sh.
  # The clean flight empty, junk and signed are measured against is flown once (a fixture).
  set(_hostile_reference ${PROJECT_BINARY_DIR}/cli_fly_sitl_hostile_reference)
  foreach(case reference empty junk hijack hardland signed badkey)
    add_test(NAME cli.fly_sitl_hostile_${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/fly_sitl_hostile.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_fly_sitl_hostile_${case} ${case} ${_hostile_reference})
    set_tests_properties(cli.fly_sitl_hostile_${case} PROPERTIES LABELS "integration;realtime"
                         TIMEOUT 240 RESOURCE_LOCK realtime_loopback)
  endforeach()
  # The reference case's own work folder is the shared one (the 4th argument is ignored by it).
  set_tests_properties(cli.fly_sitl_hostile_reference PROPERTIES FIXTURES_SETUP hostile_reference)
  set_tests_properties(cli.fly_sitl_hostile_empty cli.fly_sitl_hostile_junk cli.fly_sitl_hostile_signed
                       PROPERTIES FIXTURES_REQUIRED hostile_reference)
  # 10 minutes through an impaired sitl with repeating motor faults (tests/cli/soak.sh).
  # Label soak only: not in `make test` (ctest -LE soak), run by .ci/run after it.
  # Not in sanitizer builds (`make sanitize` runs every label): its RSS and timing bounds are for
  # the real binary.
  if(NOT SUPERTWIST_SANITIZE)
    add_test(NAME cli.soak
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/soak.sh $<TARGET_FILE:supertwist_cli>
                     ${PROJECT_BINARY_DIR}/cli_soak 600)
    set_tests_properties(cli.soak PROPERTIES LABELS soak TIMEOUT 900 RESOURCE_LOCK realtime_loopback)
  endif()
endif()

if(TARGET supertwist_cli AND SUPERTWIST_BUILD_PYTHON)
  # Every example of the README, run as written from a scratch copy of the repository root
  # (tests/readme/readme_examples.py): code blocks, shipped files shown in it, its tables of
  # results, the paths it mentions and the options of the commands it quotes.
  add_test(NAME readme.examples
           COMMAND ${SUPERTWIST_PYTHON_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/readme/readme_examples.py
                   --repo ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR}
                   --work ${PROJECT_BINARY_DIR}/readme_examples)
  set_tests_properties(readme.examples PROPERTIES LABELS "integration;realtime" TIMEOUT 900
                       RESOURCE_LOCK realtime_loopback)
endif()
