// The CLI's commands: thin wiring of the core library to files and terminals.
#pragma once

#include <string>
#include <vector>

#include "proprio/detector.h"
#include "proprio/estimator.h"
#include "proprio/localization.h"
#include "proprio/reaction.h"

namespace proprio::cli {

struct CommonDetectOptions {
  std::string estimator = "momentum";
  std::vector<double> thresholds;  // empty: the robot's defaults
  // The library's defaults (one place: DetectorOptions, EstimatorOptions).
  double release_ratio = DetectorOptions{}.release_ratio;
  double min_duration_s = DetectorOptions{}.min_duration_s;
  double release_hold_s = DetectorOptions{}.release_hold_s;
  double continuous_after_s = DetectorOptions{}.continuous_after_s;
  double observer_gain = EstimatorOptions{}.observer_gain;
  double acceleration_cutoff_hz = EstimatorOptions{}.acceleration_cutoff_hz;
  double velocity_cutoff_hz = EstimatorOptions{}.velocity_cutoff_hz;
  std::string calibration;        // a calibration file (proprio calibrate); empty: none
  std::string adaptive = "auto";  // adaptive thresholds: auto (the robot's default), on, off
  double adaptive_multiple = AdaptiveThresholdOptions{}.multiple;
  double adaptive_floor_fraction = AdaptiveThresholdOptions{}.floor_fraction;
  double collision_ratio = DetectorOptions{}.collision_ratio;  // two levels when above 1
  std::vector<double> collision_thresholds;                    // empty: collision_ratio's
};

struct DetectArgs {
  std::string data;
  std::string robot;  // override meta.json's robot
  std::string events_file;
  std::string trace_file;
  int trace_digits = 5;  // significant digits of tau_ext in the trace
  bool json = false;
  CommonDetectOptions common;
};

// The built-in synthetic sequence, as demo and synth take it.
struct SequenceArgs {
  std::string robot = "iiwa14";
  double duration_s = 60.0;
  double rate_hz = 1000.0;
  unsigned long seed = 1;
  bool no_velocity = false;
  double force_min = 15.0, force_max = 80.0;
};

struct DemoArgs {
  SequenceArgs sequence;
  CommonDetectOptions common;
  std::string report = "demo-report.html";  // the HTML report written at the end; "": none
  // Closed loop: the reaction strategy (reaction.h; "none": the closed loop without a reaction,
  // for comparison); "": the open loop.
  std::string react;
};

struct ReportArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string events_file;
  std::string models_dir;  // "": the robot's shipped set; "none": no classes
  std::string out;
  std::string title = "proprio report";
  int max_points = 4000;
  CommonDetectOptions common;
};

struct SynthArgs {
  SequenceArgs sequence;
  std::string out;
};

struct SimulateArgs {
  std::string robot = "iiwa14";
  std::string scenario = "mixed";
  std::string preset;  // "paper": the paper-sized corpus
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

struct ReactEvalArgs {
  std::string robot = "iiwa14";
  std::vector<std::string> scenarios = {"hard_static", "hard_dynamic"};
  std::vector<std::string> strategies = {"none", "stop", "reflex", "compliance", "admittance"};
  double duration_s = 120.0;
  unsigned long seed = 1;
  bool json = false;
  ReactionOptions reaction;
  std::vector<std::string> policy;  // rules replacing the default policy (reaction.h)
  bool classes = false;             // the robot's shipped learned models classify each event
  CommonDetectOptions common;       // the monitor's detector and estimator
  ReactEvalArgs() { common.min_duration_s = reactionDetectorOptions().min_duration_s; }
};

struct LocalizeArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string method = "surface";  // paper, surface, both
  std::string events_file;
  bool json = false;
  bool track = false;
  double friction = LocalizerOptions{}.friction;
  double tangential_penalty = LocalizerOptions{}.tangential_penalty;
  double distal_floor_nm = LocalizerOptions{}.distal_floor_nm;
  double link_tolerance = LocalizerOptions{}.link_tolerance;
  double posterior_temperature = LocalizerOptions{}.posterior_temperature;
  double min_joint_noise = LocalizerOptions{}.min_joint_noise_nm;
  std::vector<double> joint_noise;  // LocalizerOptions::joint_noise_nm; empty: the default
  bool oracle_torque = false;       // localize from the labels' exact J(p)^T F (a diagnostic bound)
  double average_ms = 20.0;         // tau_ext averaged over +-this around the torque peak
  // The mean tau_ext over baseline_ms before an event, ending baseline_gap_ms before its start,
  // is subtracted.
  double baseline_ms = 1000.0 * TorqueBaseline{}.window_s;
  double baseline_gap_ms = 1000.0 * TorqueBaseline{}.gap_s;
  double relative_noise = LocalizerOptions{}.relative_noise;
  double link_temperature = LocalizerOptions{}.link_temperature;
  bool calibrate_held_out = false;  // each recording with a calibration fitted on the others
  CommonDetectOptions common;
};

struct LearnArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string out;     // train
  std::string models;  // evaluate
  unsigned long seed = 1;
  bool json = false;
  bool compress = false;               // train: NAME.yml.gz
  bool all_test = false;               // evaluate: every sample is test data
  bool validation = false;             // evaluate: the validation split instead of the test split
  std::string estimator = "momentum";  // train: the tau_ext the features come from
  std::string calibration;             // train: applied and stored; evaluate: overrides the set's
};

struct ThresholdArgs {
  std::vector<std::string> data;
  std::string robot;
  double skip_after_s = 0.3;
  double margin = 1.0;
  CommonDetectOptions common;
};

struct CalibrateArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string out;
  double skip_after_s = 0.3;
  double holdout_share = 0.2;
  double ridge = 1e-6;
  int trim_rounds = 3;
  bool no_inertial = false;
  bool json = false;
  CommonDetectOptions common;
};

int runDetect(const DetectArgs& a);
int runCalibrate(const CalibrateArgs& a);
int runThresholds(const ThresholdArgs& a);
int runSimulate(const SimulateArgs& a);
int runValidate(const std::vector<std::string>& dirs);

struct ImportBagArgs {
  std::string bag, out, robot;
  std::string joint_states_topic;  // "": the bag's proprio metadata, else /joint_states
  std::string external_torque_topic;
  std::vector<std::string> joint_names;
};
struct ExportBagArgs {
  std::string data, out;
  std::string joint_states_topic = "/joint_states";
  std::string external_torque_topic = "/external_torque";
  std::vector<std::string> joint_names;
};
// Built with ROS 1 only (bag_commands.cpp).
int runImportBag(const ImportBagArgs& a);
int runExportBag(const ExportBagArgs& a);
int runSummary(const std::vector<std::string>& dirs);
int runLocalize(const LocalizeArgs& a);
int runTrain(const LearnArgs& a);
int runEvaluate(const LearnArgs& a);
int runDemo(const DemoArgs& a);
int runReport(const ReportArgs& a);
int runReactEval(const ReactEvalArgs& a);
int runSynth(const SynthArgs& a);
int runInfo(const std::string& robot);

}  // namespace proprio::cli
