// proprio: collision information from the joint torque sensors of a robot arm.
#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <memory>
#include <vector>

#include "commands.h"
#include "option_ranges.h"
#include "proprio/error.h"

#ifdef PROPRIO_WITH_ROSBAG
#define PROPRIO_BAG_NOTE "."
#else
#define PROPRIO_BAG_NOTE " (needs a build with ROS 1; this one has none)."
#endif

namespace {

void addDetectorOptions(CLI::App* app, proprio::cli::CommonDetectOptions& o) {
  app->add_option("--estimator", o.estimator,
                  "External torque estimator: momentum (generalized-momentum observer), direct "
                  "(paper eq. 1-3 with filtered q''), robot (the recording's tau_ext_robot)")
      ->check(CLI::IsMember({"momentum", "direct", "robot"}))
      ->capture_default_str();
  app->add_option("--thresholds", o.thresholds,
                  "Per-joint thresholds on |tau_ext|, N*m, comma-separated (default: the robot's)")
      ->delimiter(',');
  app->add_option("--collision-ratio", o.collision_ratio,
                  "Two levels: an event is a contact until some |tau_ext,i| exceeds this multiple "
                  "of its threshold, then a collision (what a reaction answers); 1: one level")
      ->capture_default_str();
  app->add_option("--collision-thresholds", o.collision_thresholds,
                  "Two levels: the collision level per joint, N*m, comma-separated (instead of "
                  "--collision-ratio)")
      ->delimiter(',');
  app->add_option("--release-ratio", o.release_ratio,
                  "Hysteresis: an event ends when every |tau_ext,i| < ratio*th_i")
      ->capture_default_str();
  app->add_option("--min-duration", o.min_duration_s,
                  "Seconds over threshold before an event is announced")
      ->capture_default_str();
  app->add_option("--release-hold", o.release_hold_s,
                  "Seconds below the release level before an event ends")
      ->capture_default_str();
  app->add_option("--continuous-after", o.continuous_after_s,
                  "Events longer than this (s) are 'continuous', shorter 'single'")
      ->capture_default_str();
  app->add_option("--observer-gain", o.observer_gain, "Momentum observer gain K_O, 1/s")
      ->capture_default_str();
  app->add_option("--acc-cutoff", o.acceleration_cutoff_hz,
                  "Direct estimator: cut-off of the filtered q'' (Hz)")
      ->capture_default_str();
  app->add_option(
         "--vel-cutoff", o.velocity_cutoff_hz,
         "Cut-off of the filtered difference giving q' from q when a recording has no dq (Hz)")
      ->capture_default_str();
  app->add_option("--calibration", o.calibration,
                  "Model-error calibration to apply to the estimate (a file from proprio "
                  "calibrate, fitted for this robot and estimator)");
  app->add_option("--adaptive", o.adaptive,
                  "Thresholds from the estimate's own noise on its quiet samples, learned while "
                  "running (on), the fixed ones (off), or the robot's default (auto: the Panda "
                  "on, the iiwa 14 off); --thresholds then serve until they are learned")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  app->add_option("--adaptive-multiple", o.adaptive_multiple,
                  "Adaptive thresholds: this multiple of each joint's robust noise sigma")
      ->capture_default_str();
  app->add_option("--adaptive-floor", o.adaptive_floor_fraction,
                  "Adaptive thresholds: no threshold below this fraction of the joint's torque "
                  "limit")
      ->capture_default_str();
}

void addSequenceOptions(CLI::App* app, proprio::cli::SequenceArgs& o, bool with_forces) {
  app->add_option("--robot", o.robot, "Robot model: built-in name or .xml/.urdf path")
      ->capture_default_str();
  app->add_option("--duration", o.duration_s, "Seconds of motion")->capture_default_str();
  app->add_option("--rate", o.rate_hz, "Sample rate, Hz")->capture_default_str();
  app->add_option("--seed", o.seed, "Random seed (the same seed gives the same sequence)")
      ->capture_default_str();
  if (with_forces) {
    app->add_option("--force-min", o.force_min, "Smallest push, N")->capture_default_str();
    app->add_option("--force-max", o.force_max, "Largest push, N")->capture_default_str();
  }
  app->add_flag("--no-velocity", o.no_velocity,
                "Leave dq empty (velocity then comes from filtered differences of q)");
}

// A subcommand and what runs it once parsed (its options live with the closure).
struct Command {
  CLI::App* sub;
  std::function<int()> run;
};
using Commands = std::vector<Command>;

// import-bag / export-bag, or an error where proprio was built without ROS 1.
int runBag(bool import, const proprio::cli::ImportBagArgs& i,
           const proprio::cli::ExportBagArgs& e) {
#ifdef PROPRIO_WITH_ROSBAG
  return import ? proprio::cli::runImportBag(i) : proprio::cli::runExportBag(e);
#else
  (void)import, (void)i, (void)e;
  std::cerr << "proprio: error: this proprio was built without ROS 1 (install the ROS "
               "packages of scripts/install-deps.sh and rebuild)\n";
  return 2;
#endif
}

void addDetect(CLI::App& app, Commands& commands) {
  auto detect = std::make_shared<proprio::cli::DetectArgs>();
  auto* c_detect = app.add_subcommand(
      "detect",
      "Run the threshold detector over a recording. stdout: events as JSON Lines (or, with "
      "--json, the results object); stderr: a summary.");
  c_detect->add_option("--data", detect->data, "Recording directory (meta.json + samples.csv)")
      ->required();
  c_detect->add_option("--robot", detect->robot,
                       "Robot model overriding meta.json's: built-in name or .xml/.urdf path");
  c_detect->add_option("--events", detect->events_file,
                       "Also write the events (JSON Lines) to this file");
  c_detect->add_option("--trace", detect->trace_file,
                       "Write a per-sample CSV: t, tau_ext1..n (N*m), in_collision, link");
  c_detect
      ->add_option("--trace-digits", detect->trace_digits,
                   "Significant digits of tau_ext in --trace (17: exact doubles)")
      ->capture_default_str();
  c_detect->add_flag("--json", detect->json,
                     "stdout carries only the results object (events go to --events FILE)");
  addDetectorOptions(c_detect, detect->common);
  commands.push_back({c_detect, [detect] { return proprio::cli::runDetect(*detect); }});
}

void addLocalize(CLI::App& app, Commands& commands) {
  auto loc = std::make_shared<proprio::cli::LocalizeArgs>();
  auto* c_loc = app.add_subcommand(
      "localize",
      "Detect every contact of one or more recordings and estimate where and how hard it hit "
      "(at each event's torque peak). stdout: the events as JSON Lines with point, force, s and "
      "link; with --json, the results object (point and force errors, link accuracy, time per "
      "estimate; per scenario with several recordings); stderr: a summary.");
  c_loc
      ->add_option("--data", loc->data,
                   "Recording directories; with several, the results per scenario (their "
                   "recordings combined) and over all, and each event tagged with its recording")
      ->required();
  c_loc->add_option("--robot", loc->robot, "Robot model overriding meta.json's");
  c_loc
      ->add_option("--method", loc->method,
                   "surface (proprio's: the collision surface, the force solved in closed form), "
                   "event (surface, fitted over up to 9 samples of each event), paper (the "
                   "skeleton line, DIRECT-L + BOBYQA), both (surface and paper) or all "
                   "(events on stdout from the first)")
      ->check(CLI::IsMember({"paper", "surface", "event", "both", "all"}))
      ->capture_default_str();
  c_loc->add_option("--events", loc->events_file, "Also write the events to this file");
  c_loc->add_flag("--json", loc->json, "stdout carries only the results object");
  c_loc
      ->add_option("--average", loc->average_ms,
                   "Estimate from the mean tau_ext over +-this many ms around the torque peak "
                   "(0: the peak sample alone)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  c_loc
      ->add_option("--baseline", loc->baseline_ms,
                   "Subtract from each event's tau_ext its mean over this many ms before the "
                   "event (the pose's offset: the model's error, not the contact's torque; 0: "
                   "none); the noise per joint is then measured on tau_ext minus that baseline")
      ->capture_default_str();
  c_loc
      ->add_option("--baseline-gap", loc->baseline_gap_ms,
                   "The --baseline window ends this many ms before the event's first sample "
                   "over threshold (the contact's rise comes before it)")
      ->capture_default_str();
  c_loc
      ->add_option("--relative-noise", loc->relative_noise,
                   "Surface method: an error of tau_ext in proportion to each joint's torque "
                   "(0.1 = 10 %), added to the joint noise for the link choice and the point")
      ->capture_default_str();
  c_loc
      ->add_option("--link-temperature", loc->link_temperature,
                   "Surface and event methods: the temperature T of the link probabilities, "
                   "exp(-(chi^2_k - chi^2_min) / 2T) (the events' link_probabilities)")
      ->capture_default_str();
  c_loc
      ->add_option("--tangential-penalty", loc->tangential_penalty,
                   "With --friction: penalty on the tangential force, relative to the Jacobian's "
                   "scale (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c_loc
      ->add_option("--distal-floor", loc->distal_floor_nm,
                   "Surface and event methods: the most distal joint with |tau_ext| above this "
                   "(N*m) bounds the contact's link from below")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c_loc
      ->add_option("--link-tolerance", loc->link_tolerance,
                   "Surface method: choose the most proximal link whose best fit's chi^2 (in "
                   "units of --joint-noise) is within this of the best fit's (0: the best fit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c_loc
      ->add_option("--posterior-temperature", loc->posterior_temperature,
                   "Surface method: report the mean of the chosen link's candidate points "
                   "weighted by exp(-(chi^2 - chi^2_min) / 2T), moved onto the surface (where "
                   "several points fit, their middle is nearer on average; 0: the best fit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c_loc
      ->add_option("--min-joint-noise", loc->min_joint_noise,
                   "Surface method: no joint's noise below this, N*m, however it was measured "
                   "(0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c_loc
      ->add_option("--joint-noise", loc->joint_noise,
                   "Surface method: per joint noise of tau_ext, N*m, comma-separated, for "
                   "--link-tolerance (default: --distal-floor / 2 for every joint)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  c_loc->add_flag("--oracle-torque", loc->oracle_torque,
                  "Diagnostic: detect as usual, but localize from the exact joint torque of the "
                  "labelled contact, J(p)^T F, noise- and model-error-free: what the torques can "
                  "tell at all");
  c_loc->add_flag("--calibrate-held-out", loc->calibrate_held_out,
                  "With several recordings: localize each with a model-error calibration fitted "
                  "on all the others (leave one recording out; as proprio calibrate --holdout "
                  "0), so that no recording is scored with a correction fitted on it");
  c_loc->add_flag("--track", loc->track,
                  "Surface method: also estimate every sample of each contact, warm-started "
                  "(for the time per estimate while a contact lasts)");
  c_loc
      ->add_option("--friction", loc->friction,
                   "Surface method: friction coefficient of the force cone (0: normal force)")
      ->capture_default_str();
  addDetectorOptions(c_loc, loc->common);
  commands.push_back({c_loc, [loc] { return proprio::cli::runLocalize(*loc); }});
}

void addTrain(CLI::App& app, Commands& commands) {
  auto train = std::make_shared<proprio::cli::LearnArgs>();
  auto* c_train = app.add_subcommand(
      "train",
      "Train the learned models on labelled recordings, split by trajectory: detectors "
      "(logistic regression, decision tree, kNN, SVM, MLP; Table 1), link isolation (Table 2), "
      "point (Table 3), hard/soft from the FFT (Fig. 8) and the event classes of Fig. 7; "
      "writes MODELDIR.");
  c_train->add_option("--data", train->data, "Labelled recording directories")->required();
  c_train->add_option("--out", train->out, "Model directory to write")->required();
  c_train->add_option("--robot", train->robot, "Robot model (default: the first recording's)");
  c_train->add_option("--calibration", train->calibration,
                      "Model-error calibration applied to the estimate (from proprio calibrate; "
                      "stored in model.json)");
  c_train->add_option("--seed", train->seed, "Seed of the split by trajectory")
      ->capture_default_str();
  c_train
      ->add_option("--estimator", train->estimator,
                   "The tau_ext the features come from: momentum (proprio's observer) or "
                   "robot (the recordings' tau_ext_robot)")
      ->check(CLI::IsMember({"momentum", "direct", "robot"}))
      ->capture_default_str();
  c_train->add_flag("--compress", train->compress,
                    "Write the models gzip-compressed (NAME.yml.gz), as the shipped defaults");
  commands.push_back({c_train, [train] { return proprio::cli::runTrain(*train); }});
}

void addEvaluate(CLI::App& app, Commands& commands) {
  auto eval = std::make_shared<proprio::cli::LearnArgs>();
  auto* c_eval = app.add_subcommand(
      "evaluate",
      "Evaluate the learned detectors and the threshold method on the test split (by "
      "trajectory): the paper's Table 1 with its numbers beside ours, and event figures.");
  c_eval->add_option("--data", eval->data, "Labelled recording directories")->required();
  c_eval->add_option("--models", eval->models, "Model directory from proprio train")->required();
  c_eval->add_option("--robot", eval->robot, "Robot model (default: the first recording's)");
  c_eval->add_flag("--json", eval->json, "stdout carries only the results object");
  c_eval->add_option("--calibration", eval->calibration,
                     "Model-error calibration for these recordings (default: the one the set was "
                     "trained with, if any)");
  c_eval->add_flag("--all-test", eval->all_test,
                   "Every sample is test data: for recordings the models never saw (real ones)");
  c_eval->add_flag("--validation", eval->validation,
                   "The validation split instead of the test split: to choose between variants "
                   "of the models without looking at the test split");
  commands.push_back({c_eval, [eval] { return proprio::cli::runEvaluate(*eval); }});
}

void addThresholds(CLI::App& app, Commands& commands) {
  auto thr = std::make_shared<proprio::cli::ThresholdArgs>();
  auto* c_thr = app.add_subcommand(
      "thresholds",
      "The paper's rule for thresholds: per joint, the largest |tau_ext| seen without contact, "
      "over labelled recordings; prints it per recording and overall, and margin * overall as "
      "the suggested --thresholds.");
  c_thr->add_option("--data", thr->data, "Labelled recording directories")->required();
  c_thr->add_option("--robot", thr->robot, "Robot model overriding meta.json's");
  c_thr
      ->add_option("--skip-after", thr->skip_after_s,
                   "Seconds after each contact that are not counted (the estimate decays)")
      ->capture_default_str();
  c_thr->add_option("--margin", thr->margin, "Factor applied to the peaks for the suggestion")
      ->capture_default_str();
  addDetectorOptions(c_thr, thr->common);
  commands.push_back({c_thr, [thr] { return proprio::cli::runThresholds(*thr); }});
}

void addCalibrate(CLI::App& app, Commands& commands) {
  auto cal = std::make_shared<proprio::cli::CalibrateArgs>();
  auto* c_cal = app.add_subcommand(
      "calibrate",
      "Fit the model-error calibration (per link mass, first-moment and inertia corrections, per "
      "joint a torque offset) on contact-free motion, so that the corrected tau_ext vanishes "
      "without "
      "contact; reports the residual before and after on held-out trajectories and writes the "
      "calibration file for --calibration.");
  c_cal
      ->add_option("--data", cal->data,
                   "Recording directories (labelled: the samples without contact; unlabelled: "
                   "every sample, the outliers trimmed)")
      ->required();
  c_cal->add_option("--out", cal->out, "Calibration file to write (JSON)")->required();
  c_cal->add_option("--robot", cal->robot, "Robot model overriding meta.json's");
  c_cal
      ->add_option("--skip-after", cal->skip_after_s,
                   "Seconds after each contact (and after a reset) that are not used")
      ->capture_default_str();
  c_cal
      ->add_option("--holdout", cal->holdout_share,
                   "Share of trajectories held out to report the residual on unseen motion")
      ->check(CLI::Range(0.0, 0.9))
      ->capture_default_str();
  c_cal
      ->add_option("--ridge", cal->ridge,
                   "Ridge weight relative to the mean diagonal of the normal equations")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c_cal
      ->add_option("--trim-rounds", cal->trim_rounds,
                   "Unlabelled recordings: rounds of setting aside outliers (contacts) and "
                   "refitting")
      ->check(CLI::Range(0, 10))
      ->capture_default_str();
  c_cal->add_flag("--no-inertial", cal->no_inertial,
                  "Momentum estimator: correct gravity and offsets only, not the momentum terms");
  c_cal->add_flag("--json", cal->json, "stdout: the calibration file's content");
  addDetectorOptions(c_cal, cal->common);
  c_cal->remove_option(c_cal->get_option("--calibration"));  // the fit starts from the model
  commands.push_back({c_cal, [cal] { return proprio::cli::runCalibrate(*cal); }});
}

void addDemo(CLI::App& app, Commands& commands) {
  auto demo = std::make_shared<proprio::cli::DemoArgs>();
  auto* c_demo = app.add_subcommand(
      "demo",
      "The main job: the simulated iiwa 14 (MuJoCo) moving through mixed hard and soft "
      "collisions, detected online sample by sample as it moves; prints each collision as it is "
      "detected (time, link, peak torque, the truth beside it), then a comparison with the "
      "ground truth.");
  demo->sequence.duration_s = 120.0;
  addSequenceOptions(c_demo, demo->sequence, false);
  addDetectorOptions(c_demo, demo->common);
  c_demo
      ->add_option("--report", demo->report,
                   "Write the HTML report of the run here at its end (\"\": none)")
      ->capture_default_str();
  c_demo
      ->add_option("--react", demo->react,
                   "Closed loop: this reaction strategy's command drives the simulated "
                   "controller (its own monitor announcing after 3 ms); prints what the "
                   "contacts did to the robot (stop, reflex, compliance, admittance; none: the "
                   "same without a reaction, to compare)")
      ->check(CLI::IsMember({"none", "stop", "reflex", "compliance", "admittance"}));
  commands.push_back({c_demo, [demo] { return proprio::cli::runDemo(*demo); }});
}

void addReactEval(CLI::App& app, Commands& commands) {
  auto react = std::make_shared<proprio::cli::ReactEvalArgs>();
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
                    "its start) so that the policy sees its classes");
  addDetectorOptions(c_react, react->common);
  c_react->add_flag("--json", react->json, "stdout carries only the results object");
  commands.push_back({c_react, [react] { return proprio::cli::runReactEval(*react); }});
}

void addReport(CLI::App& app, Commands& commands) {
  auto report = std::make_shared<proprio::cli::ReportArgs>();
  auto* c_report = app.add_subcommand(
      "report",
      "Write one self-contained HTML file (opens offline) about one or more recordings: per "
      "recording tau_ext per joint with its thresholds, the detected events and the ground truth "
      "(zoom, pan); per event link, point and force on a 3-D view of the arm at its torque peak, "
      "its classes and alternatives; summary tables beside the paper's figures.");
  c_report->add_option("--data", report->data, "Recording directories")->required();
  c_report->add_option("--out", report->out, "The HTML file to write")->required();
  c_report->add_option("--robot", report->robot,
                       "Robot model overriding meta.json's: built-in name or .xml/.urdf path");
  c_report->add_option("--events", report->events_file,
                       "Show these events (JSON Lines, e.g. from localize or the ROS node) "
                       "instead of detecting");
  c_report->add_option("--models", report->models_dir,
                       "Learned model set for the events' classes (default: the robot's shipped "
                       "set; none: no classes)");
  c_report->add_option("--title", report->title, "The page's title")->capture_default_str();
  c_report
      ->add_option("--max-points", report->max_points,
                   "Per recording and joint, about this many points of tau_ext (min/max "
                   "of each stretch)")
      ->capture_default_str();
  addDetectorOptions(c_report, report->common);
  commands.push_back({c_report, [report] { return proprio::cli::runReport(*report); }});
}

void addSynth(CLI::App& app, Commands& commands) {
  auto synth = std::make_shared<proprio::cli::SynthArgs>();
  auto* c_synth = app.add_subcommand(
      "synth",
      "Write the built-in synthetic sequence (inverse dynamics of smooth motion with known "
      "pushes, sensor noise, exact ground truth) as a recording.");
  c_synth->add_option("--out", synth->out, "Output recording directory")->required();
  addSequenceOptions(c_synth, synth->sequence, true);
  commands.push_back({c_synth, [synth] { return proprio::cli::runSynth(*synth); }});
}

void addSimulate(CLI::App& app, Commands& commands) {
  auto sim = std::make_shared<proprio::cli::SimulateArgs>();
  auto* c_sim = app.add_subcommand(
      "simulate",
      "Simulate the robot (MuJoCo) with labelled collisions of one kind and write a recording; "
      "with --preset paper, the paper-sized corpus of six kinds (103 min) as recordings under "
      "--out, on every core.");
  c_sim->add_option("--out", sim->out, "Output recording directory (or corpus directory)")
      ->required();
  c_sim
      ->add_option("--scenario", sim->scenario,
                   "free, hard_static, hard_dynamic, soft_dynamic, static_load, mixed, guided, "
                   "force_push (a force at a body-fixed point, no obstacle)")
      ->capture_default_str();
  c_sim->add_option("--preset", sim->preset, "paper: the paper's six kinds with its durations")
      ->check(CLI::IsMember({"paper"}));
  c_sim->add_option("--duration", sim->duration_s, "Seconds")->capture_default_str();
  c_sim->add_option("--seed", sim->seed, "Random seed (the same seed gives identical files)")
      ->capture_default_str();
  c_sim->add_option("--robot", sim->robot, "Robot model: built-in name or .xml/.urdf path")
      ->capture_default_str();
  c_sim
      ->add_option("--rate", sim->rate_hz,
                   "Output rate, Hz (divides the physics rate; the paper preset: 100 unless given)")
      ->capture_default_str();
  c_sim->add_option("--physics-rate", sim->physics_rate_hz, "Physics rate, Hz")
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
                  "forces) over wide ranges (docs/simulator.md; written to meta.json's "
                  "randomization), in place of the options above");
  c_sim
      ->add_option("--react", sim->react,
                   "Closed loop: the monitor detects on the simulated stream and this reaction "
                   "strategy's command drives the controller (none, stop, reflex, compliance, "
                   "admittance; docs/reaction.md)")
      ->capture_default_str();
  commands.push_back({c_sim, [sim, c_sim] {
                        sim->rate_given = c_sim->count("--rate") > 0;
                        return proprio::cli::runSimulate(*sim);
                      }});
}

void addValidate(CLI::App& app, Commands& commands) {
  auto validate_dirs = std::make_shared<std::vector<std::string>>();
  auto* c_val = app.add_subcommand(
      "validate", "Check recordings against the recording format; lists every violation found.");
  c_val->add_option("dirs", *validate_dirs, "Recording directories")->required();
  commands.push_back(
      {c_val, [validate_dirs] { return proprio::cli::runValidate(*validate_dirs); }});
}

void addSummary(CLI::App& app, Commands& commands) {
  auto summary_dirs = std::make_shared<std::vector<std::string>>();
  auto* c_sum = app.add_subcommand(
      "summary",
      "Per-scenario table of labelled recordings: minutes, trajectories, events, events per link, "
      "peak-force range, single/continuous and label counts.");
  c_sum->add_option("dirs", *summary_dirs, "Recording directories")->required();
  commands.push_back({c_sum, [summary_dirs] { return proprio::cli::runSummary(*summary_dirs); }});
}

void addInfo(CLI::App& app, Commands& commands) {
  auto info_robot = std::make_shared<std::string>("iiwa14");
  auto* c_info =
      app.add_subcommand("info", "Print a robot model: joints, limits, skeleton, defaults.");
  c_info->add_option("--robot", *info_robot, "Built-in name or .xml/.urdf path")
      ->capture_default_str();
  commands.push_back({c_info, [info_robot] { return proprio::cli::runInfo(*info_robot); }});
}

void addImportBag(CLI::App& app, Commands& commands) {
  auto ibag = std::make_shared<proprio::cli::ImportBagArgs>();
  auto* c_ibag = app.add_subcommand(
      "import-bag",
      "Convert a ROS 1 bag of sensor_msgs/JointState (position, velocity, effort = joint "
      "torque) into a recording" PROPRIO_BAG_NOTE);
  c_ibag->add_option("bag", ibag->bag, "The .bag file")->required();
  c_ibag->add_option("--out", ibag->out, "Recording directory to write")->required();
  c_ibag->add_option("--joint-states", ibag->joint_states_topic,
                     "JointState topic (default: as the bag's proprio metadata says, else "
                     "/joint_states)");
  c_ibag->add_option("--external-torque", ibag->external_torque_topic,
                     "JointState topic whose effort is the robot's own external-torque estimate "
                     "(becomes tau_ext_robot; default: the metadata's, else none)");
  c_ibag->add_option("--robot", ibag->robot,
                     "Robot model (default: the bag's proprio metadata, else iiwa14)");
  c_ibag
      ->add_option("--joint-names", ibag->joint_names,
                   "Message name of each model joint, comma-separated (default: by name, "
                   "else by trailing number)")
      ->delimiter(',');
  commands.push_back(
      {c_ibag, [ibag] { return runBag(true, *ibag, proprio::cli::ExportBagArgs{}); }});
}

void addExportBag(CLI::App& app, Commands& commands) {
  auto ebag = std::make_shared<proprio::cli::ExportBagArgs>();
  auto* c_ebag = app.add_subcommand(
      "export-bag",
      "Write a recording as a ROS 1 bag of sensor_msgs/JointState (+ external torque) "
      "messages, for rosbag play" PROPRIO_BAG_NOTE);
  c_ebag->add_option("data", ebag->data, "Recording directory")->required();
  c_ebag->add_option("--out", ebag->out, "The .bag file to write")->required();
  c_ebag->add_option("--joint-states", ebag->joint_states_topic, "JointState topic")
      ->capture_default_str();
  c_ebag
      ->add_option("--external-torque", ebag->external_torque_topic,
                   "Topic for tau_ext_robot (as JointState effort), when the recording has it")
      ->capture_default_str();
  c_ebag
      ->add_option("--joint-names", ebag->joint_names,
                   "Joint names in the messages, comma-separated (default: the model's)")
      ->delimiter(',');
  commands.push_back(
      {c_ebag, [ebag] { return runBag(false, proprio::cli::ImportBagArgs{}, *ebag); }});
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "proprio: turns the joint torque sensors of a robot arm into collision information "
      "(detection, link, duration class).\nRecordings, events and results follow the formats "
      "in docs/formats.md."};
  app.require_subcommand(1);

  Commands commands;
  addDetect(app, commands);
  addLocalize(app, commands);
  addTrain(app, commands);
  addEvaluate(app, commands);
  addThresholds(app, commands);
  addCalibrate(app, commands);
  addDemo(app, commands);
  addReactEval(app, commands);
  addReport(app, commands);
  addSynth(app, commands);
  addSimulate(app, commands);
  addValidate(app, commands);
  addSummary(app, commands);
  addInfo(app, commands);
  addImportBag(app, commands);
  addExportBag(app, commands);

  proprio::cli::addRangeChecks(app);
  CLI11_PARSE(app, argc, argv);
  try {
    for (const Command& c : commands)
      if (*c.sub) return c.run();
  } catch (const proprio::Error& e) {
    std::cerr << "proprio: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "proprio: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
