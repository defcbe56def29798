// Where a contact is, from its whole history: a posterior over (link, point on the link's
// surface) updated while the contact lasts, the force free at every sample. One sample's torques
// give k equations for a contact on link k; a contact that lasts gives new ones at every sample
// where the force's direction or the arm's pose changes, which is what pins a point down on the
// middle links (docs/design/localization.md, "Contact tracker").
#pragma once

#include <memory>

#include "proprio/core/robot_model.h"
#include "proprio/core/types.h"
#include "proprio/localization/localization.h"

namespace proprio {

/// The contact tracker's settings. The physics it shares with the surface method (force prior,
/// noise floor, relative noise) defaults to LocalizerOptions' values; its friction cone is its
/// own.
struct ContactTrackerOptions {
  /// Candidate points on the collision capsules about this far apart, m; the most probable are
  /// refined on their capsule to 0.5 mm when an estimate is made.
  double grid_spacing_m = 0.015;
  /// The samples are summarised in blocks of this duration (their torques' second moments and
  /// the mean pose); each candidate is scored on every block, s.
  double block_s = 0.04;
  /// The time over which the torque estimate's errors stay correlated (the momentum observer's
  /// 1/K_O, 25 ms): a block of n samples counts as n·dt / correlation_s independent ones, s.
  double correlation_s = 0.025;
  /// The posterior's temperature T once the contact is long: weights
  /// exp(−(χ² − χ²_min) / 2T), χ² summed over the contact. Chosen on simulated seeds no figure
  /// is reported on (docs/design/defaults.md).
  double temperature = 32.0;
  /// The temperature's growth with the contact: T = temperature_rate × n over the n independent
  /// samples scored so far, between 1 and `temperature` (0: `temperature` from the first
  /// block). An error the torque estimate makes for the whole contact (the model's, the
  /// in-contact error) adds to χ² in proportion to n, as the evidence does: a fixed T is too
  /// cold for a long contact or too hot for a young one. Chosen on simulated seeds no figure is
  /// reported on (docs/design/defaults.md).
  double temperature_rate = 0.7;
  /// The mass of the link probabilities an event's link set holds (ContactEstimate::
  /// link_set_mass), (0, 1]: calibrated so that the set holds the touched link in
  /// kLinkSetCoverage of the contacts (split conformal). Chosen on simulated seeds no figure is
  /// reported on (docs/design/defaults.md).
  double link_set_mass = 0.65;
  /// Friction coefficient of the cone the mean force of each block must lie in (0.6: 31°,
  /// a hand's grip on a cover; docs/design/defaults.md).
  double friction = 0.6;
  /// The force prior's scale σ_F, N (0: none): a ridge (1/σ_F²) on every sample's force that
  /// regularises the fit; it is not counted in χ².
  double force_scale_n = LocalizerOptions{}.surface.force_scale_n;
  /// No joint's noise below this, N·m.
  double min_joint_noise_nm = LocalizerOptions{}.noise.min_joint_nm;
  /// An error of τ_ext in proportion to each joint's torque in contact (a fraction), added to
  /// the joint noise in quadrature, per block.
  double relative_noise = LocalizerOptions{}.noise.relative;
  /// The link reported: the most proximal one whose probability is within this many nats of
  /// the most probable link's (0: the most probable). Chosen on simulated seeds no figure is
  /// reported on (docs/design/defaults.md).
  double occam_nats = 1.0;
  /// The point is `ambiguous` when its posterior spread exceeds this, m.
  double ambiguous_sd_m = 0.05;
};

/// Checks every field of a ContactTrackerOptions.
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const ContactTrackerOptions& options);

/// The tracker's defaults with the physics it shares with the surface method (force_scale_n,
/// min_joint_noise_nm, relative_noise) taken from `shared`. The friction cone is the tracker's
/// own: a touch's direction wanders further from the normal than one sample's fit allows.
/// @param shared the surface method's options
/// @return the tracker's options
ContactTrackerOptions trackerOptions(const LocalizerOptions& shared);

/// A posterior over the contact's (link, point) from its onset on. The point is fixed on the
/// link (a hand, a carried object; a post the link barely slides along), the force free at
/// every sample with a mean inside the friction cone. Built once per stream (allocates its
/// grid); start(), update() and estimate() are allocation-free and exception-free.
class ContactTracker {
 public:
  /// @param model the robot
  /// @param options grid, blocks, noise and posterior settings
  /// @throws proprio::Error on bad options
  ContactTracker(const RobotModel& model, const ContactTrackerOptions& options = {});
  ~ContactTracker();
  ContactTracker(const ContactTracker&) = delete;
  ContactTracker& operator=(const ContactTracker&) = delete;

  /// The noise of τ_ext per joint (quiet samples), N·m; the floor applies.
  /// @param sigma_nm one finite, non-negative value per joint
  /// @return false, the noise unchanged, when sigma_nm breaks that rule
  bool setJointNoise(const JointVector& sigma_nm);

  /// Forgets the previous contact: a new one begins.
  /// @param rate_hz the sample rate (the blocks' length in samples, the work per sample)
  void start(double rate_hz);

  /// One sample of the contact.
  /// @param q joint positions, rad
  /// @param tau the contact's torque: τ_ext less its baseline before the contact, N·m
  /// @return false when the sample is not finite (it is not used)
  bool update(const JointVector& q, const JointVector& tau);

  /// Scores the samples of the block in progress and every pending one now (not per-sample
  /// bounded: for the final estimate of a recording's event).
  void flush();

  /// The estimate from the blocks scored so far: the most probable link, its posterior mean
  /// point (base frame at q, and in the link's frame), the link probabilities, the spread; the
  /// force fitted to `tau` at `q` at that point.
  /// @param q the pose the point and force are given at, rad
  /// @param tau the torque the force is fitted to (e.g. the peak's), N·m
  /// @return the estimate; valid false before the first block is scored
  ContactEstimate estimate(const JointVector& q, const JointVector& tau);

  /// A contact already known, by its link and its point in the link's frame: from the next
  /// sample on, its torques (any force at that point) are projected out of every block, so that
  /// the tracker fits a further contact with both forces free (several_contacts.h); the samples
  /// before are scored as they were. Allocation- and exception-free; start() keeps it.
  /// @param link 1..n, or 0 to forget the known contact
  /// @param point_link the point in link's frame, m
  /// @return false, nothing changed, when link is out of range or the point not finite
  bool setKnownContact(int link, const Eigen::Vector3d& point_link);

  /// One block as scored: the least χ² over the grid after it (cumulative from start()), its
  /// degrees of freedom (independent samples × the residual's dimension per sample) and its
  /// whitened torques' energy in the same units (Σ‖τ̃‖² in independent samples).
  struct BlockRecord {
    double cost_min = 0.0;
    double dof = 0.0;
    double energy = 0.0;
  };
  /// The first blocks after start() are kept for several_contacts.h (at 40 ms blocks, 164 s).
  static constexpr size_t kHistoryBlocks = 4096;
  /// @return how many blocks history() holds
  size_t historySize() const;
  /// @param i a block, 0 .. historySize() − 1
  /// @return that block's record
  BlockRecord history(size_t i) const;

  /// @return the number of blocks scored into the posterior
  int blocks() const;
  /// @return the number of candidate points
  size_t candidateCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace proprio
