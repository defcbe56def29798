#include <cmath>
#include <string>

#include "core/util/option_check.h"
#include "proprio/core/detector.h"
#include "proprio/core/error.h"

namespace proprio {

void checkOptions(const DetectorOptions& o) {
  const char* const who = "detector";
  const JointVector& th = o.thresholds;
  for (int j = 0; j < th.size(); ++j)
    detail::requireIn(who, "thresholds of joint " + std::to_string(j + 1), th[j], 0.0, 1e6, true);
  const JointVector& ct = o.collision_thresholds;
  if (ct.size() != 0 && th.size() != 0 && ct.size() != th.size())
    throw Error("detector: " + std::to_string(ct.size()) + " collision thresholds for " +
                std::to_string(th.size()) + " joints");
  for (int j = 0; j < ct.size(); ++j)
    detail::requireIn(who, "collision_thresholds of joint " + std::to_string(j + 1), ct[j], 0.0,
                      1e6, true);
  detail::requireIn(who, "release_ratio", o.release_ratio, 0.0, 1.0, true);
  detail::requireIn(who, "collision_ratio", o.collision_ratio, 1.0, 1e6);
  detail::requireIn(who, "min_duration_s", o.min_duration_s, 0.0, 3600.0);
  detail::requireIn(who, "release_hold_s", o.release_hold_s, 0.0, 3600.0);
  detail::requireIn(who, "continuous_after_s", o.continuous_after_s, 0.0, 1e6, true);
  detail::requireIn(who, "announce_evidence_s", o.announce_evidence_s, 0.0, 3600.0);
  checkOptions(o.adaptive);
}

ThresholdDetector::ThresholdDetector(const DetectorOptions& options) : options_(options) {
  const auto& th = options.thresholds;
  if (th.size() == 0) throw Error("detector: no thresholds given");
  checkOptions(options);
  event_.peak_tau_ext.setZero(th.size());
  candidate_.peak_tau_ext.setZero(th.size());
  event_.t_end = 0.0;  // no event yet: not "ongoing"
}

// Whether some |τ_ext,i| exceeds its collision threshold (explicit, or the ratio's).
bool ThresholdDetector::overCollisionLevel(const JointVector& tau_ext) const {
  const auto& th = options_.thresholds;
  const auto& ct = options_.collision_thresholds;
  for (int j = 0; j < th.size(); ++j) {
    const double level = ct.size() != 0 ? ct[j] : options_.collision_ratio * th[j];
    if (std::abs(tau_ext[j]) > level) return true;
  }
  return false;
}

void ThresholdDetector::reset() {
  active_ = false;
  candidate_active_ = false;
  releasing_ = false;
  event_.t_end = 0.0;
}

bool ThresholdDetector::belowRelease(const JointVector& tau_ext) const {
  const auto& th = options_.thresholds;
  for (int j = 0; j < th.size(); ++j)
    if (!(std::abs(tau_ext[j]) < options_.release_ratio * th[j])) return false;
  return true;
}

void ThresholdDetector::endIfReleased(double t_end, const JointVector& tau_ext,
                                      DetectionState& state) {
  if (!active_ || !belowRelease(tau_ext)) return;
  event_.t_end = t_end;
  active_ = false;
  releasing_ = false;
  state.transition = Transition::kEnded;
  state.in_collision = false;
  state.collision = false;
}

DetectionState ThresholdDetector::update(double t, const JointVector& tau_ext) {
  const auto& th = options_.thresholds;
  const int n = static_cast<int>(th.size());
  DetectionState st;
  bool below_release = true;
  double ratio_max = 0.0;
  for (int j = 0; j < n; ++j) {
    const double ratio = std::abs(tau_ext[j]) / th[j];
    if (ratio > 1.0) {
      st.over_threshold = true;
      st.link = j + 1;  // the most distal joint over its threshold names the link
    }
    if (ratio >= options_.release_ratio) below_release = false;
    ratio_max = std::max(ratio_max, ratio);
  }

  // Track the peak of whatever stretch is being watched (candidate or announced event).
  auto track = [&](Event& e) {
    for (int j = 0; j < n; ++j)
      if (std::abs(tau_ext[j]) > std::abs(e.peak_tau_ext[j])) e.peak_tau_ext[j] = tau_ext[j];
    if (ratio_max > e.peak_ratio) {
      e.peak_ratio = ratio_max;
      e.t_peak = t;
    }
    if (st.link > e.link) e.link = st.link;
  };

  if (!active_) {
    if (st.over_threshold) {
      if (!candidate_active_) {
        candidate_active_ = true;
        candidate_.t_start = t;
        candidate_.link = 0;
        candidate_.peak_ratio = 0.0;
        candidate_.peak_tau_ext.setZero(n);
        candidate_evidence_ = 0.0;
      } else {
        candidate_evidence_ += 0.5 * (last_excess_ + ratio_max - 1.0) * (t - last_t_);
      }
      last_excess_ = ratio_max - 1.0;
      last_t_ = t;
      track(candidate_);
      const bool evident =
          options_.announce_evidence_s > 0.0 && candidate_evidence_ >= options_.announce_evidence_s;
      if (t - candidate_.t_start >= options_.min_duration_s || evident) {
        // Announce: the candidate becomes the event.
        event_.id = next_id_++;
        event_.t_start = candidate_.t_start;
        event_.t_detect = t;
        event_.t_end = Event::kOpen;
        event_.link = candidate_.link;
        event_.peak_tau_ext = candidate_.peak_tau_ext;
        event_.peak_ratio = candidate_.peak_ratio;
        event_.t_peak = candidate_.t_peak;
        event_.collision = false;
        event_.t_collision = Event::kOpen;
        event_.two_levels = options_.twoLevels();
        candidate_active_ = false;
        active_ = true;
        releasing_ = false;
        st.transition = Transition::kStarted;
      }
    } else {
      candidate_active_ = false;  // too short: a spike, not a contact
    }
  } else {
    track(event_);
    if (below_release) {
      if (!releasing_) {
        releasing_ = true;
        release_start_ = t;
      }
      if (t - release_start_ >= options_.release_hold_s) {
        event_.t_end = release_start_;
        active_ = false;
        releasing_ = false;
        st.transition = Transition::kEnded;
      }
    } else {
      releasing_ = false;
    }
  }
  // At the announcement the whole stretch so far counts (a strike's peak may come first).
  if (active_ && !event_.collision &&
      overCollisionLevel(st.transition == Transition::kStarted ? event_.peak_tau_ext : tau_ext)) {
    event_.collision = true;
    event_.t_collision = t;
    st.escalated = true;
  }
  st.in_collision = active_;
  st.collision = active_ && event_.collision;
  return st;
}

std::array<const char*, 2> classValues(std::string_view cls) {
  if (cls == "hardness") return {"hard", "soft"};
  if (cls == "motion") return {"static", "dynamic"};
  if (cls == "intent") return {"accidental", "intended"};
  return {nullptr, nullptr};
}

}  // namespace proprio
