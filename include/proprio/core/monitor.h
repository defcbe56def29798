// The streaming API: one object per robot, constructed once, update() per sample in the
// control loop. Checks the sample, estimates τ_ext and runs the detector. update() does not
// allocate, throw or do I/O.
#pragma once

#include <memory>
#include <optional>

#include "proprio/core/calibration.h"
#include "proprio/core/detector.h"
#include "proprio/core/estimator.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/sample.h"

namespace proprio {

/// A load fixed to the last link that the model lacks: a grasped object, a tool, a hand.
struct Payload {
  double mass_kg = 0.0;
  /// Its centre of mass in the last link's frame, m.
  Eigen::Vector3d com_m = Eigen::Vector3d::Zero();
  /// Its inertia about its centre of mass, in the last link's frame, kg·m² (zero: a point mass).
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  /// A point mass at the model's flange (RobotModel::flangeInLastLink).
  /// @param model the robot
  /// @param mass_kg the mass, kg
  /// @return the payload
  static Payload atFlange(const RobotModel& model, double mass_kg);
};

struct MonitorOptions {
  EstimatorKind estimator = EstimatorKind::kMomentum;
  EstimatorOptions estimator_options;
  /// Thresholds default to the model's (RobotDefaults) when left empty.
  DetectorOptions detector;
  /// Model-error correction added to every estimate (calibration.h); empty: none. It must have
  /// been fitted for this robot and this estimator.
  Calibration calibration;
  /// A sample more than this after the previous accepted one is a time jump (Status::kTimeJump):
  /// rejected, and taken as a restart (reset, then accepted) only when the next sample
  /// continues from it within this step; a single corrupt stamp is thus dropped, s.
  double max_time_step_s = 1.0;
  /// Samples whose fields exceed these are rejected as kImplausible; empty (the default): the
  /// model's SampleLimits::of(model).
  SampleLimits limits;
  /// A load on the last link the model lacks, corrected for from the start (added to the
  /// calibration's correction, through the same model: calibration.h). Set it, to 0 kg if need
  /// be, for CollisionMonitor::setPayload to change it at run time without an allocation.
  std::optional<Payload> payload;
};

/// The gain of the lag the monitor's τ_ext carries (rise.h's RiseOptions::observer_gain): the
/// momentum observer's K; 0 for the direct estimate and for the robot's own (whose filter
/// proprio does not know).
/// @param options the monitor's options (estimator and observer gain)
/// @return K, 1/s, or 0
double observerLagGain(const MonitorOptions& options);

/// The detector options with the model's default thresholds filled in where none are given.
/// @param model the robot whose RobotDefaults fill the gaps
/// @param d the options as given
/// @return d with the model's thresholds where none were given, and adaptive thresholds on
///   where the model's default has them
/// @throws proprio::Error if the thresholds' count is not the model's dof
DetectorOptions withModelDefaults(const RobotModel& model, DetectorOptions d);
/// The adaptive thresholds' floor per joint: AdaptiveThresholdOptions::floor_nm, else
/// floor_fraction × the model's torque limit (the fixed threshold where it has none).
/// @param model the robot (its torque limits and default thresholds)
/// @param d the detector options (d.adaptive)
/// @return the floor per joint, N·m
JointVector adaptiveFloor(const RobotModel& model, const DetectorOptions& d);

struct MonitorOutput {
  Status status = Status::kOk;  ///< anything but kOk/kWarmingUp: the sample was rejected
  JointVector tau_ext;          ///< N·m, proprio's convention (estimator.h)
  DetectionState detection;
  const Event* event = nullptr;  ///< the event that started/ended here or is ongoing, else null
  /// The thresholds the detector compared with (the adaptive ones once ready), N·m.
  const JointVector* thresholds = nullptr;
  /// With adaptive thresholds: the quiet mean subtracted before detection (zeros before it is
  /// ready or without remove_offset); null without adaptive thresholds.
  const JointVector* offset = nullptr;
};

class CollisionMonitor {
 public:
  /// Allocates everything it will need.
  /// @param model the robot (held as a shared handle: a temporary is safe)
  /// @param options estimator, detector, calibration and sample checks
  /// @throws proprio::Error on options that do not fit the model (threshold counts, a
  ///   calibration for another robot or estimator, non-positive gains, a payload that is not
  ///   finite or of negative mass)
  CollisionMonitor(const RobotModel& model, const MonitorOptions& options = {});
  /// One control cycle: checks the sample, estimates τ_ext and runs the detector. Does not
  /// allocate, throw or do I/O; a rejected sample leaves the state as it was.
  /// @param sample the sample of this cycle (q, dq, τ, optionally τ_ext_robot)
  /// @return the status, τ_ext, the detection state and the event; valid until the next call
  const MonitorOutput& update(const Sample& sample);
  /// Forgets history (estimator and detector); the next sample starts afresh.
  void reset();
  /// Whether a reaction moves the arm off its plan (call after each Reaction::update with
  /// its command's mode != kNominal; ClosedLoop and the ROS node do). While one does, and for
  /// AdaptiveThresholdOptions::warmup_s after, the adaptive thresholds learn nothing and none
  /// is below the fixed one: they were learned on the plan's motion, and a reaction's retreat
  /// and recovery move the arm otherwise (on a light arm, over them: false reactions in
  /// cascade). Nothing without adaptive thresholds. Does not allocate, throw or do I/O.
  /// @param on a reaction's command is on after the last sample
  void setReacting(bool on);
  /// A new load on the last link from the next sample on (a grasp, a release, a tool change):
  /// the correction of the model becomes the calibration's plus this payload's, and the
  /// estimator and detector start afresh on it (reset(): the adaptive thresholds keep what they
  /// learned), so the change is not taken for a collision. Does not throw or do I/O; allocates
  /// nothing when the monitor was built with a calibration or MonitorOptions::payload set (else
  /// it builds the correction model once).
  /// @param payload the load now on the last link (mass 0: none)
  /// @return false, changing nothing, for a payload that is not finite or of negative mass
  bool setPayload(const Payload& payload);
  /// @return the robot this monitor was built for
  const RobotModel& model() const { return model_; }
  /// @return the options it runs with (thresholds filled in from the model)
  const MonitorOptions& options() const { return options_; }

 private:
  RobotModel model_;  // a shared handle: the caller's model may be a temporary
  MonitorOptions options_;
  std::unique_ptr<TorqueEstimator> estimator_;
  std::unique_ptr<CalibrationModel> calibration_;  // null without a calibration or payload
  ThresholdDetector detector_;
  std::unique_ptr<AdaptiveThresholds> adaptive_;  // null unless options.detector.adaptive
  JointVector residual_, zero_offset_;
  // The arm's speed for the adaptive thresholds (AdaptiveThresholdOptions::speed_factor).
  VelocitySource speed_source_;
  JointVector speed_dq_;
  double speed_ = 0.0;
  void updateSpeed(const Sample& sample);
  // The sample's own checks and the time: a status, the state untouched unless kOk.
  Status admit(const Sample& sample);
  void endSettled();

  MonitorOutput out_;
  SampleLimits limits_;
  double prev_t_ = 0.0;
  bool have_prev_ = false;
  double jump_t_ = 0.0;  // the stamp a time jump went to, awaiting the next sample
  bool jump_pending_ = false;
  // What calibration_ applies: the calibration plus the payload (on the heap, beside the model
  // that applies it: the per-sample state stays as compact as without one).
  std::unique_ptr<Calibration> correction_;
  void correctFor(const Payload& payload);
};

}  // namespace proprio
