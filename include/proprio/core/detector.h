// The paper's threshold detector (|τ_ext,i| > th_i on any joint) made into events: hysteresis,
// a minimum duration and a release hold so that one contact gives one event, the duration
// class, and the paper's threshold link isolation (the most distal joint over its threshold).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string_view>

#include "proprio/core/types.h"

namespace proprio {

/// Thresholds from the estimate's own noise, measured on its quiet samples while running
/// (AdaptiveThresholds): a stated multiple of a robust spread per joint, above a floor, on
/// τ_ext less its quiet mean (the pose's offset: the model's error).
struct AdaptiveThresholdOptions {
  /// Unset: the robot's default (RobotDefaults::adaptive_thresholds, from robot.json).
  std::optional<bool> enabled;
  /// th_j = max(floor_j, multiple · σ_j), σ_j = 1.2533 × the mean absolute deviation of
  /// τ_ext,j from its quiet mean μ_j (the standard deviation for Gaussian noise; deviations are
  /// clipped at 4 σ_j, so that an outlier moves it little).
  double multiple = 6.0;
  /// floor_j = floor_fraction × the joint's torque limit (the fixed threshold where the model
  /// gives no finite limit), unless floor_nm gives it, N·m.
  double floor_fraction = 0.005;
  JointVector floor_nm;
  /// μ and σ are exponential means over this much quiet time (a running mean before), s.
  double window_s = 10.0;
  /// Quiet time before the adaptive thresholds are used; the fixed ones until then, s.
  double warmup_s = 2.0;
  /// Samples are learned from in blocks of this length, and a block only once the next one
  /// also ended quiet (no event, nothing over threshold): the rise before a contact is
  /// announced stays out, s.
  double block_s = 0.3;
  /// Detect on |τ_ext − μ| (the pose's offset removed), not on |τ_ext|.
  bool remove_offset = true;
  /// An event whose largest |τ_ext,j − μ_j| / th_j has stayed below settle_fraction of its
  /// peak for settle_s has settled at a new offset (a torque sensor's hysteresis after a
  /// touch, a hand left resting lightly): μ is re-taken as the mean over that time, so the
  /// event ends (at the stretch's first sample: the 0.3 s below the fraction are already
  /// longer than a release hold). A static load keeps most of its peak and is not touched.
  /// settle_s 0: never.
  /// Each such shift of μ_j also lifts th_j to at least hysteresis_multiple × the largest shift
  /// seen on that joint (forgotten over window_s of quiet time): an offset that moves by that
  /// much after a contact is not a contact.
  double settle_fraction = 0.3;
  double settle_s = 0.3;
  double hysteresis_multiple = 2.0;
  /// Learned thresholds hold at the speeds they were learned at: a model's error grows with
  /// the motion, so thresholds learned while the arm stood would call its first motion a
  /// contact (found on a simulated Kinova Gen3 that stood for its first 2 s,
  /// docs/results/README.md). Once the arm, outside an event, moves faster than speed_factor × the
  /// fastest speed of the samples σ was learned from (max_j |q̇_j|, forgotten over window_s of quiet
  /// time) and faster than rest_speed, σ warms up again (a running mean over the quiet samples from
  /// then on, as at the start) and no threshold is below the fixed one until warmup_s of them
  /// were learned. speed_factor 0: off (as earlier).
  double speed_factor = 2.0;
  double rest_speed = 0.05;  ///< rad/s: an arm slower than this stands
};

struct DetectorOptions {
  /// Threshold on |τ_ext,i|, N·m (size = dof). With adaptive thresholds: those used until
  /// they are ready.
  JointVector thresholds;
  /// The robot's default unless set (the iiwa 14: off, the paper's fixed thresholds; the Panda:
  /// on).
  AdaptiveThresholdOptions adaptive;
  /// An event ends once every |τ_ext,i| stays below release_ratio·th_i (hysteresis).
  double release_ratio = 0.7;
  /// An over-threshold stretch is announced as an event once it has lasted this long, s.
  double min_duration_s = 0.01;
  /// Or sooner, once its evidence ∫ (max_i |τ_ext,i| / th_i − 1) dt reaches this, s (the
  /// trapezoid between its samples, so never at its first sample): a strike twice over its
  /// threshold is announced within about this long, a stretch just over it after
  /// min_duration_s as before. 0: off. The default was chosen on simulated force pushes and
  /// strikes (seeds 501–506, iiwa 14 and Panda, 1 kHz and 100 Hz) for no false alarm in their
  /// free motion; docs/results/README.md measures it on other seeds.
  double announce_evidence_s = 0.001;
  /// Below-release stretches shorter than this do not end the event, s.
  double release_hold_s = 0.15;
  /// Events longer than this are "continuous", shorter ones "single", s (the paper: 1 s).
  double continuous_after_s = 1.0;
  /// Two levels (the convention of Franka's lower and upper collision thresholds): an event is
  /// a contact from its announcement and becomes a collision (what a reaction answers) once some
  /// |τ_ext,i| exceeds its collision threshold: collision_thresholds when given (N·m, size =
  /// dof), else collision_ratio × the thresholds in force (the adaptive ones once ready). With
  /// ratio 1 and no collision thresholds (the default) there is one level: every event is a
  /// collision from its announcement.
  double collision_ratio = 1.0;
  JointVector collision_thresholds;
  bool twoLevels() const { return collision_ratio > 1.0 || collision_thresholds.size() > 0; }
};

struct Event {
  static constexpr double kOpen = std::numeric_limits<double>::quiet_NaN();
  int id = 0;                ///< 1, 2, ... in order of detection
  double t_start = 0.0;      ///< first sample over threshold, s
  double t_detect = 0.0;     ///< when it was announced (t_start + min duration), s
  double t_end = kOpen;      ///< first sample of the release that ended it; NaN while ongoing
  int link = 0;              ///< threshold isolation: most distal joint over threshold (1..n)
  JointVector peak_tau_ext;  ///< per joint, the signed τ_ext of largest magnitude, N·m
  double peak_ratio = 0.0;   ///< max over joints and time of |τ_ext,i| / th_i
  double t_peak = 0.0;       ///< time of peak_ratio, s
  /// It reached the collision level (DetectorOptions::collision_ratio), at t_collision (NaN
  /// before); with one level, at its announcement.
  bool collision = false;
  double t_collision = kOpen;
  bool two_levels = false;  ///< the detector ran with a collision level above the contact level
  bool ongoing() const { return std::isnan(t_end); }
  /// @param t_now the time now, s (used while the event is ongoing)
  /// @return how long the event lasted, or has lasted so far, s
  double duration(double t_now) const { return (ongoing() ? t_now : t_end) - t_start; }
};

/// An event's classes as the learned models decide them (learned.h), each null until decided;
/// where they give no hardness, the event's rise may (rise.h, withRiseHardness).
struct EventClasses {
  const char* hardness = nullptr;  ///< "hard" / "soft"
  const char* motion = nullptr;    ///< "static" / "dynamic"
  const char* intent = nullptr;    ///< "accidental" / "intended"
  /// Where hardness came from: "model" (the learned class) or "rise" (the event's rise against
  /// RiseOptions::hard_below_s); null when hardness is, or when not said.
  const char* hardness_from = nullptr;
};

/// The two words a class takes, as EventClasses and the reaction policy's rules spell them.
/// @param cls "hardness", "motion" or "intent"
/// @return {"hard", "soft"}, {"static", "dynamic"} or {"accidental", "intended"}; {nullptr,
///   nullptr} for another name
std::array<const char*, 2> classValues(std::string_view cls);

enum class Transition : std::uint8_t { kNone, kStarted, kEnded };

struct DetectionState {
  bool in_collision = false;    ///< an announced event is ongoing
  bool over_threshold = false;  ///< this sample: any |τ_ext,i| > th_i
  int link = 0;                 ///< this sample: most distal joint over threshold, 0 if none
  Transition transition = Transition::kNone;
  bool collision = false;  ///< the ongoing event has reached the collision level
  bool escalated = false;  ///< it did at this sample (with one level: at kStarted)
};

/// Checks every field of a DetectorOptions (ThresholdDetector calls it): each threshold and
/// collision threshold in (0, 1e6] N·m, release_ratio in (0, 1], collision_ratio in [1, 1e6],
/// min_duration_s, release_hold_s and announce_evidence_s in [0, 3600] s, continuous_after_s in
/// (0, 1e6] s, and the adaptive options (whether or not they are enabled). The thresholds' count
/// against the robot's joints is withModelDefaults' check.
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const DetectorOptions& options);

/// Checks every field of an AdaptiveThresholdOptions (whether or not they are enabled): the
/// monitor and AdaptiveThresholds call it. multiple in (0, 1e6], floor_fraction in (0, 1],
/// warmup_s and speed_factor in [0, 1e6].
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const AdaptiveThresholdOptions& options);

/// The adaptive thresholds' state: constructed once, allocation-free per sample.
class AdaptiveThresholds {
 public:
  /// @param options the noise multiple, floor, warm-up and offset handling
  /// @param fixed the thresholds until ready, N·m
  /// @param floor no threshold below this, per joint, N·m
  /// @throws proprio::Error on bad options
  AdaptiveThresholds(const AdaptiveThresholdOptions& options, const JointVector& fixed,
                     const JointVector& floor);
  /// What the detector is to compare with the thresholds.
  /// @param tau_ext the estimate, N·m
  /// @param[out] out τ_ext less the quiet mean (once ready and with remove_offset), else τ_ext
  void residual(const JointVector& tau_ext, JointVector& out) const;
  /// After the detector saw this sample: learn from it if it is quiet; in an event, watch
  /// whether it settled (settle_s); outside one, whether the arm moves faster than σ was learned
  /// at (speed_factor).
  /// @param t the sample's time, s
  /// @param tau_ext the estimate, N·m
  /// @param state what the detector made of it
  /// @param event_peak_ratio the event's peak ratio so far (in an event)
  /// @param speed the arm's speed, max_j |q̇_j|, rad/s (0 where unknown)
  /// @return whether the event settled at this sample (μ re-taken): the contact is over, and
  ///   the event ends at settleStart()
  bool learn(double t, const JointVector& tau_ext, const DetectionState& state,
             double event_peak_ratio = 0.0, double speed = 0.0);
  /// Before the detector sees a sample outside an announced event: an arm moving faster than σ
  /// was learned at warms σ up again at once (speed_factor), so that a stretch the faster
  /// motion's noise puts over the old thresholds is not announced (on its evidence) before
  /// learn() sees the speed.
  /// @param speed the arm's speed, max_j |q̇_j|, rad/s
  void watchSpeedBefore(double speed) {
    if (!held_) watchSpeed(speed);
  }
  /// @return the first sample of the stretch an event last settled over (learn returned
  ///   true), s
  double settleStart() const { return settle_start_; }
  /// @return whether enough quiet time was seen (warmup_s) for the learned thresholds
  bool ready() const { return quiet_s_ >= options_.warmup_s; }
  /// @return the thresholds in force, N·m
  const JointVector& thresholds() const { return thresholds_; }
  /// @return the quiet mean μ per joint, N·m
  const JointVector& offset() const { return mean_; }
  /// @return the largest shift of μ_j at a settled event so far, N·m
  const JointVector& hysteresis() const { return hysteresis_; }
  /// @return σ_j, N·m (zeros before any block was learned)
  JointVector sigma() const { return kMadToSigma * absdev_; }
  /// @return whether σ is warming up again after the arm moved faster than it was learned at
  ///   (speed_factor): the fixed thresholds bound the learned ones meanwhile
  bool rewarming() const { return rewarming_; }
  /// @return the fastest speed learned from (forgotten over window_s of quiet time), rad/s
  double learnedSpeed() const { return learned_speed_; }
  /// Until a sample at or after `t_until`, learn nothing and keep every threshold at or above
  /// the fixed one: the arm moves otherwise than σ was learned on (a reaction, see
  /// CollisionMonitor::setReacting). A later call extends the hold, an earlier one does not
  /// shorten it.
  /// @param t_until the first sample time the hold no longer covers, s
  void holdUntil(double t_until);
  void reset();

  static constexpr double kMadToSigma = 1.2533;  // sqrt(pi / 2)

 private:
  AdaptiveThresholdOptions options_;
  JointVector fixed_, floor_, thresholds_;
  JointVector mean_, absdev_;
  struct Block {
    JointVector sum, abs_sum;
    double s = 0.0;
    double speed = 0.0;  // the fastest of its samples
  };
  double learned_speed_ = 0.0, sigma_s_ = 0.0;  // sigma_s_: quiet time σ was learned over
  bool rewarming_ = false;
  double held_until_ = -std::numeric_limits<double>::infinity();
  bool held_ = false;
  void watchSpeed(double speed);
  Block current_, previous_;
  JointVector settle_sum_, hysteresis_;
  double settle_time_ = 0.0, settle_start_ = 0.0;
  double quiet_s_ = 0.0, last_t_ = 0.0;
  bool settle(double t, double dt, const JointVector& tau_ext, double event_peak_ratio);
  bool have_last_ = false;
  void commit(const Block& b);
  void updateThresholds();
  void clearBlocks();
};

/// The paper's threshold rule made into events: hysteresis, minimum duration, release hold,
/// two levels.
class ThresholdDetector {
 public:
  /// @param options thresholds, ratios and durations
  /// @throws proprio::Error if the thresholds are missing, non-positive or non-finite
  explicit ThresholdDetector(const DetectorOptions& options);
  /// One sample. Allocation-free.
  /// @param t its time, s
  /// @param tau_ext the estimate (or residual) to compare with the thresholds, N·m
  /// @return the state; the event that started or ended at this sample, or is ongoing, is
  ///   event()
  DetectionState update(double t, const JointVector& tau_ext);
  void reset();
  /// Ends the ongoing event now if every |τ_ext,i| is below its release level (what the
  /// monitor asks once AdaptiveThresholds says the event settled): its t_end is given, the
  /// state reports the end. Nothing without an ongoing event. Allocation-free.
  /// @param t_end the first sample of the stretch that ended it, s
  /// @param tau_ext this sample's estimate (or residual), N·m
  /// @param[in,out] state this sample's state, made to report the end
  void endIfReleased(double t_end, const JointVector& tau_ext, DetectionState& state);
  /// Replaces the thresholds (e.g. AdaptiveThresholds'); allocation-free.
  /// @param thresholds the same size, positive, N·m
  void setThresholds(const JointVector& thresholds) { options_.thresholds = thresholds; }
  /// @return the current event, or the last one that ended
  const Event& event() const { return event_; }
  /// @return the options it runs with
  const DetectorOptions& options() const { return options_; }

 private:
  bool overCollisionLevel(const JointVector& tau_ext) const;
  bool belowRelease(const JointVector& tau_ext) const;
  DetectorOptions options_;
  Event event_;
  Event candidate_;
  bool candidate_active_ = false;
  double candidate_evidence_ = 0.0;          // ∫ (ratio − 1) dt over the candidate so far, s
  double last_excess_ = 0.0, last_t_ = 0.0;  // the previous sample's ratio − 1 and time
  bool active_ = false;
  bool releasing_ = false;
  double release_start_ = 0.0;
  int next_id_ = 1;
};

}  // namespace proprio
