// Detection figures against ground truth: per event (recall, missed, false alarms per hour,
// delay) and per frame (accuracy), and the threshold isolation's link accuracy.
#pragma once

#include <array>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "proprio/core/detector.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/rise.h"
#include "proprio/core/robot_model.h"
#include "proprio/localization/contact_tracker.h"
#include "proprio/localization/localization.h"
#include "proprio/localization/localization_method.h"
#include "proprio/localization/quiet_noise.h"
#include "proprio/localization/several_contacts.h"

namespace proprio {

/// An event is observable when its true torque reaches this multiple of a threshold (the margin
/// an estimate's noise and lag need).
inline constexpr double kObservableRatio = 1.5;

struct DetectionEvaluationOptions {
  /// A detected event still counts for a true contact that ended this long before it, s
  /// (the estimate lags the contact).
  double match_tolerance_s = 0.25;
};

/// What the true external torque of one ground-truth event could show a threshold detector.
struct TruthTorque {
  /// Max over the event's samples and joints of |J(p)ᵀ F|_i / th_i.
  double peak_ratio = 0.0;
  /// The first sample whose true torque reaches a threshold (ratio ≥ 1), s; NaN if none: no
  /// detector on thresholds can announce the event before this (the physics' bound).
  double t_cross = std::numeric_limits<double>::quiet_NaN();
  /// The event's hardness label ("hard" / "soft"; "" when unlabelled).
  std::string hardness;
};

/// Per ground-truth event, its true external torque (from the recording's point, force and link)
/// against the thresholds. An event whose peak ratio is under 1 cannot be seen by any threshold
/// detector, however good its estimate.
/// @param model the robot
/// @param rec a labelled recording with points and forces
/// @param thresholds th per joint, N·m
/// @return the ratio, first crossing and hardness by event id
std::map<int, TruthTorque> truthTorqueRatio(const RobotModel& model, const Recording& rec,
                                            const JointVector& thresholds);

struct DetectionMetrics {
  int truth_events = 0;
  int detected_truth_events = 0;
  int missed_events = 0;
  int detected_events = 0;
  int false_alarms = 0;
  double hours = 0.0;
  double false_alarms_per_hour = 0.0;
  double event_recall = 0.0;
  double delay_ms_median = 0.0, delay_ms_p95 = 0.0;  ///< NaN when nothing was detected
  /// Detection delay of each detected ground-truth event, ms (for recall within a time).
  std::vector<double> delays_ms;
  double frame_accuracy = 0.0;
  long frames = 0;
  /// Ground-truth events whose true torque exceeds a threshold (ratio ≥ 1), and the recall
  /// over those; -1 / NaN when the recording has no point and force labels.
  int detectable_events = -1;
  double detectable_recall = 0.0;
  /// Hard observable events (hardness "hard", true torque ≥ kObservableRatio × a threshold):
  /// their count, the recall over them, the detection delay of each one found, and the bound:
  /// for the same events, the first true torque over a threshold after the onset, ms.
  int hard_observable_events = 0;
  double hard_observable_recall = 0.0;
  std::vector<double> hard_delays_ms, hard_bound_delays_ms;
  double hard_delay_ms_median = 0.0, hard_delay_ms_p95 = 0.0;  ///< NaN when none
  double hard_bound_ms_median = 0.0, hard_bound_ms_p95 = 0.0;  ///< NaN when none
  /// Events whose threshold-isolation link equals the true link (over matched events).
  double link_accuracy = 0.0;
  int link_evaluated = 0;
};

/// @param rec a labelled recording
/// @param predicted a contact flag per sample
/// @return the fraction of samples where predicted[i] equals the ground-truth contact flag
double frameAccuracy(const Recording& rec, const std::vector<char>& predicted);

/// Event and frame figures of a detector on a labelled recording.
/// @param rec the recording
/// @param events the detected events
/// @param predicted the detector's in-collision flag per sample (frame_accuracy is computed from
///   it)
/// @param options how events are matched to the truth
/// @param truth_ratio from truthTorqueRatio (may be empty: no detectable_* figures)
/// @return recall, false alarms, delays, frame accuracy and threshold isolation
DetectionMetrics evaluateDetection(const Recording& rec, const std::vector<Event>& events,
                                   const std::vector<char>& predicted,
                                   const DetectionEvaluationOptions& options = {},
                                   const std::map<int, TruthTorque>& truth_ratio = {});

/// What a labelled recording holds: the per-scenario table of the simulator issue.
struct RecordingSummary {
  std::string scenario;
  double minutes = 0.0;
  long samples = 0;
  int trajectories = 0;
  int events = 0;
  int single = 0, continuous = 0;               ///< by duration (continuous: longer than 1 s)
  std::vector<int> events_per_link;             ///< index k = link k (0 unused)
  double force_min_n = 0.0, force_max_n = 0.0;  ///< range of the events' peak forces
  double force_median_n = 0.0;
  std::map<std::string, int> hardness, motion, intent;  ///< events per label
};

/// Summarises a recording's ground-truth events.
/// @param rec the recording
/// @param continuous_after_s events longer than this count as continuous, s
/// @return the counts (empty when it is not labelled)
RecordingSummary summarize(const Recording& rec, double continuous_after_s = 1.0);

/// Per-joint quantile of |τ_ext| over the samples without ground-truth contact, skipping the
/// first 0.5 s (estimator warm-up) and `skip_after_contact_s` after each contact (the estimate
/// decays): with q = 1, the paper's rule for thresholds.
/// @param rec the recording
/// @param tau_ext τ_ext per sample, N·m
/// @param q the quantile (1 = the largest)
/// @param skip_after_contact_s the time left out after each contact, s
/// @param[out] samples_used if given, how many samples entered
/// @return the quantile per joint, N·m
JointVector noContactQuantile(const Recording& rec, const std::vector<JointVector>& tau_ext,
                              double q, double skip_after_contact_s, long* samples_used = nullptr);

/// Per joint, a robust spread of τ_ext over the samples noContactQuantile uses: what adaptive
/// thresholds learn online, measured offline.
/// @param rec the recording
/// @param tau_ext τ_ext per sample, N·m
/// @param skip_after_contact_s the time left out after each contact, s
/// @param[out] median if given, the median per joint (the offset), N·m
/// @return 1.4826 × the median absolute deviation from the median (σ for Gaussian noise), N·m
JointVector noContactSpread(const Recording& rec, const std::vector<JointVector>& tau_ext,
                            double skip_after_contact_s, JointVector* median = nullptr);

/// Localization of every detected event, and its figures against ground truth.
struct LocalizationRun {
  std::vector<ContactEstimate> estimates;  ///< per detected event, at its torque peak
  std::vector<size_t> sample;              ///< the sample each estimate was made at
  // Figures (over events whose peak sample is in labelled contact).
  int events = 0, estimated = 0, evaluated = 0, link_right = 0, ambiguous = 0;
  int point_evaluated = 0;
  /// Of the evaluated events, those whose estimate is not flagged ambiguous, and how many of
  /// them have the right link: how far the flag can be trusted.
  int unambiguous_evaluated = 0, unambiguous_right = 0;
  double rmse_point_cm = 0.0, rmse_l_cm = 0.0, force_rmse_n = 0.0, force_angle_deg_median = 0.0;
  double link_accuracy = 0.0;
  /// Per joint over the evaluated events with a labelled point and force: RMS of the torque
  /// the localizer was given minus the labelled contact's own J(p)ᵀF (what the estimate gets
  /// wrong), and RMS of J(p)ᵀF itself (the signal), N·m. Empty when unlabelled.
  JointVector tau_error_rms, tau_true_rms;
  double us_median = 0.0, us_p95 = 0.0, us_max = 0.0;  ///< per estimate
  long estimates_made = 0;
  /// The raw values behind the figures (squared errors per evaluated event, m² and N²; force
  /// direction errors, degrees; time of every estimate, µs; per joint sums of squares), so that
  /// runs over several recordings combine exactly (combineRuns).
  std::vector<double> point_err2, l_err2, force_err2, angle_deg, us;
  /// confusion[true link][estimated link] over the evaluated events (0: no estimate); sized
  /// dof + 1 in both indices once an event was evaluated.
  std::vector<std::vector<int>> confusion;
  /// Per true link k (index k, 0 unused), the squared point errors of its events, m² (whatever
  /// link they were given), and their RMSE, cm (NaN without any).
  std::vector<std::vector<double>> point_err2_by_link;
  std::vector<double> rmse_point_cm_by_link;
  /// The same over the events given the right link only: how well the point is found once the
  /// link is (the rest of the per-link error is the wrong links').
  std::vector<std::vector<double>> point_err2_by_link_right;
  std::vector<double> rmse_point_cm_by_link_right;
  /// Over the evaluated events with link probabilities: their count, the sum of −ln p(true
  /// link) (p clipped at 1e-6) and of the chosen link's p; their means (NaN without any). A
  /// calibrated posterior has a mean confidence near the link accuracy.
  int probability_evaluated = 0;
  double log_loss_sum = 0.0, confidence_sum = 0.0;
  double link_log_loss = 0.0, link_confidence = 0.0;
  /// Over the same events: how often the link set at kLinkSetCoverage holds the true link, its
  /// mean size, and the reliability of the probabilities (top-label: their most probable link
  /// and its p, in 10 equal-width bins of p: events, right links and the sum of p per bin) with
  /// its expected calibration error Σ_b (n_b / N) |accuracy_b − confidence_b| (NaN without any).
  int link_set_covered = 0;
  long link_set_size_sum = 0;
  std::array<int, 10> reliability_events{}, reliability_right{};
  std::array<double, 10> reliability_confidence{};
  double link_set_coverage = 0.0, link_set_mean_size = 0.0, link_ece = 0.0;
  /// Each event's causal estimate kCausalAfterS after its first sample (the tracker's from the
  /// samples so far; the surface and paper methods' from that sample's torque alone; the final
  /// one for an event that ended sooner), scored against the labels at its own sample as the
  /// final estimates are: one run, none for the event method.
  std::vector<LocalizationRun> causal;
  static constexpr double kCausalAfterS = 0.2;
  /// The contact tracker's cost of each sample's update, µs (track method), and its median,
  /// 99th percentile and maximum.
  std::vector<double> us_sample;
  double us_sample_median = 0.0, us_sample_p99 = 0.0, us_sample_max = 0.0;
  /// Over the events with a labelled point and a ContactEstimate::point_sd_m: their count, how
  /// many lie within 2 × point_sd of the truth, and that share (NaN without any).
  int spread_evaluated = 0, within_2sd = 0;
  double within_2sd_fraction = 0.0;
  JointVector tau_err2_sum, tau_true2_sum;
  int tau_count = 0;
  /// Hard/soft by the rise (RiseOptions::hard_below_s) against the label at the peak, over the
  /// events with a hardness label and a measured rise: rise_confusion[true][called], 0 hard,
  /// 1 soft; its accuracy and balanced accuracy (NaN without any).
  std::array<std::array<int, 2>, 2> rise_confusion{};
  double rise_hardness_accuracy = 0.0, rise_hardness_balanced = 0.0;
  /// Several contacts (track method) against the several-contacts labels. `several_truth`:
  /// events during which two labelled contacts are held together, each one's own J(p)ᵀF at
  /// least kObservableRatio × a threshold on some joint then (observable); of them, those
  /// reported with two contacts, and right: both links right and reported separable where the
  /// labelled contacts are separable (separableContacts at their points, 0.1 s into their
  /// overlap), reported not separable where they are not; `several_truth_separable` counts the
  /// separable ones (of several_truth, reported or not). `single_truth`: events with one labelled
  /// contact throughout, and those reported as several.
  int several_truth = 0, several_reported = 0, several_links_right = 0;
  /// Of those reported as two, how many have the first contact's (the earlier one's) link right,
  /// and the second's.
  int several_first_right = 0, several_second_right = 0;
  int several_truth_separable = 0;
  int single_truth = 0, single_reported_several = 0;
  /// Per true link k (index k), the squared error of each reported contact's point at its
  /// t_peak against the labelled contact of its id there, m², and their RMSE, cm.
  std::vector<std::vector<double>> contact_point_err2_by_link;
  std::vector<double> rmse_contact_point_cm_by_link;
  /// several_reported / several_truth, several_links_right / several_truth,
  /// single_reported_several / single_truth (NaN without any).
  double several_reported_fraction = 0.0, several_links_accuracy = 0.0;
  double several_false_flag_rate = 0.0;
  /// What the test of one contact against two saw per estimate (track method).
  std::vector<SeveralContactsTest> several_tests;
};

/// The figures of a run (rmse_*, link_accuracy, medians, timing) from its counts and raw values.
/// @param[in,out] run the run, its figures filled in
void computeFigures(LocalizationRun& run);

/// Several runs (e.g. the recordings of one scenario) as one.
/// @param runs the runs
/// @return counts and raw values added up, figures computed over all of them; `estimates` and
///   `sample` concatenated
LocalizationRun combineRuns(const std::vector<LocalizationRun>& runs);

/// Of several candidate settings, each scored on the same events, the best by the link: the most
/// events with the right link, ties to the lower summed log loss of the true link (over the same
/// events: a proper score, which sees how far a wrong link missed), then to the earlier
/// candidate. For choosing a setting on some recordings and scoring it on another.
/// @param candidates per candidate setting, its run (combineRuns over the choosing recordings)
/// @return the index of the best; 0 when empty
size_t bestByLink(const std::vector<LocalizationRun>& candidates);

/// How localizeEvents takes each event's torque.
struct EventTorqueOptions {
  /// The mean τ_ext of the samples within this of the torque peak, s (0: that sample alone;
  /// the estimate's noise is mostly above 100 Hz).
  double average_s = 0.0;
  /// Subtracted from every τ_ext of the event (window_s 0: nothing).
  TorqueBaseline baseline;
  /// Surface method: also estimate every sample of each event, warm-started (for timing).
  bool track = false;
  /// How each event's rise is measured (ContactEstimate::rise_s; observer_gain defaults to the
  /// default monitor's: set it to observerLagGain of the monitor's options for any other).
  RiseOptions rise;
};

/// Where an event's torque is read: its samples, how far back its rise may look, and the
/// baseline subtracted from its τ_ext (as localizeEvents and the learned models' evaluation
/// read them).
struct EventSpan {
  std::size_t first = 0;  ///< the event's first sample over threshold
  std::size_t last = 0;   ///< one past its last sample (the recording's end while ongoing)
  std::size_t begin = 0;  ///< the oldest sample the rise reads back to: the previous event's end
  /// τ_ext's mean before the event (baselineBefore; the previous event's when no sample is
  /// left between them, zero before the first), N·m
  JointVector baseline;
};

/// Each detected event's span, in order: the baseline of each before the next (TorqueBaseline).
/// @param rec the recording
/// @param detection from runOffline with keep_tau_ext
/// @param baseline the baseline's window (window_s 0: zero baselines)
/// @return one span per detection.events entry
std::vector<EventSpan> eventSpans(const Recording& rec, const OfflineResult& detection,
                                  const TorqueBaseline& baseline);

/// Each detected event's rise (torqueRise over its span, as ContactEstimate::rise_s of
/// localizeEvents), s; NaN where it could not be measured.
/// @param rec the recording
/// @param detection from runOffline with keep_tau_ext
/// @param thresholds th per joint, N·m (to find the rise's peak)
/// @param torque the baseline and the rise's options
/// @return one rise per detection.events entry
std::vector<double> eventRises(const Recording& rec, const OfflineResult& detection,
                               const JointVector& thresholds, const EventTorqueOptions& torque);

/// Scores estimates made elsewhere (a stream's final estimates, analyzeRecording) against the
/// recording's labels at each estimate's time, as localizeEvents scores its own: the same
/// figures, from the same code.
/// @param model the robot
/// @param rec the recording (labelled, for the figures beyond the counts)
/// @param events how many events there were (LocalizationRun::events)
/// @param estimates one per event (an invalid one counts as not estimated); each one's `t` picks
///   the sample its labels are read at
/// @param tau_ext per sample, the τ_ext the estimates came from (for the torque error figures;
///   empty: those are left out)
/// @param rise the rise's hard threshold (for hard/soft by the rise)
/// @return the figures
LocalizationRun scoreEstimates(const RobotModel& model, const Recording& rec, long events,
                               const std::vector<ContactEstimate>& estimates,
                               const std::vector<JointVector>& tau_ext, const RiseOptions& rise);

/// Estimates each detected event's contact at the sample of its largest |τ_ext,i| / th_i.
/// @param model the robot
/// @param rec the recording
/// @param detection from runOffline with keep_tau_ext
/// @param thresholds th per joint, N·m (to find each event's peak)
/// @param method the paper's, the surface, the event or the tracker's method
/// @param options the localizer's options
/// @param torque how each event's torque is taken (averaging, baseline, tracking)
/// @param tracker the contact tracker's options (kTrack; null: trackerOptions(options))
/// @param several the test of one contact against two (kTrack; null: its defaults)
/// @return the estimates (each one's `t` its sample's time) and their figures;
///   `LocalizationRun::confusion` counts true against estimated links
LocalizationRun localizeEvents(const RobotModel& model, const Recording& rec,
                               const OfflineResult& detection, const JointVector& thresholds,
                               LocalizationMethod method, const LocalizerOptions& options = {},
                               const EventTorqueOptions& torque = {},
                               const ContactTrackerOptions* tracker = nullptr,
                               const SeveralContactsOptions* several = nullptr);

}  // namespace proprio
