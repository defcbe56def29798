// Model-error calibration from contact-free motion. The external-torque estimate of a real arm
// carries the error of its dynamic model: masses, centres of mass and inertias a few percent
// off, a tool or hand the model lacks, joint torque sensor offsets. Without contact the estimate
// should be zero, so contact-free motion measures that error. Rigid-body dynamics are linear in
// each link's inertial parameters — mass m_k, first moment h_k = m_k c_k and inertia I_k about
// the link frame's origin, all in the link frame — so the error of the estimate is linear in
// their corrections δπ:
//
//   g(q)     = Σ_k m_k J_v,kᵀ γ + J_ω,kᵀ ((R_k h_k) × γ),                 γ = (0, 0, 9.81) m/s²
//   M(q) q̇   = Σ_k J_v,kᵀ (m_k v_k − h_W × ω_k) + J_ω,kᵀ (h_W × v_k + I_W ω_k),
//
// with J_v,k, J_ω,k the Jacobians of link k's frame origin, v_k, ω_k its velocity, R_k its
// orientation, h_W = R_k h_k, I_W = R_k I_k R_kᵀ. A calibration holds δπ and a constant offset
// per joint, fitted by (ridge) least squares so that the corrected estimate vanishes on
// contact-free samples; the monitor then applies it to every sample (MonitorOptions::calibration).
// For the momentum observer the correction is itself a momentum observer of the correction model
// (momentum δM q̇, gravity δg, offsets; run with the same gain and integration), so the inertial
// error is corrected without q̈; the velocity-squared terms of δπ (δCᵀq̇) are left out. For the
// other estimators only gravity and offsets are corrected. Only combinations of δπ are
// identifiable (e.g. a mass at joint k's axis is also a first moment of link k − 1): the ridge
// keeps the rest at zero, and the correction, not δπ itself, is what the fit guarantees.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "proprio/core/dynamics.h"
#include "proprio/core/estimator.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/sample.h"

namespace proprio {

struct OfflineOptions;

/// Corrections of the nominal model, fitted for one robot and one estimator.
struct Calibration {
  std::string robot;  ///< the model name it was fitted for
  int joints = 0;
  std::string estimator;  ///< the estimate it was fitted on ("momentum", "direct", "robot")
  /// Momentum estimator: the correction includes the momentum terms δM(q) q̇ (else gravity and
  /// offsets only, still through the observer's filter).
  bool inertial = true;
  /// The momentum terms use q̇ through a first-order low-pass of this cut-off, Hz: with the raw
  /// q̇ the fit would shrink δM to cancel the velocity noise that K_O M q̇ carries into the
  /// estimate (an errors-in-variables bias; measured as transients at contact release).
  double velocity_cutoff_hz = 5.0;
  /// θ: per link k = 1..n, δm_k (kg), δh_k (kg·m, 3), δI_k (kg·m²: xx, xy, xz, yy, yz, zz about
  /// the link origin), all in the link frame; then one offset per joint (N·m). Empty: none.
  Eigen::VectorXd parameters;
  /// What the fit saw: samples used and the RMS of τ_ext per joint before and after, on the
  /// fitting samples and on the held-out ones (by trajectory), N·m.
  long samples = 0, holdout_samples = 0;
  Eigen::VectorXd rms_before, rms_after, holdout_rms_before, holdout_rms_after;
  std::vector<std::string> data;  ///< the recordings it was fitted on

  /// @return whether it holds no correction (the default)
  bool empty() const { return parameters.size() == 0; }
  static constexpr int kPerLink = 10;
  /// @param dof the robot's number of joints n
  /// @return the length of θ: kPerLink per link and one offset per joint
  static int parameterCount(int dof) { return (kPerLink + 1) * dof; }
  /// @param link the link, 1..n
  /// @return δm of that link, kg
  double massCorrection(int link) const { return parameters[kPerLink * (link - 1)]; }
  /// @param link the link, 1..n
  /// @return δh of that link in its frame, kg·m
  Eigen::Vector3d firstMomentCorrection(int link) const {
    return parameters.segment<3>(kPerLink * (link - 1) + 1);
  }
  /// @param link the link, 1..n
  /// @return δI of that link about its origin, in its frame, kg·m²
  Eigen::Matrix3d inertiaCorrection(int link) const;
  /// @param joint the joint, 1..n
  /// @return its torque offset, N·m
  double offset(int joint) const { return parameters[kPerLink * joints + joint - 1]; }

  /// @return the calibration file's text (docs/guide/formats.md)
  std::string toJson() const;
  /// Parses a calibration file's text.
  /// @param text the JSON text
  /// @param where what errors name (the file)
  /// @param model the robot it must have been fitted for
  /// @return the calibration
  /// @throws proprio::Error naming `where` on malformed text or a calibration for another robot
  static Calibration fromJson(const std::string& text, const std::string& where,
                              const RobotModel& model);
  /// Reads a calibration file (proprio calibrate --out).
  /// @param path the file
  /// @param model the robot it must have been fitted for
  /// @return the calibration
  /// @throws proprio::Error naming the file when it cannot be read or does not fit (fromJson)
  static Calibration load(const std::string& path, const RobotModel& model);
  /// Writes to a temporary file then renames it: nothing half-written.
  /// @param path the file to write
  /// @throws proprio::Error naming the file when it cannot be written
  void save(const std::string& path) const;
};

/// The correction model: its regressors and the per-sample correction. Constructed once per
/// stream; regressor(), update() and apply() are allocation-free.
class CalibrationModel {
 public:
  /// Allocates its workspaces (the only allocation).
  /// @param model the robot (held as a shared handle)
  /// @param options the estimator's options (gain, velocity cut-off) the correction runs with
  CalibrationModel(const RobotModel& model, const EstimatorOptions& options = {});
  ~CalibrationModel();
  /// The columns of the correction model at (q, q̇): the momentum δM(q) q̇ = A θ, and
  /// β = B θ = −(δg(q) + offsets).
  /// @param q joint positions, rad
  /// @param dq joint velocities, rad/s
  /// @param[out] A n × P (P = parameterCount), already sized
  /// @param[out] B n × P, already sized
  void regressor(const JointVector& q, const JointVector& dq, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B);
  /// Adds the correction after the estimator of kind `kind` wrote `tau_ext` for sample s (status
  /// kOk or kWarmingUp). The momentum kind runs the correction observer (its state starts with
  /// the estimator's and is reset with reset()); the others add −B θ.
  /// @param calibration the fitted θ
  /// @param kind the estimator that wrote tau_ext
  /// @param s the sample
  /// @param[in,out] tau_ext the estimate, corrected in place
  void apply(const Calibration& calibration, EstimatorKind kind, const Sample& s,
             JointVector& tau_ext);
  /// Forgets the correction observer's state; the next sample starts it afresh.
  void reset();
  /// The q̇ of the momentum terms for sample s: the estimator's velocity (the sample's dq, or
  /// derived from q) low-passed at `cutoff_hz`. apply() uses it, and the fit calls it so that
  /// both see the same numbers.
  /// @param s the sample
  /// @param cutoff_hz the low-pass cut-off, Hz
  /// @param[out] dq the velocity, rad/s
  /// @return false while it is not yet available
  bool momentumVelocity(const Sample& s, double cutoff_hz, JointVector& dq);
  /// θ of the nominal model itself (its masses, first moments, inertias; zero offsets): A θ is
  /// M(q) q̇ and −B θ is g(q).
  /// @return that θ (parameterCount entries)
  Eigen::VectorXd nominalParameters() const;

 private:
  RobotModel model_;  // a shared handle: the caller's model may be a temporary
  EstimatorOptions options_;
  Dynamics dyn_;
  VelocitySource velocity_;
  LowPass smooth_;  // q̇ of the momentum terms
  double smooth_t_ = 0.0, smooth_cutoff_ = 0.0;
  PointJacobian Jv_, Jw_;
  JointVector dq_, p_, p0_, beta_, beta_prev_, integral_, r_;
  bool started_ = false;
  double prev_t_ = 0.0;
};

}  // namespace proprio
