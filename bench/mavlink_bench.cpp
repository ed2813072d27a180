// BM_PackParseSetpoint/0 and /1: one SET_ATTITUDE_TARGET (what `fly` sends each period) encoded by
// a Sender and read back by a Parser, unsigned (0) and with MAVLink 2 signing (1: SHA-256 over the
// frame on each side). The difference is what signing costs a 200 Hz loop per frame and end.
#include <benchmark/benchmark.h>

#include "supertwist/mavlink/codec.hpp"

namespace {

using namespace supertwist::mavlink;

void BM_PackParseSetpoint(benchmark::State& state) {
  SigningConfig key;
  key.key.fill(0x5A);
  Sender sender(245, 191);
  Parser parser;
  if (state.range(0) == 1) {
    sender.enable_signing(key);
    parser.enable_signing(key);
  }
  SetAttitudeTarget sp;
  sp.type_mask = kAttitudeTargetIgnoreAttitude;
  sp.target_system = 1;
  sp.target_component = 1;
  std::uint64_t frames = 0;
  for (auto _ : state) {
    sp.time_boot_ms += 5;
    sp.thrust = 0.4f + 1e-6f * static_cast<float>(sp.time_boot_ms % 1000);
    frames += parser.feed(sender.pack(sp), [](const Frame& f) { benchmark::DoNotOptimize(f.seq); });
  }
  if (frames != static_cast<std::uint64_t>(state.iterations())) state.SkipWithError("frame lost");
}
BENCHMARK(BM_PackParseSetpoint)->Arg(0)->Arg(1);

}  // namespace
