find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)  # fly composes its summary.json

add_executable(supertwist_cli
  supertwist/main.cpp
  supertwist/observe_demo.cpp
  supertwist/fly_command.cpp
  supertwist/sitl_command.cpp
  supertwist/experiment_commands.cpp
  supertwist/campaign_commands.cpp
  supertwist/mpi_session.cpp
  supertwist/plot_command.cpp
  supertwist/learn_commands.cpp
  supertwist/learn_input.cpp
  supertwist/identify_command.cpp)
set_target_properties(supertwist_cli PROPERTIES OUTPUT_NAME supertwist)
target_include_directories(supertwist_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(supertwist_cli PRIVATE SUPERTWIST_VERSION="${PROJECT_VERSION}")
# Where `supertwist plot` looks for the Python package (see plot_command.cpp).
if(NOT DEFINED SUPERTWIST_PYTHON_INSTALL_DIR)
  set(SUPERTWIST_PYTHON_INSTALL_DIR lib/python3/dist-packages)
endif()
target_compile_definitions(supertwist_cli PRIVATE
  SUPERTWIST_PYTHON_INSTALL_DIR="${SUPERTWIST_PYTHON_INSTALL_DIR}"
  SUPERTWIST_PYTHON_SOURCE_DIR="${PROJECT_SOURCE_DIR}/python")
target_link_libraries(supertwist_cli PRIVATE supertwist::experiment supertwist::bridge supertwist::sitl supertwist::learn CLI11::CLI11
                      nlohmann_json::nlohmann_json)
install(TARGETS supertwist_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(SUPERTWIST_WITH_MPI AND MPI_CXX_FOUND)
  target_link_libraries(supertwist_cli PRIVATE MPI::MPI_CXX)
  target_compile_definitions(supertwist_cli PRIVATE SUPERTWIST_HAVE_MPI=1)
endif()

if(SUPERTWIST_BUILD_TESTS)
  # Every binary also runs as a smoke test.
  add_test(NAME cli.version COMMAND supertwist_cli --version)
  set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "supertwist ${PROJECT_VERSION}")
  add_test(NAME cli.help COMMAND supertwist_cli --help)
  set_tests_properties(cli.help PROPERTIES PASS_REGULAR_EXPRESSION "observe-demo")
  add_test(NAME cli.observe_demo COMMAND supertwist_cli observe-demo --duration 20)
  set_tests_properties(cli.observe_demo PROPERTIES PASS_REGULAR_EXPRESSION "converged in [0-9.]+ s")
  add_test(NAME cli.unknown_subcommand COMMAND supertwist_cli fly-to-the-moon)
  set_tests_properties(cli.unknown_subcommand PROPERTIES WILL_FAIL TRUE)
endif()
