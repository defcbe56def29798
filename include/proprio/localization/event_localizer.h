// Localization of the events a CollisionMonitor reports, as a live system needs it: an estimate
// when an event starts, refreshed while it lasts (warm-started for the surface method), and a
// final one at the event's torque peak when it ends (from the mean τ_ext around the peak, as
// `proprio localize`). For adapters (the ROS node) and the CLI.
// It allocates nothing per sample. A surface estimate takes tens of µs (up to a few hundred),
// the contact tracker's (method track: every sample of the contact enters its posterior, a few
// µs each) 0.2–2 ms, so at 1 kHz it belongs beside the control loop rather than inside it.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <vector>

#include "proprio/core/monitor.h"
#include "proprio/core/rise.h"
#include "proprio/localization/contact_tracker.h"
#include "proprio/localization/localization.h"
#include "proprio/localization/localization_method.h"

namespace proprio {

struct EventLocalizerOptions {
  LocalizationMethod method = LocalizationMethod::kSurface;
  LocalizerOptions localizer;
  /// While an event lasts, a new estimate at most this often, s.
  double period_s = 0.05;
  /// Surface and track methods: measure the noise of τ_ext per joint on the quiet samples (0.3 s or
  /// more from any event; an exponential mean of τ_ext² over noise_window_s) and hand it to the
  /// localizer (LocalizerOptions::noise.joint_nm) once noise_min_s of quiet samples were seen;
  /// before that, the options' own joint_noise_nm.
  bool measure_noise = true;
  double noise_window_s = 10.0;
  double noise_min_s = 2.0;
  /// The final estimate uses the mean τ_ext over the samples within this of the torque peak, s
  /// (as `proprio localize --average`, 20 ms; the estimate's noise lies mostly above 100 Hz);
  /// 0: the peak sample alone. At most kRing samples before the peak are kept.
  double average_s = 0.02;
  /// Subtracted from τ_ext before every estimate of an event: its mean over the window before
  /// the event (as `proprio localize --baseline`; window_s 0: none). With it, the noise
  /// measured is that of τ_ext less its baseline at each quiet sample. The window holds at
  /// most the last kRing samples (1 s at 1 kHz).
  TorqueBaseline baseline;
  /// How each event's rise is measured (ContactEstimate::rise_s, from rise.window_s after its
  /// start; rise.observer_gain defaults to the default monitor's: set it to observerLagGain of
  /// the monitor's options for any other).
  RiseOptions rise;
  static constexpr int kRing = 1024;
};

/// Checks the event localizer's options (the method: surface, paper or track, the event method
/// being offline only; LocalizerOptions by checkOptions, the periods, the
/// windows (the baseline's window and gap at most 10 s, average_s and the rise's window at most
/// 1 s, its hard_below_s at most 10 s), the rise's settings) and the thresholds it is given: its
/// constructor calls it.
/// @param options the options
/// @param thresholds the monitor's thresholds, one positive value per joint
/// @param dof the robot's joints
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const EventLocalizerOptions& options, const JointVector& thresholds, int dof);

/// Contact point and force of each event in the stream: the surface localizer at the event's
/// start, every period_s while it lasts, and at its torque peak when it ends. With method
/// track, the contact tracker is given every sample of the event from its first over threshold
/// (less the baseline) to its end (the first below, as localizeEvents), and its estimate from
/// the samples so far is the one made; the surface method's where no block is scored yet.
/// Allocation-free per sample.
class EventLocalizer {
 public:
  /// @param model the robot
  /// @param thresholds the monitor's (CollisionMonitor::options().detector.thresholds), to find
  ///   each event's torque peak
  /// @param options the localizer's options, the period and the averaging window
  /// @throws proprio::Error when checkOptions refuses them
  EventLocalizer(const RobotModel& model, const JointVector& thresholds,
                 const EventLocalizerOptions& options = {});
  ~EventLocalizer();

  /// After each CollisionMonitor::update with the same sample.
  /// @param sample the sample the monitor was given
  /// @param out what the monitor returned for it
  /// @return true when a new estimate was made (estimate() holds it): at the start, every
  ///   period_s while the event lasts, and at its end (then at the event's torque peak, from the
  ///   mean τ_ext within average_s of it)
  bool update(const Sample& sample, const MonitorOutput& out);
  /// @return the last estimate made
  const ContactEstimate& estimate() const { return estimate_; }
  /// @return the time of the current (or last) event's torque peak so far, s: where the final
  ///   estimate is
  double peakTime() const { return peak_t_; }
  /// @return the current (or last) event's rise, s: NaN until RiseOptions::window_s after its
  ///   start (or its end, if sooner), and when it could not be measured
  double rise() const { return rise_s_; }
  /// @return the measured noise per joint, N·m (empty until noise_min_s of quiet samples)
  JointVector jointNoise() const;
  /// Forgets the current event (not the measured noise).
  void reset();

 private:
  EventLocalizerOptions options_;
  JointVector inv_thresholds_;
  std::unique_ptr<PaperLocalizer> paper_;
  std::unique_ptr<SurfaceLocalizer> surface_;
  std::unique_ptr<ContactTracker> tracker_;
  // The next sample (by seq) the tracker is given: a sample under every threshold waits until
  // the torque rises again (the event goes on) or the event ends (those up to its end).
  long tracked_seq_ = 0;
  void track(long until);
  double sampleRate() const;  // Hz, from the ring's times, to the nearest Hz
  ContactEstimate estimate_;
  double last_t_ = 0.0;
  double peak_ratio_ = -1.0;
  JointVector peak_q_, peak_tau_;
  // The last kRing samples' τ_ext, q and times, and the sum of τ_ext within average_s of the
  // peak. (On the heap, allocated once: 1024 samples.)
  std::vector<JointVector> ring_tau_, ring_q_;
  std::vector<double> ring_t_;
  long seq_ = 0;  // samples pushed; sample k sits at k % kRing
  void push(const Sample& sample, const JointVector& tau_ext);
  JointVector& ringTau(long seq);
  double ringT(long seq) const;
  // The event's torque peak at ring sample k (its ratio to the thresholds), the mean around it
  // from the samples within average_s of it seen so far; and the peak among the samples from the
  // event's first over threshold to the one that announced it.
  void setPeak(long k, double ratio);
  void peakSinceStart();
  JointVector peak_sum_;
  int peak_count_ = 0;
  double peak_t_ = 0.0;
  // The noise estimate: an exponential mean of τ_ext² over quiet samples, fed by blocks of
  // 0.3 s that enter it only once the next block passed without an event (so the rise before
  // an event is announced stays out).
  struct Block {
    JointVector sum2;  // Σ τ_ext² dt
    double s = 0.0;
  };
  JointVector noise2_;
  Block current_, previous_;
  double quiet_s_ = 0.0, last_t_quiet_ = 0.0, last_event_t_ = -1e300;
  bool quiet_before_ = false;
  // The baseline: the sum and count of the ring's samples within the baseline window before
  // the newest sample (a sliding window: [tail, head] of the ring), and the baseline of the
  // current event.
  JointVector window_sum_, baseline_, baseline_sum_;
  long window_head_ = 0, window_tail_ = 0;  // samples [tail, head) by seq
  void endWindow(double t_end);
  double last_event_end_ = -1e300;
  void slideWindow(double t);
  void startBaseline(double t_start);
  void addQuiet(const Sample& sample, const JointVector& tau_ext);
  void localize(const JointVector& q, const JointVector& tau_ext, bool warm);
  // The rise: the event's first sample (by seq), the first sample after the previous event,
  // and whether it was measured yet.
  long first_seq_ = 0, after_event_seq_ = 0;
  bool rise_measured_ = false;
  double rise_s_ = std::numeric_limits<double>::quiet_NaN();
  void startRise(double t_start);
  void measureRise(double t, const Event& event, bool ended);
  long firstSeqAfter(double t) const;  // the oldest seq in the ring whose time is after t
};

}  // namespace proprio
