#include "option_ranges.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <string>

#include "proprio/core/detector.h"
#include "proprio/core/error.h"
#include "proprio/core/estimator.h"
#include "proprio/core/reaction.h"
#include "proprio/localization/contact_tracker.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/localization/localization.h"
#include "proprio/localization/several_contacts.h"
#include "proprio/sim/simulator.h"
#include "proprio/sim/synthetic.h"
#include "proprio/train/calibration_fit.h"

namespace proprio::cli {

namespace {

// A library option's rule: the value put into its options struct (every other field at its
// default), then the library's own checkOptions, which refuses it with the field's name, its
// rule and the value. The ranges are the library's: nothing here repeats them.
using Rule = std::function<void(double)>;

JointVector one(double v) { return JointVector::Constant(1, v); }
// An int field's value: out of range (and NaN) below any rule's lower bound or above its upper.
int whole(double v) { return std::isfinite(v) ? static_cast<int>(std::clamp(v, -1.0, 1e9)) : -1; }

// The library's check of one options struct (the event localizer's with one joint's threshold).
template <class Options>
void checkOne(const Options& o) {
  checkOptions(o);
}
void checkOne(const EventLocalizerOptions& o) { checkOptions(o, one(1.0), 1); }

// The rule of a field of Options, which `set` puts the value into.
template <class Options, class Set>
Rule rule(Set set) {
  return [set](double v) {
    Options o;
    set(o, v);
    checkOne(o);
  };
}

// Every numeric option of a library struct, by "--flag" or, where subcommands bind one flag to
// different structs, "subcommand --flag". Options whose rule depends on another option (a
// simulation's output and physics rates, the synthetic pushes' force range) are left to the
// library's check when the command starts, before anything is written.
const std::map<std::string, Rule>& rules() {
  static const std::map<std::string, Rule> kRules = {
      {"--thresholds", rule<DetectorOptions>([](auto& d, double v) { d.thresholds = one(v); })},
      {"--collision-thresholds",
       rule<DetectorOptions>([](auto& d, double v) { d.collision_thresholds = one(v); })},
      {"--release-ratio", rule<DetectorOptions>([](auto& d, double v) { d.release_ratio = v; })},
      {"--collision-ratio",
       rule<DetectorOptions>([](auto& d, double v) { d.collision_ratio = v; })},
      {"--min-duration", rule<DetectorOptions>([](auto& d, double v) { d.min_duration_s = v; })},
      {"--release-hold", rule<DetectorOptions>([](auto& d, double v) { d.release_hold_s = v; })},
      {"--continuous-after",
       rule<DetectorOptions>([](auto& d, double v) { d.continuous_after_s = v; })},
      {"--announce-evidence",
       rule<DetectorOptions>([](auto& d, double v) { d.announce_evidence_s = v; })},
      {"--adaptive-multiple",
       rule<DetectorOptions>([](auto& d, double v) { d.adaptive.multiple = v; })},
      {"--adaptive-floor",
       rule<DetectorOptions>([](auto& d, double v) { d.adaptive.floor_fraction = v; })},
      {"--adaptive-warmup",
       rule<DetectorOptions>([](auto& d, double v) { d.adaptive.warmup_s = v; })},
      {"--adaptive-speed-factor",
       rule<DetectorOptions>([](auto& d, double v) { d.adaptive.speed_factor = v; })},
      {"--observer-gain", rule<EstimatorOptions>([](auto& e, double v) { e.observer_gain = v; })},
      {"--acc-cutoff",
       rule<EstimatorOptions>([](auto& e, double v) { e.acceleration_cutoff_hz = v; })},
      {"--vel-cutoff", rule<EstimatorOptions>([](auto& e, double v) { e.velocity_cutoff_hz = v; })},
      // localize's times are in ms.
      {"--average",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.average_s = v / 1000.0; })},
      {"--baseline",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.baseline.window_s = v / 1000.0; })},
      {"--baseline-gap",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.baseline.gap_s = v / 1000.0; })},
      {"--rise-window",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.rise.window_s = v / 1000.0; })},
      {"--hard-rise",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.rise.hard_below_s = v / 1000.0; })},
      {"--track-temperature",
       rule<ContactTrackerOptions>([](auto& t, double v) { t.temperature = v; })},
      {"--track-set-mass",
       rule<ContactTrackerOptions>([](auto& t, double v) { t.link_set_mass = v; })},
      {"--track-temperature-rate",
       rule<ContactTrackerOptions>([](auto& t, double v) { t.temperature_rate = v; })},
      {"--track-friction", rule<ContactTrackerOptions>([](auto& t, double v) { t.friction = v; })},
      {"--track-occam", rule<ContactTrackerOptions>([](auto& t, double v) { t.occam_nats = v; })},
      {"--max-contacts",
       rule<SeveralContactsOptions>([](auto& s, double v) { s.max_contacts = whole(v); })},
      {"--several-rate",
       rule<SeveralContactsOptions>([](auto& s, double v) { s.max_chi2_rate = v; })},
      {"--relative-noise",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.localizer.noise.relative = v; })},
      {"--relative-noise-held-out",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.localizer.noise.relative = v; })},
      {"--link-temperature", rule<EventLocalizerOptions>([](auto& e, double v) {
         e.localizer.link_choice.temperature = v;
       })},
      {"--link-set-mass", rule<EventLocalizerOptions>([](auto& e, double v) {
         e.localizer.link_choice.link_set_mass = v;
       })},
      {"--force-scale", rule<EventLocalizerOptions>(
                            [](auto& e, double v) { e.localizer.surface.force_scale_n = v; })},
      {"--tangential-penalty", rule<EventLocalizerOptions>([](auto& e, double v) {
         e.localizer.surface.tangential_penalty = v;
       })},
      {"--distal-floor", rule<EventLocalizerOptions>([](auto& e, double v) {
         e.localizer.link_choice.distal_floor_nm = v;
       })},
      {"--link-tolerance", rule<EventLocalizerOptions>(
                               [](auto& e, double v) { e.localizer.link_choice.tolerance = v; })},
      {"--posterior-temperature", rule<EventLocalizerOptions>([](auto& e, double v) {
         e.localizer.surface.posterior_temperature = v;
       })},
      {"--min-joint-noise",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.localizer.noise.min_joint_nm = v; })},
      {"--joint-noise",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.localizer.noise.joint_nm = one(v); })},
      {"--friction",
       rule<EventLocalizerOptions>([](auto& e, double v) { e.localizer.surface.friction = v; })},
      {"--recover-speed", rule<ReactionOptions>([](auto& r, double v) { r.recover_speed = v; })},
      {"--reflex-retreat", rule<ReactionOptions>([](auto& r, double v) { r.reflex_rad = v; })},
      {"--reflex-time", rule<ReactionOptions>([](auto& r, double v) { r.reflex_s = v; })},
      {"--hold", rule<ReactionOptions>([](auto& r, double v) { r.hold_s = v; })},
      {"simulate --duration", rule<SimulationOptions>([](auto& s, double v) { s.duration_s = v; })},
      {"react-eval --duration",
       rule<SimulationOptions>([](auto& s, double v) { s.duration_s = v; })},
      {"synth --duration", rule<SyntheticOptions>([](auto& s, double v) { s.duration_s = v; })},
      {"demo --duration", rule<SyntheticOptions>([](auto& s, double v) { s.duration_s = v; })},
      {"synth --rate", rule<SyntheticOptions>([](auto& s, double v) { s.rate_hz = v; })},
      {"demo --rate", rule<SyntheticOptions>([](auto& s, double v) { s.rate_hz = v; })},
      {"--stiffness", rule<SimulationOptions>([](auto& s, double v) { s.stiffness = v; })},
      {"--torque-noise", rule<SimulationOptions>([](auto& s, double v) { s.torque_noise = v; })},
      {"--mass-error", rule<SimulationOptions>([](auto& s, double v) { s.mass_error = v; })},
      {"--com-error", rule<SimulationOptions>([](auto& s, double v) { s.com_error_m = v; })},
      {"--payload", rule<SimulationOptions>([](auto& s, double v) { s.payload_kg = v; })},
      {"calibrate --skip-after",
       rule<CalibrationOptions>([](auto& c, double v) { c.skip_after_s = v; })},
      {"--holdout", rule<CalibrationOptions>([](auto& c, double v) { c.holdout_share = v; })},
      {"--ridge", rule<CalibrationOptions>([](auto& c, double v) { c.ridge = v; })},
      {"--trim-rounds",
       rule<CalibrationOptions>([](auto& c, double v) { c.trim_rounds = whole(v); })},
  };
  return kRules;
}

struct Range {
  double lo, hi;
  bool lo_open = false;  // (lo, hi] instead of [lo, hi]
};

// The options of the CLI alone (no library struct holds them).
const std::map<std::string, Range>& cliRanges() {
  static const std::map<std::string, Range> kRanges = {
      {"--trace-digits", {1.0, 17.0}}, {"--max-points", {2.0, 1e7}},
      {"--skip-after", {0.0, 1e4}},                                  // thresholds, false-alarms
      {"--margin", {0.0, 1e3, true}},  {"--block", {0.01, 3600.0}},  // false-alarms
      {"--several", {0.0, 600.0}},                                   // simulate --preset paper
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

// The text as a finite number, else why not.
bool finiteNumber(const std::string& text, double& v, std::string& why) {
  const char* begin = text.c_str();
  char* end = nullptr;
  v = std::strtod(begin, &end);
  if (end == begin || *end != '\0') {
    why = "'" + text + "' is not a number";
    return false;
  }
  if (!std::isfinite(v)) {
    why = "'" + text + "' is not a finite number";
    return false;
  }
  return true;
}

// The rule as the library words it, for --help: what follows "must be " in its refusal of NaN.
std::string ruleText(const Rule& rule) {
  try {
    rule(std::numeric_limits<double>::quiet_NaN());
  } catch (const Error& e) {
    const std::string what = e.what();
    const size_t from = what.find("must be ");
    const size_t to = what.rfind(", got");
    if (from != std::string::npos && to != std::string::npos && to > from + 8)
      return what.substr(from + 8, to - from - 8);
  }
  return "";
}

// Flags given in ms whose struct field is in s: their refusal says so, --help shows no rule.
bool inMilliseconds(const std::string& flag) {
  for (const char* f :
       {"--average", "--baseline", "--baseline-gap", "--rise-window", "--hard-rise"})
    if (flag == f) return true;
  return false;
}

CLI::Validator ruleCheck(const Rule& rule, bool ms) {
  return CLI::Validator(
      [rule, ms](std::string& text) -> std::string {
        double v = 0.0;
        std::string why;
        if (!finiteNumber(text, v, why)) return why;
        try {
          rule(v);
        } catch (const Error& e) {
          return "'" + text + "': " + e.what() + (ms ? " (the field in s, the option in ms)" : "");
        }
        return "";
      },
      ms ? "" : ruleText(rule));
}

CLI::Validator rangeCheck(const Range& r) {
  const std::string desc = std::string(r.lo_open ? "(" : "[") + fmt(r.lo) + ", " + fmt(r.hi) + "]";
  return CLI::Validator(
      [r, desc](std::string& text) -> std::string {
        double v = 0.0;
        std::string why;
        if (!finiteNumber(text, v, why)) return why;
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
  const std::string sub = app.get_name();
  for (CLI::Option* o : app.get_options()) {
    if (o->get_lnames().empty()) continue;
    const std::string flag = "--" + o->get_lnames().front();
    const auto specific = rules().find(sub + " " + flag);
    const auto generic = rules().find(flag);
    if (specific != rules().end())
      o->check(ruleCheck(specific->second, inMilliseconds(flag)));
    else if (generic != rules().end())
      o->check(ruleCheck(generic->second, inMilliseconds(flag)));
    else if (const auto r = cliRanges().find(flag); r != cliRanges().end())
      o->check(rangeCheck(r->second));
    for (const char* seed : kSeeds)
      if (flag == seed) o->check(seedCheck());
  }
  for (CLI::App* s : app.get_subcommands({})) addTo(*s);
}

}  // namespace

void addRangeChecks(CLI::App& app) { addTo(app); }

}  // namespace proprio::cli
