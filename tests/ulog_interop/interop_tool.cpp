// The supertwist side of the ULog interoperability test (tests/ulog_interop/README.md): reads one
// log with supertwist::ulog and prints, as JSON on stdout, what interop.cjs compares with
// @foxglove/ulog: header, per topic instance the number of messages and the sum of every numeric
// leaf over them (in file order), the final value of every parameter and default parameter, the
// info values and the number of logged strings.
//   ulog_interop_tool FILE
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <string>

#include "supertwist/ulog/ulog.hpp"

namespace {

using namespace supertwist::ulog;

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x",
                    static_cast<unsigned>(static_cast<unsigned char>(c)));
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string number(double v) {
  if (std::isnan(v)) return "\"nan\"";
  if (std::isinf(v)) return v > 0 ? "\"inf\"" : "\"-inf\"";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

struct Topic {
  std::uint64_t count = 0;
  std::map<std::string, double> sums;
};

struct Sums : Visitor {
  std::map<std::string, Topic> topics;
  std::map<std::uint16_t, std::string> keys;
  void on_subscription(const Subscription& s) override {
    const auto key = s.name + "/" + std::to_string(s.multi_id);
    keys[s.msg_id] = key;
    topics[key];
  }
  void on_data(const DataView& d) override {
    Topic& t = topics[keys.at(d.subscription().msg_id)];
    ++t.count;
    for (const auto& leaf : d.format().leaves) {
      if (leaf.type == BaseType::Char && leaf.count > 1) continue;
      t.sums[leaf.path] += d.number(leaf);
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: ulog_interop_tool FILE\n";
    return 2;
  }
  try {
    Sums sums;
    const auto r = read(argv[1], sums);
    const auto s = summarize(argv[1]);
    std::ostringstream o;
    o << "{\"version\":" << int(s.header.version) << ",\"timestamp\":\"" << s.header.timestamp
      << "\",\"truncated\":" << (r.truncated ? "true" : "false")
      << ",\"logs\":" << s.log_messages.size() << ",\"topics\":{";
    bool first = true;
    for (const auto& [key, t] : sums.topics) {
      o << (first ? "" : ",") << quoted(key) << ":{\"count\":" << t.count << ",\"sums\":{";
      first = false;
      bool f2 = true;
      for (const auto& [path, v] : t.sums) {
        o << (f2 ? "" : ",") << quoted(path) << ":" << number(v);
        f2 = false;
      }
      o << "}}";
    }
    o << "},\"parameters\":{";
    std::map<std::string, double> params;
    for (const auto& p : s.parameters) params[p.name] = p.value.number();
    first = true;
    for (const auto& [name, v] : params) {
      o << (first ? "" : ",") << quoted(name) << ":" << number(v);
      first = false;
    }
    o << "},\"defaults\":{";
    std::map<std::string, double> defaults;
    for (const auto& p : s.default_parameters) defaults[p.name] = p.value.number();
    first = true;
    for (const auto& [name, v] : defaults) {
      o << (first ? "" : ",") << quoted(name) << ":" << number(v);
      first = false;
    }
    o << "},\"info\":{";
    first = true;
    for (const auto& i : s.infos) {
      o << (first ? "" : ",") << quoted(i.name) << ":"
        << (i.value.base == BaseType::Char ? quoted(i.value.text())
            : i.value.count == 1           ? number(i.value.number())
                                           : "null");
      first = false;
    }
    o << "}}\n";
    std::cout << o.str();
  } catch (const std::exception& e) {
    std::cerr << "ulog_interop_tool: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
