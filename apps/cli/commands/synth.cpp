// proprio synth: the built-in synthetic sequence as a recording.
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "common.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/sim/synthetic.h"

namespace proprio::cli {
namespace {

struct SynthArgs {
  SequenceArgs sequence;
  std::string out;
};

int runSynth(const SynthArgs& a) {
  checkSampleCount(a.sequence.duration_s, a.sequence.rate_hz);
  const RobotModel model = loadRobot(a.sequence.robot);
  const SyntheticOptions so = syntheticOptions(a.sequence);
  const Recording rec = makeSyntheticRecording(model, a.sequence.robot, so);
  rec.save(a.out);
  int events = 0;
  for (const auto& t : rec.truth) events = std::max(events, t.event);
  std::cerr << "synth: wrote " << a.out << " (" << rec.samples.size() << " samples, " << events
            << " pushes)\n";
  return 0;
}

}  // namespace

void addSynth(CLI::App& app, Commands& commands) {
  auto synth = std::make_shared<SynthArgs>();
  auto* c_synth = app.add_subcommand(
      "synth",
      "Write the built-in synthetic sequence (inverse dynamics of smooth motion with known "
      "pushes, sensor noise, exact ground truth) as a recording.");
  c_synth->add_option("--out", synth->out, "Output recording directory")->required();
  addSequenceOptions(c_synth, synth->sequence, true);
  commands.push_back({c_synth, [synth] { return runSynth(*synth); }});
}

}  // namespace proprio::cli
