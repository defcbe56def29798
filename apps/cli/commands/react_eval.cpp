// proprio react-eval: reaction strategies in closed loop, measured on the contact forces.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "closed_loop.h"
#include "commands.h"
#include "common.h"
#include "proprio/core/offline.h"
#include "proprio/core/parallel.h"
#include "proprio/core/reaction.h"
#include "proprio/core/recording.h"
#include "proprio/core/results.h"
#include "proprio/core/robot_model.h"
#include "proprio/sim/simulator.h"
#include "proprio/train/evaluation.h"

namespace proprio::cli {
namespace {

struct ReactEvalArgs {
  std::string robot = "iiwa14";
  std::vector<std::string> scenarios = {"hard_static", "hard_dynamic"};
  std::vector<std::string> strategies = {"none", "stop", "reflex", "compliance", "admittance"};
  double duration_s = 120.0;
  unsigned long seed = 1;
  bool json = false;
  ReactionOptions reaction;
  std::vector<std::string> policy;  // rules replacing the default policy (reaction.h)
  bool classes = false;             // classify each event (shipped models; else the rise)
  CommonDetectOptions common;       // the monitor's detector and estimator
  ReactEvalArgs() { common.min_duration_s = reactionDetectorOptions().min_duration_s; }
};

// One scenario with one strategy, closed loop: its contacts' outcomes.
void runReaction(const RobotModel& model, const ReactEvalArgs& a, ReactRow& row) {
  SimulationOptions o;
  o.scenario = row.scenario;
  o.duration_s = a.duration_s;
  o.seed = a.seed;
  ReactionOptions r = a.reaction;
  r.strategy = parseReactionStrategy(row.strategy);
  if (!a.policy.empty()) {
    r.policy.clear();
    for (const std::string& rule : a.policy) r.policy.push_back(parseReactionRule(rule));
  }
  const OfflineOptions m = makeOptions(model, a.common, o.output_rate_hz);
  ClosedLoop loop(model, r, m.monitor, a.classes);
  loop.attach(o);
  const Recording rec = simulate(model, a.robot, o);
  // Without a reaction, the detection stands for the reaction's start.
  const bool none = r.strategy == ReactionStrategy::kNone;
  row.contacts = contactOutcomes(rec, loop, none);
  row.minutes = rec.duration() / 60.0;
  row.false_starts = falseStarts(rec, none ? loop.detected : loop.started);
}

// The react-eval table: one row per scenario and strategy, a column per figure.
void printReactionTable(std::ostream& os, const std::vector<ReactRow>& rows) {
  struct Column {
    const char* metric;
    const char* header;
    int precision;
  };
  static const Column kColumns[] = {
      {"contacts", "contacts", 0},
      {"contacts_during_a_reaction", "during", 0},
      {"peak_force_n_median", "peak N", 1},
      {"peak_force_n_max", "max N", 0},
      {"impulse_ns_median", "N*s", 2},
      {"impulse_ns_per_minute", "N*s/min", 1},
      {"latency_ms_median", "lat ms", 1},
      {"latency_ms_p95", "p95 ms", 1},
      {"residual_below_10pct_share", "<10%@100ms", 2},
      {"peak_over_140n", ">140N", 0},
      {"contacts_untouched_share", "untouched", 2},
      {"contacts_classified_hard", "hard", 0},
      {"contacts_classified_soft", "soft", 0},
      {"contacts_classified_intended", "intended", 0},
      {"intended_untouched_share", "untouched", 2},
      {"false_starts", "false", 0},
  };
  os << "scenario      strategy   ";
  const auto width = [](const Column& c) { return std::max<int>(6, std::strlen(c.header)); };
  char cell[64];
  for (const Column& c : kColumns) {
    std::snprintf(cell, sizeof cell, " %*s", width(c), c.header);
    os << cell;
  }
  os << "\n";
  for (const ReactRow& r : rows) {
    const auto f = reactionFigures(r);
    os << r.scenario << std::string(14 - std::min<size_t>(13, r.scenario.size()), ' ') << r.strategy
       << std::string(11 - std::min<size_t>(10, r.strategy.size()), ' ');
    for (const Column& c : kColumns)
      for (const auto& [metric, value] : f)
        if (std::string_view(metric) == c.metric) {
          std::snprintf(cell, sizeof cell, " %*.*f", width(c), c.precision, value);
          os << cell;
        }
    os << "\n";
  }
}

int runReactEval(const ReactEvalArgs& a) {
  const RobotModel model = loadRobot(a.robot);
  std::vector<ReactRow> rows;
  for (const auto& sc : a.scenarios)
    for (const auto& st : a.strategies) {
      parseReactionStrategy(st);  // a bad name fails before any simulation
      rows.push_back({sc, st, {}, 0.0});
    }
  std::atomic<int> done{0};
  parallelFor(rows.size(), [&](size_t i) {
    runReaction(model, a, rows[i]);
    std::cerr << "react-eval: " << ++done << "/" << rows.size() << " " << rows[i].scenario << " "
              << rows[i].strategy << "\n";
  });
  std::ostream& table = a.json ? std::cerr : std::cout;  // --json: stdout holds the results only
  printReactionTable(table, rows);
  std::vector<ResultRow> results;
  for (const ReactRow& r : rows)
    for (const auto& [metric, value] : reactionFigures(r))
      results.push_back({"reaction", r.strategy, metric, value, std::nullopt, r.scenario,
                         static_cast<long>(r.contacts.size()), ""});
  if (a.json) writeResults(std::cout, results);
  return 0;
}

}  // namespace

void addReactEval(CLI::App& app, Commands& commands) {
  auto react = std::make_shared<ReactEvalArgs>();
  auto* c_react = app.add_subcommand(
      "react-eval",
      "Closed loop: simulate each scenario with each reaction strategy (the monitor detecting on "
      "the simulated stream, the reaction's command driving the simulated controller) and print "
      "per strategy the contacts' peak force, force-time integral, duration, the time from "
      "contact onset to the first reaction command, and the force left 100 ms after it.");
  c_react->add_option("--robot", react->robot, "Built-in name or .xml/.urdf path")
      ->capture_default_str();
  c_react->add_option("--scenarios", react->scenarios, "Simulator scenarios")
      ->capture_default_str();
  c_react
      ->add_option("--strategies", react->strategies, "none, stop, reflex, compliance, admittance")
      ->capture_default_str();
  c_react->add_option("--duration", react->duration_s, "Seconds per run")->capture_default_str();
  c_react->add_option("--seed", react->seed, "Simulation seed (the same for every strategy)")
      ->capture_default_str();
  c_react
      ->add_option("--reflex-retreat", react->reaction.reflex_rad,
                   "Reflex: the most loaded joint's retreat, rad")
      ->capture_default_str();
  c_react
      ->add_option("--reflex-time", react->reaction.reflex_s, "Reflex: the retreat's duration, s")
      ->capture_default_str();
  c_react
      ->add_option("--hold", react->reaction.hold_s,
                   "After the event: hold this long before recovering, s")
      ->capture_default_str();
  c_react
      ->add_option("--recover-speed", react->reaction.recover_speed,
                   "Recovery: the largest joint speed of the walk back to the plan, rad/s")
      ->capture_default_str();
  c_react->add_option("--policy", react->policy,
                      "Reaction policy rules MATCH:STRATEGY tried in order on each event's learned "
                      "classes (with --classes), replacing the default 'intent=intended:none'; "
                      "e.g. 'hardness=soft:admittance' '*:reflex'");
  c_react->add_flag("--classes", react->classes,
                    "Classify each event with the robot's shipped learned models (200 ms after "
                    "its start) so that the policy sees its classes; where they give no "
                    "hardness (a robot without a shipped set: all but the iiwa 14), the event's "
                    "rise does (hard under 40 ms)");
  addDetectorOptions(c_react, react->common);
  c_react->add_flag("--json", react->json, "stdout carries only the results object");
  commands.push_back({c_react, [react] { return runReactEval(*react); }});
}

}  // namespace proprio::cli
