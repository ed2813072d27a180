// Fuzz target: the ULog reader (ulog::read, ulog::summarize) on arbitrary bytes, and the flight
// `replay` reads from them (learn::load_ulog, learn::replay).
//
// Properties: no memory error or UB (ASan, UBSan); the only exception a malformed log raises is
// ParseError, and its message names the file and an offset inside it; a log that reads says it
// read no more than it was given, all of it unless it is truncated, and gives a warning exactly
// when it is truncated; every scalar leaf of every data message decodes (inside the message's
// bytes) and two reads see the same data. A log that reads is either refused as a flight
// (learn::DataError, naming the file) or replayed, every sample in time order of arrival within
// its topic being the log's business, not ours: the replay only must not crash, and its hover
// thrust, when it has one, is finite.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "supertwist/learn/replay.hpp"
#include "supertwist/ulog/ulog.hpp"

namespace {

using namespace supertwist::ulog;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_ulog_parser: property violated: %s\n", what);
  std::abort();
}

struct Decoder : Visitor {
  std::uint64_t data = 0;
  double sum = 0;
  std::size_t text = 0;
  void on_data(const DataView& d) override {
    ++data;
    sum += static_cast<double>(d.timestamp() & 0xff);
    for (const auto& leaf : d.format().leaves) {
      if (leaf.offset + leaf.count * base_size(leaf.type) > d.bytes().size()) {
        fail("leaf past the end of its message");
      }
      if (leaf.count == 1) {
        const double v = d.number(leaf);
        sum += v == v ? 0.0 : 1.0;  // NaN is a valid payload; only count it
      } else {
        text += d.text(leaf).size();
      }
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  Decoder a;
  ReadResult r;
  try {
    std::istringstream in(bytes);
    r = read(in, "fuzz.ulg", a);
  } catch (const ParseError& e) {
    const std::string what = e.what();
    if (what.rfind("fuzz.ulg: offset ", 0) != 0) fail("error message without file and offset");
    if (e.offset() > size) fail("error offset past the end of the input");
    return 0;
  }
  if (r.bytes_read > size) fail("read more than the input");
  if (!r.truncated && r.bytes_read != size) fail("untruncated log not read to its end");
  if (r.truncated == r.warning.empty()) fail("warning without truncation or the reverse");
  std::istringstream again(bytes);
  const auto s = summarize(again, "fuzz.ulg");
  std::uint64_t data_messages = 0;
  for (const auto& t : s.topics) data_messages += t.messages;
  if (data_messages != a.data || s.result.messages != r.messages) fail("second read differs");

  // The flight in it, as `replay` reads it.
  try {
    std::istringstream flight(bytes);
    const supertwist::learn::FlightData d = supertwist::learn::load_ulog(flight, "fuzz.ulg");
    supertwist::learn::ReplayOptions o;
    o.max_airborne_s = 60.0;  // a minute of flight per input keeps the fuzzer fast
    const supertwist::learn::ReplayResult rr = supertwist::learn::replay(d, o);
    if (!std::isfinite(rr.estimate.median)) fail("a replay without a finite hover thrust");
  } catch (const supertwist::learn::DataError& e) {
    if (std::string(e.what()).rfind("fuzz.ulg: ", 0) != 0) fail("refusal without the file's name");
  }
  return 0;
}
