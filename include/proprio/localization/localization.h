// Where the robot was hit and how hard, from one external-torque vector: the paper's analytical
// method (a point on the skeleton line and a force normal to it, DIRECT then a local optimiser)
// and proprio's surface method (a point on the collision surface with a force pushing into it,
// the force solved in closed form, the point searched).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "proprio/core/dynamics.h"
#include "proprio/core/skeleton.h"
#include "proprio/core/types.h"

namespace proprio {

struct ContactCandidate {
  int link = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< base frame, m
  double residual = 0.0;                            ///< ‖τ_m − τ_s‖ / ‖τ_m‖
};

/// Up to three candidates stored in place, so that an estimate allocates nothing; the subset of
/// std::vector's interface the callers use.
class CandidateList {
 public:
  static constexpr size_t kCapacity = 3;
  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const ContactCandidate& front() const { return items_[0]; }
  const ContactCandidate& operator[](size_t i) const { return items_[i]; }
  const ContactCandidate* begin() const { return items_.data(); }
  const ContactCandidate* end() const { return items_.data() + size_; }
  /// Appends a candidate; ignored when full.
  /// @param c the candidate
  void push_back(const ContactCandidate& c) {
    if (size_ < kCapacity) items_[size_++] = c;
  }
  void clear() { size_ = 0; }

 private:
  std::array<ContactCandidate, kCapacity> items_{};
  size_t size_ = 0;
};

/// One of the several contacts an estimate reports (../shared/DATASET.md §4, `contacts`): its id
/// within the event (1: the one that began first), and its link, point and force at its own
/// torque peak.
struct ContactPart {
  int id = 0;    ///< 1, 2, … in the order the contacts began
  int link = 0;  ///< 1..n
  /// Base frame at t_peak, m; NaN where the torques cannot place it (not separable).
  Eigen::Vector3d point = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// In the link's frame, m; NaN as point.
  Eigen::Vector3d point_link = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// On the robot at t_peak, base frame, N; NaN as point.
  Eigen::Vector3d force = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double t_start = std::numeric_limits<double>::quiet_NaN();     ///< when it began, s
  double t_peak = std::numeric_limits<double>::quiet_NaN();      ///< its largest force, s
  double point_sd_m = std::numeric_limits<double>::quiet_NaN();  ///< the point's spread, m
};

/// The most contacts an estimate reports.
inline constexpr int kMaxContacts = 2;

/// The probability a link set holds the touched link with, by default (the events' `link_set`).
inline constexpr double kLinkSetCoverage = 0.9;

struct ContactEstimate {
  bool valid = false;  ///< false below the noise floor (no estimate made)
  int link = 0;        ///< 1..n
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< base frame, m
  /// The point in its link's frame, m (for a TF); NaN where the method gives none (the
  /// contact tracker gives it).
  Eigen::Vector3d point_link = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< on the robot, base frame, N
  double s = 0.0;                                   ///< on the skeleton, [0, 1]
  double residual = 1.0;  ///< ‖τ_m − J(p)ᵀF‖ / ‖τ_m‖ at point, force
  /// The method's own objective: the paper's eq. 12; for the surface method the best fit's
  /// residual (the reported point, the posterior mean, may fit a little worse).
  double objective = 0.0;
  /// Other points that fit about as well (on another link, or 10 cm away or more); ambiguous
  /// when the best of them is within LocalizerOptions::ambiguity_ratio of the estimate.
  bool ambiguous = false;
  CandidateList alternatives;
  /// Surface and event methods: the probability of each link k (index k − 1), from each
  /// link's best fit: ∝ exp(−(χ²_k − χ²_min) / 2T), T = LocalizerOptions::link_choice.temperature;
  /// 0 for links no push fits (or distal-bounded out). `link` is Occam's choice, not
  /// necessarily the most probable. All zero without an estimate or for the paper method.
  std::array<double, kMaxDof> link_probability{};
  /// The mass of link_probability the event's link set holds (linkSet(const ContactEstimate&,
  /// …)): the method's calibration, so that the set holds the touched link in kLinkSetCoverage
  /// of the contacts (LinkChoiceOptions::link_set_mass, ContactTrackerOptions::link_set_mass);
  /// kLinkSetCoverage for an estimate no localizer calibrated.
  double link_set_mass = kLinkSetCoverage;
  /// Surface method with the posterior mean (posterior_temperature > 0): the spread of the
  /// point's posterior over every link, RMS distance from `point`, m — the chosen link's points
  /// that fit (weighted as for the mean) and each other link's best fit, weighted by
  /// link_probability. How vague the torques leave the point, not a bound on its error
  /// (docs/design/localization.md measures how the two relate: 2 × it holds 85–96 % of the points
  /// on the simulated presets); NaN otherwise.
  double point_sd_m = std::numeric_limits<double>::quiet_NaN();
  double us = 0.0;  ///< computing time of this estimate, µs
  /// The time at which point and force hold (the sample the torque was taken at; an event's
  /// torque peak), s; NaN when the caller gave none (SurfaceLocalizer knows no time).
  double t = std::numeric_limits<double>::quiet_NaN();
  /// The 10-90 % rise of the event's torque, the estimator's lag removed (rise.h), s; NaN when
  /// not measured (SurfaceLocalizer alone does not: localizeEvents and EventLocalizer do).
  double rise_s = std::numeric_limits<double>::quiet_NaN();
  /// Several contacts (several_contacts.h): how many the torques need, 0 or 1 for one (the
  /// estimate's own fields), 2 with `contacts` holding each; the estimate's own link, point and
  /// force are then those of the contact with the larger force at `t`.
  int n_contacts = 0;
  std::array<ContactPart, kMaxContacts> contacts{};
  /// false when the torques need several contacts but cannot tell them apart (both found on one
  /// link): the parts then carry their links and times only.
  bool separable = true;
};

/// The smallest set of links whose probabilities sum to at least `coverage`, most probable
/// first.
/// @param p each link's probability (index k − 1)
/// @param dof the robot's joints
/// @param coverage the probability the set must hold, (0, 1]
/// @param[out] links the set's links, 1..dof, most probable first
/// @return the set's size (0 when no link has a probability)
inline int linkSet(const std::array<double, kMaxDof>& p, int dof, double coverage,
                   std::array<int, kMaxDof>& links) {
  const int n = std::clamp(dof, 0, kMaxDof);
  std::array<int, kMaxDof> order{};
  double total = 0.0;
  for (int k = 0; k < n; ++k) {
    order[static_cast<size_t>(k)] = k + 1;
    if (std::isfinite(p[static_cast<size_t>(k)]) && p[static_cast<size_t>(k)] > 0.0)
      total += p[static_cast<size_t>(k)];
  }
  if (!(total > 0.0)) return 0;
  auto prob = [&](int k) {
    const double v = p[static_cast<size_t>(k - 1)];
    return std::isfinite(v) && v > 0.0 ? v : 0.0;
  };
  // Insertion sort, most probable first, ties in link order (n ≤ kMaxDof; no allocation).
  for (int i = 1; i < n; ++i)
    for (int j = i;
         j > 0 && prob(order[static_cast<size_t>(j)]) > prob(order[static_cast<size_t>(j - 1)]);
         --j)
      std::swap(order[static_cast<size_t>(j)], order[static_cast<size_t>(j - 1)]);
  double held = 0.0;
  int size = 0;
  while (size < n && held < coverage * total * (1.0 - 1e-12)) {
    links[static_cast<size_t>(size)] = order[static_cast<size_t>(size)];
    held += prob(order[static_cast<size_t>(size)]);
    ++size;
  }
  return size;
}

/// An estimate's link set: the smallest set of links holding its link_set_mass of its
/// link_probability, most probable first.
/// @param e the estimate
/// @param dof the robot's joints
/// @param[out] links the set's links, 1..dof, most probable first
/// @return the set's size (0 when no link has a probability)
inline int linkSet(const ContactEstimate& e, int dof, std::array<int, kMaxDof>& links) {
  return linkSet(e.link_probability, dof, e.link_set_mass, links);
}

/// The paper's method (PaperLocalizer): a global search over the skeleton, then a local one.
struct PaperLocalizerOptions {
  /// DIRECT-L evaluations, and the local optimiser's box half-width in (s, p).
  int direct_evaluations = 400;
  double local_box = 0.05;
};

/// The surface method's search and fit (SurfaceLocalizer, and the event method built on it).
struct SurfaceLocalizerOptions {
  /// Grid spacing of candidate points on the capsules, m.
  double grid_spacing_m = 0.02;
  /// The best grid points are refined on their capsule down to this step, m; then each link's
  /// best down to a twentieth of it.
  double refine_step_m = 0.004;
  /// Allow tangential force inside a friction cone of this coefficient (0: the force is normal
  /// to the surface).
  double friction = 0.3;
  /// With friction: a penalty on the tangential force, relative to the Jacobian's scale (0:
  /// none; large: back to a normal force). Keeps the two extra unknowns from fitting noise.
  double tangential_penalty = 0.0;
  /// With a warm start: search this far around the previous point, m.
  double warm_radius_m = 0.12;
  /// The point reported on the chosen link: where the torques fit a family of points about
  /// equally (links with few joints proximal to them), the family's middle is nearer the
  /// contact on average than its best-fitting member. The point is the mean of the link's
  /// candidate points weighted by exp(−(χ² − χ²_min) / 2T), T this temperature (χ² as for
  /// LinkChoiceOptions::tolerance), moved onto the surface; the force is refitted there. 0: the
  /// best fit.
  double posterior_temperature = 8.0;
  /// Surface and event methods: a Gaussian prior on the contact force, its scale σ_F in N (0:
  /// none). A point whose torques need an implausible force (its line passing within
  /// millimetres of the joint axes: kilonewtons for a few N·m) explains them only by that
  /// force. Every fit is least squares with a ridge (σ̄ / σ_F)² on the force, σ̄ the joints'
  /// RMS noise (TorqueNoiseOptions::joint_nm, else LinkChoiceOptions::distal_floor_nm / 2), and
  /// the point's posterior mean adds ‖F‖² / σ_F² to its χ²; the link choice's χ² has no prior
  /// term, so the prior reaches it only through the fitted force. 100 N: chosen on the iiwa 14's
  /// simulated paper preset (docs/design/localization.md).
  double force_scale_n = 100.0;
};

/// Surface and event methods, choosing between links.
struct LinkChoiceOptions {
  /// A force on link k moves joints 1..k only, so a joint whose |τ_ext| exceeds this (N·m,
  /// above the estimate's noise) puts the contact on its link or a more distal one.
  double distal_floor_nm = 0.3;
  /// Occam's rule: a more distal link can explain a little noise on one more joint, so the most
  /// proximal link whose best fit has a χ² = Σ_j (r_j / σ_j)² within `tolerance` of the best
  /// fit's is chosen (0: the best fit, whatever its link); σ_j as TorqueNoiseOptions says.
  double tolerance = 4.0;
  /// The temperature of ContactEstimate::link_probability (χ² as for `tolerance`).
  double temperature = 8.0;
  /// The mass of link_probability an event's link set holds (ContactEstimate::link_set_mass),
  /// (0, 1]: calibrated so that the set holds the touched link in kLinkSetCoverage of the
  /// contacts (docs/design/defaults.md).
  double link_set_mass = 0.7;
};

/// Surface and event methods: the noise of the τ_ext estimate, σ_j of every χ².
struct TorqueNoiseOptions {
  /// Per joint, N·m (empty: LinkChoiceOptions::distal_floor_nm / 2 for every joint).
  JointVector joint_nm;
  /// No joint's noise is taken below this, N·m (a floor on joint_nm however it was measured:
  /// the quiet samples of a robot standing still understate what its estimate errs by in
  /// contact — on the real Panda 0.01 N·m quiet, about 0.1 N·m in contact on joints distal to
  /// the touch). 0: none.
  double min_joint_nm = 0.05;
  /// An error of the torque estimate in proportion to the torque a joint carries (a fraction:
  /// 0.1 = 10 %), added to joint_nm in quadrature. In contact the estimate errs by more than its
  /// quiet noise (sensor gains, the model's inertia), most on the joints that carry the most.
  /// 0: none.
  double relative = 0.05;
};

/// The localizers' options: what every method shares, then each part's own.
struct LocalizerOptions {
  /// No estimate when ‖τ_ext‖ is below this, N·m (the torque says nothing reliable).
  double min_torque_nm = 1.0;
  /// Alternatives within this factor of the best residual (plus 0.02) make the estimate ambiguous.
  double ambiguity_ratio = 1.5;
  PaperLocalizerOptions paper;
  SurfaceLocalizerOptions surface;
  LinkChoiceOptions link_choice;
  TorqueNoiseOptions noise;
};

/// Checks every field of a LocalizerOptions: the localizers' constructors call it, so a NaN, a
/// negative scale or a joint_noise_nm of the wrong size is refused when the localizer is built
/// instead of turning into NaN estimates. Beyond the sign: friction and relative noise at most
/// 10, noises at most 1e3 N·m, scales, tolerances and temperatures at most 1e6.
/// @param options the options
/// @param dof the robot's joints (noise.joint_nm, when given, has one value each)
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const LocalizerOptions& options, int dof);

/// The pose's offset of τ_ext before an event, subtracted from the torque the localizer is
/// given: the mean τ_ext over the samples of [t − gap_s − window_s, t − gap_s], t the event's
/// first sample over threshold, and none earlier than the previous event's end + gap_s (with no
/// sample left there, the previous event's baseline). At a pose the
/// model-based estimate (the robot's own, or an observer with a model error) is off by an
/// offset that changes with the configuration, slowly where the arm moves slowly; taken from
/// the moments before a contact, it is the model's error, not the contact's torque.
struct TorqueBaseline {
  double window_s = 0.2;  ///< 0: no baseline
  double gap_s = 0.1;     ///< before the event's first sample over threshold (its rise)
};

/// The paper's method (Popov & Klimchik 2019, 2c; after Likar & Žlajpah 2014).
class PaperLocalizer {
 public:
  PaperLocalizer(const RobotModel& model, const LocalizerOptions& options = {});
  ~PaperLocalizer();
  ContactEstimate estimate(const JointVector& q, const JointVector& tau_ext);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// proprio's surface method.
class SurfaceLocalizer {
 public:
  /// Builds the candidate grid on the robot's collision surfaces (allocates; once per stream).
  /// @param model the robot
  /// @param options grid, friction, noise and link-choice settings
  SurfaceLocalizer(const RobotModel& model, const LocalizerOptions& options = {});
  ~SurfaceLocalizer();
  /// One sample's contact: the link, point and force whose J(p)ᵀF best explains τ_ext.
  /// Allocation-free.
  /// @param q joint positions, rad
  /// @param tau_ext the external torque, N·m
  /// @param previous the last estimate of the same contact: the search stays around it; null:
  ///   the whole surface
  /// @return the estimate (valid false below the noise floor)
  ContactEstimate estimate(const JointVector& q, const JointVector& tau_ext,
                           const ContactEstimate* previous = nullptr);
  /// One estimate for a whole event from several of its samples: every candidate point is scored
  /// over all of them, the point and the force direction fixed in the world (a static obstacle
  /// the link moves against), a force magnitude per sample. More samples at different
  /// configurations pin the point down where one sample cannot.
  /// @param qs joint positions of each sample, rad
  /// @param taus τ_ext of each sample, N·m
  /// @param peak the index of the sample the answer is given at
  /// @return the estimate; its objective is the RMS relative residual over the samples, and the
  ///   alternatives' residuals are on that scale too
  ContactEstimate estimateEvent(const std::vector<JointVector>& qs,
                                const std::vector<JointVector>& taus, size_t peak);
  /// Per link k = 1..n, the best normal push on that link alone over the candidate grid (no
  /// refinement, no link bound). Joints distal to link k enter as residual, so these n numbers
  /// summarise which links can explain τ_ext at this configuration: the physics features of the
  /// learned isolation and point models. Allocation-free.
  /// @param q joint positions, rad
  /// @param tau_ext the external torque, N·m
  /// @param[out] residual n numbers: ‖τ − J(p)ᵀF‖² / ‖τ‖² per link, with the force prior's
  ///   ridge‖F‖² added when force_scale_n > 0 (1 when no push on the link fits, or below the
  ///   noise floor)
  /// @param[out] s n numbers: the best point's skeleton coordinate per link
  /// @param friction > 0: the best force in a cone of that coefficient instead (on each link's 16
  ///   best points by the normal push)
  void linkFits(const JointVector& q, const JointVector& tau_ext, double* residual, double* s,
                double friction = 0.0);
  /// Replaces LocalizerOptions::noise.joint_nm (e.g. with a noise measured while running).
  /// Allocation-free; never throws.
  /// @param sigma_nm the noise per joint, N·m: one finite value each, none negative (zero
  ///   only with a min_joint_noise_nm above it)
  /// @return false, the noise unchanged, when sigma_nm breaks that rule
  bool setJointNoise(const JointVector& sigma_nm);
  /// @return the number of candidate points on the robot's surface
  size_t candidateCount() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace proprio
