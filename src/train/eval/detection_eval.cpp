#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "proprio/core/dynamics.h"
#include "proprio/train/evaluation.h"
#include "train/eval/stats.h"

namespace proprio {

namespace {
struct Span {
  double start, end;
  int link;
};
}  // namespace

std::map<int, TruthTorque> truthTorqueRatio(const RobotModel& model, const Recording& rec,
                                            const JointVector& thresholds) {
  std::map<int, TruthTorque> truth;
  if (!rec.meta.labelled) return truth;
  Dynamics dyn(model);
  PointJacobian J;
  std::set<int> with_torque;
  for (size_t i = 0; i < rec.samples.size() && i < rec.truth.size(); ++i) {
    const TruthSample& ts = rec.truth[i];
    if (ts.event <= 0) continue;
    TruthTorque& t = truth[ts.event];
    if (t.hardness.empty()) t.hardness = ts.hardness;
    if (!ts.has_point || !ts.has_force || ts.link < 1 || ts.link > model.dof()) continue;
    dyn.updateKinematics(rec.samples[i].q);
    dyn.pointJacobianWorld(ts.link, ts.point, J);
    const JointVector tau = J.transpose() * ts.force;
    with_torque.insert(ts.event);
    const double ratio = tau.cwiseAbs().cwiseQuotient(thresholds).maxCoeff();
    t.peak_ratio = std::max(t.peak_ratio, ratio);
    if (ratio >= 1.0 && std::isnan(t.t_cross)) t.t_cross = rec.samples[i].t;
  }
  // Events labelled without a point or force tell nothing of their torque.
  for (auto it = truth.begin(); it != truth.end();)
    it = with_torque.count(it->first) ? std::next(it) : truth.erase(it);
  return truth;
}

DetectionMetrics evaluateDetection(const Recording& rec, const std::vector<Event>& events,
                                   const std::vector<char>& predicted,
                                   const DetectionEvaluationOptions& options,
                                   const std::map<int, TruthTorque>& truth_ratio) {
  DetectionMetrics m;
  m.hours = rec.duration() / 3600.0;
  m.detected_events = static_cast<int>(events.size());
  const bool labelled = rec.meta.labelled && rec.truth.size() == rec.samples.size();
  if (!labelled) return m;

  // Ground-truth events: the samples carrying each event id (their first and last time).
  std::map<int, Span> truth;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const TruthSample& ts = rec.truth[i];
    if (ts.event <= 0) continue;
    auto [it, inserted] =
        truth.try_emplace(ts.event, Span{rec.samples[i].t, rec.samples[i].t, ts.link});
    if (!inserted) it->second.end = rec.samples[i].t;
  }
  // Contact intervals regardless of ids (a recording may mark contact without event ids).
  std::vector<Span> contact;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    if (!rec.truth[i].contact) continue;
    const double t = rec.samples[i].t;
    const double gap = i > 0 ? t - rec.samples[i - 1].t : 0.0;
    if (contact.empty() || !rec.truth[i - 1].contact || gap > 0.5)
      contact.push_back({t, t, rec.truth[i].link});
    else
      contact.back().end = t;
  }
  if (truth.empty())
    for (size_t k = 0; k < contact.size(); ++k) truth[static_cast<int>(k + 1)] = contact[k];

  // One-to-one matching, in time order: a true event is found by the earliest detected event
  // not used yet that starts within [start − tol, end + tol]. A detection that started long
  // before the contact (a stuck alarm) or that already matched another contact does not count.
  const double tol = options.match_tolerance_s;
  auto overlaps = [&](const Event& e, const Span& s) {
    const double e_end = e.ongoing() ? rec.samples.back().t : e.t_end;
    return e.t_start <= s.end + tol && e_end >= s.start;
  };
  std::vector<char> used(events.size(), 0);
  std::vector<double> delays;
  int link_right = 0, detectable_found = 0, hard_found = 0;
  if (!truth_ratio.empty()) m.detectable_events = 0;
  m.truth_events = static_cast<int>(truth.size());
  std::vector<std::pair<int, Span>> ordered(truth.begin(), truth.end());
  std::sort(ordered.begin(), ordered.end(),
            [](const auto& a, const auto& b) { return a.second.start < b.second.start; });
  for (const auto& [id, span] : ordered) {
    const Event* first = nullptr;
    for (size_t k = 0; k < events.size() && !first; ++k) {
      const Event& e = events[k];
      if (!used[k] && e.t_start >= span.start - tol && e.t_start <= span.end + tol) {
        first = &e;
        used[k] = 1;
      }
    }
    const auto it = truth_ratio.find(id);
    const bool detectable = it != truth_ratio.end() && it->second.peak_ratio >= 1.0;
    m.detectable_events += detectable ? 1 : 0;
    const bool hard = it != truth_ratio.end() && it->second.hardness == "hard" &&
                      it->second.peak_ratio >= kObservableRatio;
    if (hard) {
      ++m.hard_observable_events;
      m.hard_bound_delays_ms.push_back((it->second.t_cross - span.start) * 1000.0);
    }
    if (!first) {
      ++m.missed_events;
      continue;
    }
    detectable_found += detectable ? 1 : 0;
    ++m.detected_truth_events;
    delays.push_back(std::max(0.0, first->t_detect - span.start) * 1000.0);
    if (hard) {
      ++hard_found;
      m.hard_delays_ms.push_back(delays.back());
    }
    if (span.link > 0) {
      ++m.link_evaluated;
      link_right += first->link == span.link ? 1 : 0;
    }
  }
  for (const Event& e : events) {
    bool any = false;
    for (const Span& s : contact) any = any || overlaps(e, s);
    m.false_alarms += any ? 0 : 1;
  }
  m.event_recall = m.truth_events ? static_cast<double>(m.detected_truth_events) / m.truth_events
                                  : std::numeric_limits<double>::quiet_NaN();
  m.false_alarms_per_hour = m.hours > 0 ? m.false_alarms / m.hours : 0.0;
  m.detectable_recall = m.detectable_events > 0
                            ? static_cast<double>(detectable_found) / m.detectable_events
                            : std::numeric_limits<double>::quiet_NaN();
  m.hard_observable_recall = m.hard_observable_events > 0
                                 ? static_cast<double>(hard_found) / m.hard_observable_events
                                 : std::numeric_limits<double>::quiet_NaN();
  m.hard_delay_ms_median = stats::quantile(m.hard_delays_ms, 0.5);
  m.hard_delay_ms_p95 = stats::quantile(m.hard_delays_ms, 0.95);
  m.hard_bound_ms_median = stats::quantile(m.hard_bound_delays_ms, 0.5);
  m.hard_bound_ms_p95 = stats::quantile(m.hard_bound_delays_ms, 0.95);
  m.delay_ms_median = stats::quantile(delays, 0.5);
  m.delay_ms_p95 = stats::quantile(delays, 0.95);
  m.delays_ms = delays;
  m.link_accuracy = m.link_evaluated ? static_cast<double>(link_right) / m.link_evaluated
                                     : std::numeric_limits<double>::quiet_NaN();
  m.frames = static_cast<long>(std::min(predicted.size(), rec.samples.size()));
  m.frame_accuracy = frameAccuracy(rec, predicted);
  return m;
}

double frameAccuracy(const Recording& rec, const std::vector<char>& predicted) {
  const size_t n = std::min({predicted.size(), rec.samples.size(), rec.truth.size()});
  long right = 0;
  for (size_t i = 0; i < n; ++i) right += (predicted[i] != 0) == rec.truth[i].contact ? 1 : 0;
  return n ? static_cast<double>(right) / static_cast<double>(n)
           : std::numeric_limits<double>::quiet_NaN();
}

RecordingSummary summarize(const Recording& rec, double continuous_after_s) {
  RecordingSummary sum;
  sum.scenario = rec.meta.scenario;
  sum.minutes = rec.duration() / 60.0;
  sum.samples = static_cast<long>(rec.samples.size());
  sum.trajectories = static_cast<int>(std::set<long long>(rec.traj.begin(), rec.traj.end()).size());
  sum.events_per_link.assign(static_cast<size_t>(rec.meta.joints + 1), 0);
  struct Info {
    double start, end, peak;
    int link;
    std::string hardness, motion, intent;
  };
  std::map<int, Info> events;
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    const TruthSample& t = rec.truth[i];
    if (t.event <= 0) continue;
    const double ti = rec.samples[i].t;
    auto [it, inserted] =
        events.try_emplace(t.event, Info{ti, ti, 0.0, t.link, t.hardness, t.motion, t.intent});
    Info& e = it->second;
    e.end = ti;
    if (t.has_force && t.force.norm() > e.peak) {
      e.peak = t.force.norm();
      e.link = t.link;
    }
  }
  std::vector<double> peaks;
  for (const auto& [id, e] : events) {
    ++sum.events;
    (e.end - e.start > continuous_after_s ? sum.continuous : sum.single) += 1;
    if (e.link >= 1 && e.link < static_cast<int>(sum.events_per_link.size()))
      ++sum.events_per_link[static_cast<size_t>(e.link)];
    peaks.push_back(e.peak);
    ++sum.hardness[e.hardness.empty() ? "-" : e.hardness];
    ++sum.motion[e.motion.empty() ? "-" : e.motion];
    ++sum.intent[e.intent.empty() ? "-" : e.intent];
  }
  if (!peaks.empty()) {
    sum.force_min_n = *std::min_element(peaks.begin(), peaks.end());
    sum.force_max_n = *std::max_element(peaks.begin(), peaks.end());
    sum.force_median_n = stats::quantile(peaks, 0.5);
  }
  return sum;
}

namespace {

// Per joint, τ_ext (its magnitude with `magnitude`) at the samples noContactQuantile uses.
std::vector<std::vector<double>> noContactValues(const Recording& rec,
                                                 const std::vector<JointVector>& tau_ext,
                                                 double skip_after_contact_s, bool magnitude) {
  const int n = rec.meta.joints;
  std::vector<std::vector<double>> per_joint(static_cast<size_t>(n));
  double last_contact = -1e300;
  const double t0 = rec.samples.empty() ? 0.0 : rec.samples.front().t;
  for (size_t i = 0; i < rec.samples.size() && i < tau_ext.size(); ++i) {
    const double t = rec.samples[i].t;
    if (i < rec.truth.size() && rec.truth[i].contact) {
      last_contact = t;
      continue;
    }
    if (t - t0 < 0.5 || t - last_contact < skip_after_contact_s) continue;
    for (int j = 0; j < n; ++j)
      per_joint[static_cast<size_t>(j)].push_back(magnitude ? std::abs(tau_ext[i][j])
                                                            : tau_ext[i][j]);
  }
  return per_joint;
}

}  // namespace

JointVector noContactQuantile(const Recording& rec, const std::vector<JointVector>& tau_ext,
                              double q, double skip_after_contact_s, long* samples_used) {
  const auto per_joint = noContactValues(rec, tau_ext, skip_after_contact_s, true);
  const int n = static_cast<int>(per_joint.size());
  if (samples_used) *samples_used = per_joint.empty() ? 0 : static_cast<long>(per_joint[0].size());
  JointVector out = JointVector::Zero(n);
  for (int j = 0; j < n; ++j) {
    const double v = stats::quantile(per_joint[static_cast<size_t>(j)], q);
    out[j] = std::isfinite(v) ? v : 0.0;
  }
  return out;
}

JointVector noContactSpread(const Recording& rec, const std::vector<JointVector>& tau_ext,
                            double skip_after_contact_s, JointVector* median) {
  auto per_joint = noContactValues(rec, tau_ext, skip_after_contact_s, false);
  const int n = static_cast<int>(per_joint.size());
  JointVector sigma = JointVector::Zero(n), mid = JointVector::Zero(n);
  for (int j = 0; j < n; ++j) {
    std::vector<double>& v = per_joint[static_cast<size_t>(j)];
    const double m = stats::quantile(v, 0.5);
    for (double& x : v) x = std::abs(x - m);
    const double mad = stats::quantile(v, 0.5);
    mid[j] = std::isfinite(m) ? m : 0.0;
    sigma[j] = std::isfinite(mad) ? 1.4826 * mad : 0.0;
  }
  if (median) *median = mid;
  return sigma;
}

}  // namespace proprio
