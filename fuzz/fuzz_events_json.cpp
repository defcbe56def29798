// The events and results writers: any event (NaN, Inf, huge ids, odd strings) and any row give
// text that parses as JSON with the contract's keys (the events file `proprio report` reads back
// is fuzz_report_events'). Input: raw bytes taken as the event's numbers and texts.
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "proprio/core/results.h"
#include "proprio/localization/events_json.h"

namespace {
struct Bytes {
  const std::uint8_t* p;
  std::size_t n;
  double number() {
    double v = 0.0;
    if (n >= sizeof v) {
      std::memcpy(&v, p, sizeof v);
      p += sizeof v;
      n -= sizeof v;
    }
    return v;
  }
  int integer() {
    std::int32_t v = 0;
    if (n >= sizeof v) {
      std::memcpy(&v, p, sizeof v);
      p += sizeof v;
      n -= sizeof v;
    }
    return v;
  }
  std::string text() {
    const std::size_t len = n ? p[0] % 16 : 0;
    std::string s;
    if (n > len) {
      s.assign(reinterpret_cast<const char*>(p + 1), len);
      p += len + 1;
      n -= len + 1;
    }
    return s;
  }
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Bytes b{data, size};
  proprio::Event e;
  e.id = b.integer();
  e.t_start = b.number();
  e.t_end = b.number();
  e.link = b.integer();
  e.peak_ratio = b.number();
  e.peak_tau_ext = proprio::JointVector::Zero(7);
  for (int j = 0; j < 7; ++j) e.peak_tau_ext[j] = b.number();
  const std::string method = b.text(), estimator = b.text();
  const std::string line = proprio::eventToJson(e, 7, method, estimator, b.number(), b.number());
  const nlohmann::json j = nlohmann::json::parse(line);  // throws (a crash here) if invalid
  for (const char* key : {"t_start", "t_end", "link", "point", "force", "duration", "method"})
    if (!j.contains(key)) __builtin_trap();
  proprio::ResultRow row{"detection", method, estimator, b.number(), b.number(), b.text(), 3, ""};
  std::ostringstream os;
  proprio::writeResults(os, {row});
  if (!nlohmann::json::parse(os.str()).contains("rows")) __builtin_trap();
  return 0;
}
