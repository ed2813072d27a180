// BM_UlogRead/0: the PX4 SITL flight sample_px4_events.ulg (1.5 MB, 31 s) streamed through the
// reader with a visitor that counts the data messages (framing, checks, dispatch).
// BM_UlogRead/1: the same, decoding every scalar leaf of every data message as a double.
// BM_UlogColumns: read_columns of three fields of two topics. bytes_per_second is the file size
// over the time per read (from the page cache: the file is read once before timing).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "supertwist/ulog/ulog.hpp"

namespace {

using namespace supertwist::ulog;

const std::string kLog = std::string(SUPERTWIST_ULOG_DATA) + "/sample_px4_events.ulg";

struct Counter : Visitor {
  bool decode = false;
  std::uint64_t data = 0;
  double sum = 0;
  void on_data(const DataView& d) override {
    ++data;
    if (decode) {
      for (const auto& leaf : d.format().leaves) {
        if (leaf.count == 1) {
          sum += d.number(leaf);
        }
      }
    }
  }
};

void BM_UlogRead(benchmark::State& state) {
  if (!std::filesystem::exists(kLog)) {
    state.SkipWithError("sample log absent (SUPERTWIST_ULOG_DATA)");
    return;
  }
  const auto size = static_cast<std::int64_t>(std::filesystem::file_size(kLog));
  for (auto _ : state) {
    Counter c;
    c.decode = state.range(0) == 1;
    const auto r = read(kLog, c);
    benchmark::DoNotOptimize(c.sum);
    if (r.truncated || c.data == 0) {
      state.SkipWithError("unexpected read result");
    }
  }
  state.SetBytesProcessed(state.iterations() * size);
}
BENCHMARK(BM_UlogRead)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_UlogColumns(benchmark::State& state) {
  if (!std::filesystem::exists(kLog)) {
    state.SkipWithError("sample log absent (SUPERTWIST_ULOG_DATA)");
    return;
  }
  const auto size = static_cast<std::int64_t>(std::filesystem::file_size(kLog));
  const std::vector<ColumnRequest> req = {{"hover_thrust_estimate", 0, {"hover_thrust", "valid"}},
                                          {"vehicle_thrust_setpoint", 0, {"xyz[2]"}}};
  for (auto _ : state) {
    const auto c = read_columns(kLog, req);
    benchmark::DoNotOptimize(c.topics[1].timestamp.data());
  }
  state.SetBytesProcessed(state.iterations() * size);
}
BENCHMARK(BM_UlogColumns)->Unit(benchmark::kMillisecond);

}  // namespace
