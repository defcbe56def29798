// The per-message work both nodes share: a joint-state message through LiveInput and the
// CollisionPipeline, the robot's own external torque into LiveInput, the model-fit check over the
// first seconds, and each kind of refused input said once. A node only copies message fields in
// and the pipeline's output out.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "node_settings.h"
#include "proprio/core/live_input.h"
#include "proprio/core/model_fit.h"
#include "proprio/pipeline/pipeline.h"

namespace proprio::ros_common {

class NodeRunner {
 public:
  /// Where warnings go (the node's log), without the "proprio: " prefix.
  using Warn = std::function<void(const std::string&)>;
  /// @param model the robot
  /// @param settings the node's parameters (its pipeline, input and model-fit window)
  /// @param warn the node's warning log
  /// @throws proprio::Error from the pipeline's construction (a bad model set, calibration)
  NodeRunner(const RobotModel& model, const NodeSettings& settings, Warn warn);
  /// Judges the model fit on what came, if it has not yet.
  ~NodeRunner();
  NodeRunner(const NodeRunner&) = delete;
  NodeRunner& operator=(const NodeRunner&) = delete;

  /// One joint-state message.
  /// @param t its stamp, s
  /// @param names its joint names (empty: model order)
  /// @param position rad
  /// @param velocity rad/s (may be empty)
  /// @param effort the measured joint torque, N m
  /// @return the pipeline's output for its sample, or null when the message was refused or the
  ///   sample rejected (each cause said once)
  const PipelineOutput* jointState(double t, const std::vector<std::string>& names,
                                   const std::vector<double>& position,
                                   const std::vector<double>& velocity,
                                   const std::vector<double>& effort);
  /// The robot's own external-torque estimate.
  /// @param t its stamp, s
  /// @param names its joint names (empty: model order)
  /// @param effort N m
  void externalTorque(double t, const std::vector<std::string>& names,
                      const std::vector<double>& effort);

  /// Judges whether the model fits the samples so far, once (said when it does not).
  void judgeModelFit();

  CollisionPipeline& pipeline() { return *pipeline_; }
  const LiveInput& input() const { return *input_; }

 private:
  void logIssue(const LiveVerdict& v, const char* topic);
  std::unique_ptr<LiveInput> input_;
  std::unique_ptr<CollisionPipeline> pipeline_;
  std::unique_ptr<ModelFitCheck> fit_;  // null once judged
  double fit_window_s_, fit_start_ = 0.0;
  Warn warn_;
  std::array<bool, 8> status_logged_{};
};

}  // namespace proprio::ros_common
