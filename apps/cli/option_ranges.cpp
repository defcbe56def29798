#include "option_ranges.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <string>

namespace proprio::cli {

namespace {

struct Range {
  double lo, hi;
  bool lo_open = false;  // (lo, hi] instead of [lo, hi]
};

// Every numeric option by name. Wide enough for any real use, narrow enough that nothing
// downstream divides by zero, allocates without bound or runs forever.
const std::map<std::string, Range>& table() {
  static const std::map<std::string, Range> kRanges = {
      {"--thresholds", {0.0, 1e6, true}},
      {"--release-ratio", {0.0, 1.0, true}},
      {"--collision-ratio", {1.0, 1e6}},
      {"--collision-thresholds", {0.0, 1e6, true}},
      {"--min-duration", {0.0, 3600.0}},
      {"--release-hold", {0.0, 3600.0}},
      {"--continuous-after", {0.0, 1e6, true}},
      {"--observer-gain", {0.0, 1e5, true}},
      {"--acc-cutoff", {0.0, 1e5, true}},
      {"--vel-cutoff", {0.0, 1e5, true}},
      {"--duration", {0.0, 1e6, true}},
      {"--rate", {1.0, 1e5}},
      {"--physics-rate", {10.0, 1e5}},
      {"--force-min", {0.0, 1e4}},
      {"--force-max", {0.0, 1e4, true}},
      {"--average", {0.0, 1000.0}},
      {"--trace-digits", {1.0, 17.0}},
      {"--max-points", {2.0, 1e7}},
      {"--recover-speed", {0.0, 10.0, true}},
      {"--reflex-retreat", {0.0, 1.0}},
      {"--reflex-time", {0.0, 10.0}},
      {"--hold", {0.0, 100.0}},
      {"--baseline", {0.0, 10000.0}},
      {"--adaptive-multiple", {0.0, 1e6, true}},
      {"--adaptive-floor", {0.0, 1.0, true}},
      {"--adaptive-warmup", {0.0, 1e6}},
      {"--adaptive-speed-factor", {0.0, 1e6}},
      {"--baseline-gap", {0.0, 10000.0}},
      {"--relative-noise", {0.0, 10.0}},
      {"--relative-noise-held-out", {0.0, 10.0}},
      {"--link-temperature", {0.0, 1e6, true}},
      {"--force-scale", {0.0, 1e6}},
      {"--tangential-penalty", {0.0, 1e6}},
      {"--distal-floor", {0.0, 1e6}},
      {"--link-tolerance", {0.0, 1e6}},
      {"--posterior-temperature", {0.0, 1e6}},
      {"--min-joint-noise", {0.0, 1e3}},
      {"--joint-noise", {0.0, 1e3, true}},
      {"--friction", {0.0, 10.0}},
      {"--skip-after", {0.0, 1e4}},
      {"--margin", {0.0, 1e3, true}},
      {"--holdout", {0.0, 0.9}},
      {"--ridge", {0.0, 1e6}},
      {"--trim-rounds", {0.0, 100.0}},
      {"--stiffness", {0.0, 1e6, true}},
      {"--torque-noise", {0.0, 1e3}},
      {"--mass-error", {0.0, 0.9}},
      {"--com-error", {0.0, 1.0}},
      {"--payload", {0.0, 1e3}},
  };
  return kRanges;
}

// Seeds: whole numbers that fit the recordings' signed 64-bit "seed".
const char* const kSeeds[] = {"--seed", "--robot-seed"};

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

CLI::Validator rangeCheck(const Range& r) {
  const std::string desc = std::string(r.lo_open ? "(" : "[") + fmt(r.lo) + ", " + fmt(r.hi) + "]";
  return CLI::Validator(
      [r, desc](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        const double v = std::strtod(begin, &end);
        if (end == begin || *end != '\0') return "'" + text + "' is not a number";
        if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
        if (v < r.lo || v > r.hi || (r.lo_open && v == r.lo))
          return "'" + text + "' is outside " + desc;
        return "";
      },
      "in " + desc);
}

CLI::Validator seedCheck() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (ec == std::errc::result_out_of_range ||
            (ec == std::errc() && p == text.data() + text.size() &&
             v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())))
          return "'" + text + "' is larger than 2^63-1";
        if (ec != std::errc() || p != text.data() + text.size())
          return "'" + text + "' is not a whole number >= 0";
        return "";
      },
      "0..2^63-1");
}

void addTo(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    for (const auto& [key, range] : table())
      if (o->check_lname(key.substr(2))) o->check(rangeCheck(range));
    for (const char* seed : kSeeds)
      if (o->check_lname(std::string(seed).substr(2))) o->check(seedCheck());
  }
  for (CLI::App* sub : app.get_subcommands({})) addTo(*sub);
}

}  // namespace

void addRangeChecks(CLI::App& app) { addTo(app); }

}  // namespace proprio::cli
