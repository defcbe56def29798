// The closed loop of `simulate --react`, `demo --react` and `react-eval`, and what its contacts
// did to the robot.
#pragma once

#include <cmath>
#include <iosfwd>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "proprio/core/recording.h"
#include "proprio/pipeline/pipeline.h"
#include "proprio/sim/simulator.h"

namespace proprio::cli {

// The closed loop of `simulate --react` and `react-eval`: the pipeline (monitor, reaction and,
// with classes, the robot's shipped learned models and, where they give no hardness, the
// event's rise) runs on every output sample, and the reaction's command drives the simulated
// controller.
struct ClosedLoop {
  CollisionPipeline pipeline;
  std::vector<char> active;      // per sample: a reaction command was sent after it
  std::vector<char> started;     // per sample: a reaction started here
  std::vector<char> detected;    // per sample: an event was announced here
  std::vector<char> intended;    // per sample: in an event the learned models called intended
  std::vector<int> event;        // per sample: the monitor's event over it (0: none)
  std::map<int, char> hardness;  // per event id: 'h' or 's' once classified
  int intended_event = 0;
  double last_start = NAN;
  ClosedLoop(const RobotModel& model, const ReactionOptions& r, const MonitorOptions& m = {},
             bool classify = false);
  /// Sets o.react to run this loop on every output sample of the simulation.
  void attach(SimulationOptions& o);
};

// One true contact of a closed-loop run, as react-eval measures it.
struct ContactOutcome {
  double peak_n = 0.0, impulse_ns = 0.0, duration_s = 0.0;
  double latency_ms = NAN;  // contact onset to the reaction it started (or its detection)
  double residual = NAN;    // largest |F| from 100 ms after that on, over the peak
  bool during = false;      // it began while a reaction was already on (no latency of its own)
  bool untouched = true;    // no reaction command was on at any of its samples
  bool intended = false;    // the learned models called the event over it intended
  char hardness = 0;        // the class of the first event over it: 'h', 's' (0: none)
};

struct ReactRow {
  std::string scenario, strategy;
  std::vector<ContactOutcome> contacts;
  double minutes = 0.0;
  int false_starts = 0;
};

/// The true contacts of a closed-loop run with a force (without_reaction: latency to the
/// detection instead of the reaction).
std::vector<ContactOutcome> contactOutcomes(const Recording& rec, const ClosedLoop& loop,
                                            bool without_reaction);
/// The q-quantile of the non-NaN values (NaN when none).
double quantileOf(std::vector<double> v, double q);
/// Reactions (or, without one, detections) that started with no true contact on and none in
/// the 0.3 s before: false alarms of the closed loop.
int falseStarts(const Recording& rec, const std::vector<char>& started);
/// A row's figures, by name, in the table's order.
std::vector<std::pair<const char*, double>> reactionFigures(const ReactRow& r);
/// What the contacts of a closed-loop run did to the robot, one paragraph (demo --react).
void printDemoReaction(std::ostream& os, const Recording& rec, const ClosedLoop& loop,
                       const std::string& strategy);

}  // namespace proprio::cli
