// Is one contact enough? Two contacts at once, from a contact's whole history: the contact
// tracker's least χ² block by block says when the torques stop fitting one point (a change
// point in its growth), and a second tracker, with the first contact's point as it stood before
// then projected out, places the other one with both forces free at every sample
// (docs/design/localization.md, "Several contacts").
#pragma once

#include <memory>
#include <vector>

#include "proprio/core/dynamics.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/types.h"
#include "proprio/localization/contact_tracker.h"
#include "proprio/localization/localization.h"

namespace proprio {

/// When a history needs a second contact, and when two cannot be told apart.
struct SeveralContactsOptions {
  /// The most contacts reported (1: the test is off, every history is one contact).
  int max_contacts = 2;
  /// A second contact is reported when, after the best change point of the single contact's χ²
  /// growth, that χ² grows by more than this per degree of freedom (1: as the noise model
  /// expects). Chosen on simulated seeds no figure is reported on (docs/design/defaults.md).
  double max_chi2_rate = 3.0;
  /// Blocks on each side of a change point (the first contact's estimate needs some before it).
  int min_blocks = 3;
  /// The link choice of each contact of a two-contact history (ContactTrackerOptions::
  /// occam_nats; each tracker sees only part of the torques there, and Occam's rule, chosen on
  /// single contacts, pulls it proximal). Chosen on simulated seeds no figure is reported on.
  double occam_nats = 0.0;
};

/// Whether the joint torques can tell two point contacts apart at a pose: the joints that see
/// them (1 .. the more distal link) must outnumber the torque directions their two free forces
/// span together (the rank of the stacked map, at most 6), so that every sample leaves a
/// residual that depends on where the points are. Otherwise any two points explain every
/// sample (with a 7-joint arm: unless one contact is on link 7, or a proximal one's force
/// reaches fewer than 3 joints) and only the friction cone and the force prior would choose.
/// Two contacts on one link are not separable.
/// @param dyn the robot's dynamics, its kinematics at the pose (updateKinematics)
/// @param link1, point1 the first contact: link 1..n and point, base frame, m
/// @param link2, point2 the second
/// @param[out] rank if given, the stacked map's rank (0 when not computed)
/// @return true when separable
bool separableContacts(Dynamics& dyn, int link1, const Eigen::Vector3d& point1, int link2,
                       const Eigen::Vector3d& point2, int* rank = nullptr);

/// Checks every field of a SeveralContactsOptions.
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const SeveralContactsOptions& options);

/// What the test saw on the last history (for evaluation and docs).
struct SeveralContactsTest {
  double rate_before = 0.0;  ///< χ² per degree of freedom before the change point
  double rate_after = 0.0;   ///< and after it
  double log_ratio = 0.0;    ///< the change point's log-likelihood ratio, nats
  double t_change = 0.0;     ///< the change point, s
  /// At the second contact's peak, the rank of the two forces' stacked torque map.
  int rank = 0;
  bool several = false;  ///< a second contact reported
};

/// The contact tracker over a whole contact, with the test of whether one contact explains it
/// and the two-contact estimate when it does not. Offline: it keeps the contact's samples and
/// runs the trackers over them again for the estimate (not per-sample bounded).
class SeveralContacts {
 public:
  /// @param model the robot
  /// @param tracker the trackers' settings
  /// @param options the test's settings
  /// @throws proprio::Error on bad options
  SeveralContacts(const RobotModel& model, const ContactTrackerOptions& tracker = {},
                  const SeveralContactsOptions& options = {});
  ~SeveralContacts();
  SeveralContacts(const SeveralContacts&) = delete;
  SeveralContacts& operator=(const SeveralContacts&) = delete;

  /// The noise of τ_ext per joint (quiet samples), N·m, for both trackers.
  /// @param sigma_nm one finite, non-negative value per joint
  /// @return false, the noise unchanged, when sigma_nm breaks that rule
  bool setJointNoise(const JointVector& sigma_nm);

  /// Forgets the previous contact: a new one begins.
  /// @param rate_hz the sample rate
  void start(double rate_hz);

  /// One sample of the contact: the first tracker's update, and the sample kept for the
  /// estimate (the buffer grows: offline).
  /// @param t time, s
  /// @param q joint positions, rad
  /// @param tau the contact's torque: τ_ext less its baseline before the contact, N·m
  /// @return false when the sample is not finite (it is not used)
  bool update(double t, const JointVector& q, const JointVector& tau);

  /// The contact's estimate from the samples since start(): one contact, or two with
  /// `contacts` (ContactEstimate::n_contacts). Once per contact (it runs the first tracker
  /// again over part of the contact).
  /// @param t_peak the time the estimate's own point and force hold at (the first sample at
  ///        or after it), s
  /// @param tau_peak the torque its force is fitted to there, N·m
  /// @return the estimate; valid false when no block was scored
  ContactEstimate estimate(double t_peak, const JointVector& tau_peak);

  /// The first tracker's estimate from the blocks scored so far (ContactTracker::estimate: one
  /// contact, nothing flushed, so that the contact goes on as it would without it).
  /// @param q the pose the point and force are given at, rad
  /// @param tau the torque the force is fitted to, N·m
  /// @return the estimate; valid false before the first block is scored
  ContactEstimate causalEstimate(const JointVector& q, const JointVector& tau);

  /// @return what the test saw on the last estimate()
  const SeveralContactsTest& lastTest() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace proprio
