find_package(benchmark REQUIRED)
add_executable(supertwist_bench bench_main.cpp control_bench.cpp flight_bench.cpp campaign_bench.cpp mavlink_bench.cpp
  ulog_bench.cpp yardstick_bench.cpp)
target_link_libraries(supertwist_bench PRIVATE supertwist::experiment supertwist::mavlink supertwist::ulog benchmark::benchmark)
target_compile_definitions(supertwist_bench PRIVATE SUPERTWIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SUPERTWIST_ULOG_DATA="${SUPERTWIST_ULOG_DATA}")
