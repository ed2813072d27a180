// Flies a 2 s hover scenario through the installed experiment component: proves its headers,
// its libraries and its packages (yaml-cpp, nlohmann_json) arrived through find_package.
#include <cstdio>

#include "supertwist/experiment/runner.hpp"
#include "supertwist/experiment/scenario.hpp"

int main() {
  const auto s = supertwist::experiment::parse_scenario(
      "name: consumer\nduration: 2\nfault: {type: none}\nphases: [[0, 2]]\n", "consumer.yaml");
  const auto r = supertwist::experiment::run_scenario(s);
  std::printf("consumer: %zu rows, %s\n", r.log.rows.size(),
              r.summary.crashed() ? "crashed" : "flown");
  return r.log.rows.size() == 400 && !r.summary.crashed() ? 0 : 1;
}
