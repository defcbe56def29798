// What the CLI's commands share: the detector option group, the synthetic sequence's options,
// the learning commands' options, checks, progress on a terminal and the common outputs.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include "proprio/core/detector.h"
#include "proprio/core/estimator.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/results.h"
#include "proprio/core/robot_model.h"
#include "proprio/localization/events_json.h"
#include "proprio/sim/synthetic.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/report.h"

namespace proprio::cli {

struct CommonDetectOptions {
  std::string estimator = "momentum";
  std::vector<double> thresholds;  // empty: the robot's defaults
  // The library's defaults (one place: DetectorOptions, EstimatorOptions).
  double release_ratio = DetectorOptions{}.release_ratio;
  double min_duration_s = DetectorOptions{}.min_duration_s;
  double announce_evidence_s = DetectorOptions{}.announce_evidence_s;
  double release_hold_s = DetectorOptions{}.release_hold_s;
  double continuous_after_s = DetectorOptions{}.continuous_after_s;
  double observer_gain = EstimatorOptions{}.observer_gain;
  double acceleration_cutoff_hz = EstimatorOptions{}.acceleration_cutoff_hz;
  double velocity_cutoff_hz = EstimatorOptions{}.velocity_cutoff_hz;
  std::string calibration;        // a calibration file (proprio calibrate); empty: none
  std::string adaptive = "auto";  // adaptive thresholds: auto (the robot's default), on, off
  double adaptive_multiple = AdaptiveThresholdOptions{}.multiple;
  double adaptive_floor_fraction = AdaptiveThresholdOptions{}.floor_fraction;
  double adaptive_warmup_s = AdaptiveThresholdOptions{}.warmup_s;
  double adaptive_speed_factor = AdaptiveThresholdOptions{}.speed_factor;
  double collision_ratio = DetectorOptions{}.collision_ratio;  // two levels when above 1
  std::vector<double> collision_thresholds;                    // empty: collision_ratio's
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

/// The detector and estimator options every detecting command takes.
void addDetectorOptions(CLI::App* app, CommonDetectOptions& o);
/// The synthetic sequence's options (demo, synth); the push forces when with_forces.
void addSequenceOptions(CLI::App* app, SequenceArgs& o, bool with_forces);

/// printf-style formatting of one number.
std::string fmt(const char* f, double v);
/// Refuses filter cut-offs at or above the Nyquist frequency of rate_hz.
void checkCutoffs(const CommonDetectOptions& c, double rate_hz);
/// Refuses a generated sequence of more than 10^7 samples.
void checkSampleCount(double duration_s, double rate_hz);
/// Per-joint values from a flag (empty stays empty: the default); throws naming the flag when
/// their count is not the robot's dof.
JointVector jointValues(const RobotModel& model, const std::vector<double>& v, const char* flag);
/// The offline pipeline's options from the command line's.
OfflineOptions makeOptions(const RobotModel& model, const CommonDetectOptions& c, double rate_hz);

/// Progress on stderr, only when it is a terminal (pipes and logs stay clean).
class Progress {
 public:
  explicit Progress(std::string label);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  std::function<void(double)> callback();
  void done();

 private:
  std::string label_;
  bool tty_;
  bool shown_ = false;
  int last_ = -1;
};

/// Loads a robot model (RobotModel::load) and says on stderr, once per model file in the
/// process, each note of what proprio put in place of the file's own geometry.
/// @param name_or_path a built-in name or a model file's path
/// @return the model
RobotModel loadRobot(const std::string& name_or_path);

Recording loadWithProgress(const std::string& dir);
OfflineResult runWithProgress(const RobotModel& model, const Recording& rec,
                              const OfflineOptions& o, const std::string& label);
/// The HTML report of parts to path (atomically); its path and size to os.
void writeReport(const std::string& path, const std::vector<ReportRecording>& parts,
                 const ReportOptions& options, std::ostream& os);
void printMetrics(std::ostream& os, const DetectionMetrics& m, bool with_link = true);
std::vector<ResultRow> metricRows(const DetectionMetrics& m, double frame_rule_accuracy,
                                  const std::string& method, const std::string& scenario,
                                  bool labelled, double us);
/// The recording's robot (or the override), checked against the recording's joint count.
RobotModel robotFor(const std::string& dir, const Recording& rec,
                    const std::string& override_robot);
/// Refuses --estimator robot on a recording without tau_ext_robot.
void checkEstimatorInputs(const std::string& dir, const Recording& rec,
                          const OfflineOptions& options);
/// Warns on stderr, naming the recording, when the model does not fit its samples
/// (checkModelFit over its first seconds).
void warnIfModelMisfits(const std::string& dir, const Recording& rec, const RobotModel& model,
                        const MonitorOptions& options);
/// Every recording of one command must be of the robot of the first.
void requireOneRobot(const std::vector<std::string>& dirs, const std::string& override_robot);
SyntheticOptions syntheticOptions(const SequenceArgs& a);
/// train's and evaluate's robot: --robot, else the first recording's.
RobotModel learnRobot(const LearnArgs& a);
/// One progress line of the learning commands, to stderr.
void say(const std::string& message);
/// Says which per-sample models the set in dir lacks (evaluate skips them).
void noteAbsentModels(const std::string& dir);

}  // namespace proprio::cli
