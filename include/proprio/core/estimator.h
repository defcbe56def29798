// External joint torque estimators behind one interface.
//
// Convention (De Luca & Mattone 2005; Haddadin et al. 2017): M(q)q̈ + C(q,q̇)q̇ + g(q) = τ + τ_ext,
// τ the measured joint torque, τ_ext = Jᵀ(p) F the torque of a force F that the environment
// exerts on the robot at p. The paper (Popov & Klimchik 2019, eq. 3) uses the opposite sign;
// the detector compares |τ_ext| with thresholds, so detection is the same either way.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "proprio/core/dynamics.h"
#include "proprio/core/filters.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/sample.h"

namespace proprio {

enum class EstimatorKind { kDirect, kMomentum, kRobot };

/// @param name "direct", "momentum" or "robot"
/// @return that estimator kind
/// @throws proprio::Error naming `name` on anything else
EstimatorKind parseEstimatorKind(std::string_view name);
/// @param kind an estimator kind
/// @return its name, as parseEstimatorKind reads it
const char* toString(EstimatorKind kind);

struct EstimatorOptions {
  /// Cut-off of the filtered difference that gives q̇ from q when a sample has no dq, Hz.
  double velocity_cutoff_hz = 25.0;
  /// Direct method: cut-off of the filtered derivative of q̇ (q̈), and of the rest of the
  /// torque balance so that both sides carry the same lag, Hz.
  double acceleration_cutoff_hz = 15.0;
  /// Momentum observer gain K_O (the same on every joint), 1/s: its first-order time constant
  /// is 1/K_O. Keep K_O·dt well below 1.
  double observer_gain = 40.0;
};

/// An external-torque estimator: τ_ext from one sample at a time (makeEstimator).
class TorqueEstimator {
 public:
  virtual ~TorqueEstimator() = default;
  /// Consumes one sample already checked by checkSample() and with t increasing.
  /// Allocation-free, exception-free.
  /// @param s the sample
  /// @param[out] tau_ext the external torque estimate, N·m
  /// @return kOk, kWarmingUp (output not yet meaningful) or kMissingEstimate
  virtual Status update(const Sample& s, JointVector& tau_ext) = 0;
  /// Forgets all history (e.g. a new trajectory or a restarted publisher).
  virtual void reset() = 0;
  /// @return which estimator this is
  virtual EstimatorKind kind() const = 0;
};

/// Checks an EstimatorOptions (makeEstimator calls it): each cut-off and the observer gain in
/// (0, 1e5].
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const EstimatorOptions& options);

/// Builds an estimator for the model (allocates; call once, outside the control loop).
/// @param kind which estimator
/// @param model the robot
/// @param options cut-offs and the observer gain
/// @return the estimator
std::unique_ptr<TorqueEstimator> makeEstimator(EstimatorKind kind, const RobotModel& model,
                                               const EstimatorOptions& options = {});

/// q̇ for the estimators: the sample's own dq, or a filtered difference of q when it has none.
class VelocitySource {
 public:
  explicit VelocitySource(double cutoff_hz) : derivative_(cutoff_hz) {}
  void reset() {
    derivative_.reset();
    have_prev_t_ = false;
  }
  /// @param s the sample
  /// @param[out] dq_out its velocity, rad/s (the sample's dq, or derived from q)
  /// @return false while the derived velocity is not yet available
  bool step(const Sample& s, JointVector& dq_out);

 private:
  FilteredDerivative derivative_;
  double prev_t_ = 0.0;
  bool have_prev_t_ = false;
};

/// τ_ext = M(q) q̈_f + LPF(C q̇ + g − τ): paper eq. 1–3 with q̈ from a causal filtered derivative.
class DirectEstimator final : public TorqueEstimator {
 public:
  /// @param model the robot
  /// @param options the velocity and acceleration cut-offs
  DirectEstimator(const RobotModel& model, const EstimatorOptions& options);
  /// @copydoc TorqueEstimator::update
  Status update(const Sample& s, JointVector& tau_ext) override;
  void reset() override;
  /// @copydoc TorqueEstimator::kind
  EstimatorKind kind() const override { return EstimatorKind::kDirect; }

 private:
  Dynamics dyn_;
  VelocitySource velocity_;
  FilteredDerivative acceleration_;
  LowPass balance_;
  JointVector dq_, ddq_, rest_;
  double prev_t_ = 0.0;
  bool have_prev_ = false;
};

/// Generalized-momentum observer: r = K_O (p − ∫(τ + Cᵀq̇ − g + r) dt − p(0)), p = M q̇.
class MomentumObserver final : public TorqueEstimator {
 public:
  /// @param model the robot
  /// @param options the observer gain and the velocity cut-off
  MomentumObserver(const RobotModel& model, const EstimatorOptions& options);
  /// @copydoc TorqueEstimator::update
  Status update(const Sample& s, JointVector& tau_ext) override;
  void reset() override;
  /// @copydoc TorqueEstimator::kind
  EstimatorKind kind() const override { return EstimatorKind::kMomentum; }

 private:
  Dynamics dyn_;
  VelocitySource velocity_;
  double gain_;
  JointVector dq_, p_, p0_, integral_, r_, mdot_dq_, beta_, beta_prev_;
  double prev_t_ = 0.0;
  bool started_ = false;
};

/// Pass-through of the robot's own estimate, turned into proprio's sign convention.
class RobotEstimate final : public TorqueEstimator {
 public:
  /// @param model the robot (its robot_estimate_sign)
  explicit RobotEstimate(const RobotModel& model) : sign_(model.defaults().robot_estimate_sign) {}
  /// @copydoc TorqueEstimator::update
  Status update(const Sample& s, JointVector& tau_ext) override;
  void reset() override {}
  /// @copydoc TorqueEstimator::kind
  EstimatorKind kind() const override { return EstimatorKind::kRobot; }

 private:
  double sign_;
};

}  // namespace proprio
