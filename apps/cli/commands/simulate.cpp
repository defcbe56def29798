// proprio simulate: labelled recordings from the MuJoCo simulation.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "closed_loop.h"
#include "commands.h"
#include "common.h"
#include "proprio/core/monitor.h"
#include "proprio/core/parallel.h"
#include "proprio/core/reaction.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/sim/paper_preset.h"
#include "proprio/sim/simulator.h"

namespace proprio::cli {
namespace fs = std::filesystem;
namespace {

struct SimulateArgs {
  std::string robot = "iiwa14";
  std::string scenario = "mixed";
  std::string preset;        // "paper": the paper-sized corpus
  double several_min = 0.0;  // --preset paper: minutes each of two_push and post_push
  std::string out;
  double duration_s = 60.0;
  unsigned long seed = 1;
  double rate_hz = 1000.0;
  bool rate_given = false;  // the preset writes 100 Hz (the paper's rate) unless --rate is given
  double physics_rate_hz = 1000.0;
  bool no_velocity = false;
  double stiffness = 200.0;
  double torque_noise = 0.05;
  double mass_error = 0.03;
  double com_error_m = 0.003;
  double payload_kg = 0.0;
  unsigned long robot_seed = 0;
  bool randomize = false;      // draw the robot, sensors, controller and contacts per recording
  std::string react = "none";  // closed loop: the reaction strategy (reaction.h)
};

// One recording: `o` as given, or with --randomize drawn from its seed (what was drawn goes into
// meta.json's "randomization").
Recording simulateOne(const RobotModel& model, const SimulateArgs& a, SimulationOptions o) {
  std::unique_ptr<ClosedLoop> loop;
  if (a.react != "none") {
    ReactionOptions r;
    r.strategy = parseReactionStrategy(a.react);
    MonitorOptions m;
    m.detector = reactionDetectorOptions();
    loop = std::make_unique<ClosedLoop>(model, r, m);
    loop->attach(o);
  }
  if (!a.randomize) {
    Recording rec = simulate(model, a.robot, o);
    if (loop) rec.meta.notes = "closed loop: reaction '" + a.react + "' (proprio simulate --react)";
    return rec;
  }
  Randomization drawn;
  const SimulationOptions r = randomize(o, o.seed, &drawn);
  Recording rec = simulate(model, a.robot, r);
  rec.meta.randomization = drawn;
  return rec;
}

int runSimulate(const SimulateArgs& a) {
  const RobotModel model = loadRobot(a.robot);
  SimulationOptions base;
  base.output_rate_hz = a.rate_hz;
  base.physics_rate_hz = a.physics_rate_hz;
  base.with_velocity = !a.no_velocity;
  base.stiffness = a.stiffness;
  base.torque_noise = a.torque_noise;
  base.mass_error = a.mass_error;
  base.com_error_m = a.com_error_m;
  base.payload_kg = a.payload_kg;
  base.robot_seed = a.robot_seed;
  if (a.preset.empty()) {
    checkSampleCount(a.duration_s, a.rate_hz);
    SimulationOptions o = base;
    o.scenario = a.scenario;
    o.duration_s = a.duration_s;
    o.seed = a.seed;
    Progress p("simulating " + a.scenario);
    o.progress = p.callback();
    const Recording rec = simulateOne(model, a, o);
    p.done();
    rec.save(a.out);
    int events = 0;
    for (const auto& t : rec.truth) events = std::max(events, t.event);
    std::cerr << "simulate: wrote " << a.out << " (" << a.scenario << ", " << rec.samples.size()
              << " samples, " << events << " contact events)\n";
    return 0;
  }
  // The paper's corpus (paperPreset), its parts run on every core.
  struct Part {
    std::string scenario, dir;
    double seconds;
    unsigned long seed;
    long long first_traj;
  };
  if (!a.rate_given) base.output_rate_hz = 100.0;  // the paper's rate
  std::vector<Part> parts;
  for (const PresetPart& p : paperPreset(a.seed, a.several_min))
    parts.push_back({p.scenario, (fs::path(a.out) / p.name).string(), p.duration_s,
                     static_cast<unsigned long>(p.seed), p.first_traj_id});
  fs::create_directories(a.out);
  size_t done = 0;
  std::mutex io;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  parallelFor(parts.size(), [&](size_t i) {
    const Part& part = parts[i];
    SimulationOptions o = base;
    o.scenario = part.scenario;
    o.duration_s = part.seconds;
    o.seed = part.seed;
    o.first_traj_id = part.first_traj;
    const Recording rec = simulateOne(model, a, o);
    rec.save(part.dir);
    std::lock_guard<std::mutex> lock(io);
    ++done;
    std::cerr << (tty ? "\r" : "") << "simulate: " << done << "/" << parts.size() << " " << part.dir
              << (tty ? "          " : "\n");
  });
  if (tty) std::cerr << "\n";
  std::cerr << "simulate: wrote the paper preset, " << parts.size() << " recordings under " << a.out
            << "\n";
  return 0;
}

}  // namespace

void addSimulate(CLI::App& app, Commands& commands) {
  auto sim = std::make_shared<SimulateArgs>();
  auto* c_sim = app.add_subcommand(
      "simulate",
      "Simulate the robot (MuJoCo) with labelled collisions of one kind and write a recording; "
      "with --preset paper, the paper-sized corpus of six kinds (103 min) as recordings under "
      "--out, on every core.");
  c_sim->add_option("--out", sim->out, "Output recording directory (or corpus directory)")
      ->required();
  c_sim
      ->add_option("--scenario", sim->scenario,
                   "free, hard_static, hard_dynamic, soft_dynamic, clamp, static_load, mixed, "
                   "guided, force_push (a force at a body-fixed point, no obstacle), touch (a "
                   "person's touch on the arm holding its pose: a body-fixed point, the force's "
                   "direction wandering), two_push (two force pushes on two links at once, both "
                   "labelled), post_push (a link held against a post while another is pushed, "
                   "both labelled)")
      ->capture_default_str();
  c_sim->add_option("--preset", sim->preset, "paper: the paper's six kinds with its durations")
      ->check(CLI::IsMember({"paper"}));
  c_sim
      ->add_option("--several", sim->several_min,
                   "--preset paper: also this many minutes each of two_push and post_push (two "
                   "contacts at once), after the six kinds (whose seeds do not move)")
      ->needs("--preset")
      ->capture_default_str();
  c_sim->add_option("--duration", sim->duration_s, "Seconds")->capture_default_str();
  c_sim->add_option("--seed", sim->seed, "Random seed (the same seed gives identical files)")
      ->capture_default_str();
  c_sim->add_option("--robot", sim->robot, "Robot model: built-in name or .xml/.urdf path")
      ->capture_default_str();
  c_sim
      ->add_option("--rate", sim->rate_hz,
                   "Output rate, Hz (divides the physics rate; the paper preset: 100 unless given)")
      ->capture_default_str();
  c_sim
      ->add_option("--physics-rate", sim->physics_rate_hz,
                   "Physics rate, Hz (a step is divided where the impedance law needs it)")
      ->capture_default_str();
  c_sim->add_flag("--no-velocity", sim->no_velocity, "Leave dq empty (as FRI gives none)");
  c_sim->add_option("--stiffness", sim->stiffness, "Joint impedance stiffness, N*m/rad")
      ->capture_default_str();
  c_sim->add_option("--torque-noise", sim->torque_noise, "Torque sensor noise, N*m (std)")
      ->capture_default_str();
  c_sim
      ->add_option("--mass-error", sim->mass_error,
                   "Model error: link masses scaled by 1 + U(-e, e)")
      ->capture_default_str();
  c_sim
      ->add_option("--com-error", sim->com_error_m,
                   "Model error: centres of mass moved by U(-e, e) m per axis")
      ->capture_default_str();
  c_sim->add_option("--payload", sim->payload_kg, "Unmodelled payload at the flange, kg")
      ->capture_default_str();
  c_sim
      ->add_option("--robot-seed", sim->robot_seed,
                   "Seed of the simulated robot's model error and sensor offsets")
      ->capture_default_str();
  c_sim->add_flag("--randomize", sim->randomize,
                  "Per recording, draw from its seed the robot (model error, payload, a robot of "
                  "its own), its sensors, its controller and the contacts (stiffness, speeds, "
                  "forces) over wide ranges (docs/design/simulator.md; written to meta.json's "
                  "randomization), in place of the options above");
  c_sim
      ->add_option("--react", sim->react,
                   "Closed loop: the monitor detects on the simulated stream and this reaction "
                   "strategy's command drives the controller (none, stop, reflex, compliance, "
                   "admittance; docs/design/reaction.md)")
      ->capture_default_str();
  commands.push_back({c_sim, [sim, c_sim] {
                        sim->rate_given = c_sim->count("--rate") > 0;
                        return runSimulate(*sim);
                      }});
}

}  // namespace proprio::cli
