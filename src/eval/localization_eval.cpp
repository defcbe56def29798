#include <algorithm>
#include <cmath>
#include <limits>

#include "eval/stats.h"
#include "proprio/evaluation.h"

namespace proprio {

const char* toString(LocalizationMethod m) {
  return m == LocalizationMethod::kPaper   ? "paper"
         : m == LocalizationMethod::kEvent ? "event"
                                           : "surface";
}

JointVector quietTorqueRms(const Recording& rec, const OfflineResult& detection, double margin_s,
                           long min_samples) {
  const size_t n = std::min(rec.samples.size(), detection.tau_ext.size());
  if (n == 0) return {};
  const int dof = static_cast<int>(detection.tau_ext.front().size());
  JointVector sum2 = JointVector::Zero(dof);
  long count = 0;
  size_t next = 0;  // the first event that ends after the sample's time − margin
  const auto& events = detection.events;
  for (size_t i = 0; i < n; ++i) {
    const double t = rec.samples[i].t;
    while (next < events.size() && !events[next].ongoing() && events[next].t_end + margin_s < t)
      ++next;
    if (next < events.size() && events[next].t_start - margin_s <= t) continue;
    if (!detection.tau_ext[i].allFinite()) continue;
    sum2.array() += detection.tau_ext[i].array().square();
    ++count;
  }
  if (count < min_samples) return {};
  return (sum2 / static_cast<double>(count)).cwiseSqrt();
}

LocalizationRun localizeEvents(const RobotModel& model, const Recording& rec,
                               const OfflineResult& detection, const JointVector& thresholds,
                               LocalizationMethod method, const LocalizerOptions& options,
                               bool track, double average_s) {
  LocalizationRun run;
  PaperLocalizer paper(model, options);
  SurfaceLocalizer surface(model, options);
  Dynamics dyn(model);
  const Skeleton skel(model);
  // τ_ext at sample i: the mean over the samples within average_s of it.
  auto torqueAt = [&](size_t i) {
    if (average_s <= 0.0) return detection.tau_ext[i];
    JointVector tau = JointVector::Zero(model.dof());
    int count = 0;
    size_t a = i;
    while (a > 0 && rec.samples[i].t - rec.samples[a - 1].t <= average_s + 1e-9) --a;
    for (size_t k = a;
         k < detection.tau_ext.size() && rec.samples[k].t - rec.samples[i].t <= average_s + 1e-9;
         ++k) {
      tau += detection.tau_ext[k];
      ++count;
    }
    return JointVector(tau / count);
  };
  auto estimate = [&](size_t i, const ContactEstimate* previous) {
    const Sample& s = rec.samples[i];
    return method == LocalizationMethod::kPaper ? paper.estimate(s.q, torqueAt(i))
                                                : surface.estimate(s.q, torqueAt(i), previous);
  };
  auto indexAt = [&](double t) {
    return static_cast<size_t>(std::lower_bound(rec.samples.begin(), rec.samples.end(), t,
                                                [](const Sample& s, double v) { return s.t < v; }) -
                               rec.samples.begin());
  };
  // The raw values go into the run itself (computeFigures, combineRuns).
  std::vector<double>& times = run.us;
  std::vector<double>& point_err2 = run.point_err2;
  std::vector<double>& l_err2 = run.l_err2;
  std::vector<double>& force_err2 = run.force_err2;
  std::vector<double>& angles = run.angle_deg;
  JointVector& tau_err2 = run.tau_err2_sum;
  JointVector& tau_true2 = run.tau_true2_sum;
  tau_err2 = JointVector::Zero(model.dof());
  tau_true2 = tau_err2;
  int& tau_count = run.tau_count;
  PointJacobian J;
  for (const Event& e : detection.events) {
    ++run.events;
    const size_t first = indexAt(e.t_start);
    const size_t last =
        std::min(indexAt(e.ongoing() ? rec.samples.back().t : e.t_end) + 1, rec.samples.size());
    // The torque peak: the largest |τ_ext,i| / th_i within the event.
    size_t peak = first;
    double best = -1.0;
    for (size_t i = first; i < last && i < detection.tau_ext.size(); ++i) {
      const double r = detection.tau_ext[i].cwiseAbs().cwiseQuotient(thresholds).maxCoeff();
      if (r > best) {
        best = r;
        peak = i;
      }
    }
    if (peak >= detection.tau_ext.size()) continue;
    if (track && method == LocalizationMethod::kSurface) {
      ContactEstimate previous;
      for (size_t i = first; i < last; ++i) {
        previous = estimate(i, previous.valid ? &previous : nullptr);
        times.push_back(previous.us);
      }
    }
    ContactEstimate est;
    if (method == LocalizationMethod::kEvent) {
      // Up to 8 samples of the event with |τ_ext,i| ≥ th_i / 2 somewhere, evenly, and the peak.
      std::vector<size_t> strong;
      for (size_t i = first; i < last && i < detection.tau_ext.size(); ++i)
        if (detection.tau_ext[i].cwiseAbs().cwiseQuotient(thresholds).maxCoeff() >= 0.5)
          strong.push_back(i);
      std::vector<JointVector> qs, taus;
      size_t peak_at = 0;
      const size_t step = std::max<size_t>(1, strong.size() / 8);
      for (size_t k = 0; k < strong.size(); k += step) {
        if (strong[k] == peak) continue;
        qs.push_back(rec.samples[strong[k]].q);
        taus.push_back(detection.tau_ext[strong[k]]);
      }
      peak_at = qs.size();
      qs.push_back(rec.samples[peak].q);
      taus.push_back(detection.tau_ext[peak]);
      est = surface.estimateEvent(qs, taus, peak_at);
    } else {
      est = estimate(peak, nullptr);
    }
    times.push_back(est.us);
    run.estimates.push_back(est);
    run.sample.push_back(peak);
    if (!est.valid) continue;
    ++run.estimated;
    run.ambiguous += est.ambiguous ? 1 : 0;
    if (!rec.meta.labelled || peak >= rec.truth.size()) continue;
    const TruthSample& t = rec.truth[peak];
    if (!t.contact || t.link < 1) continue;
    ++run.evaluated;
    run.link_right += est.link == t.link ? 1 : 0;
    if (!est.ambiguous) {
      ++run.unambiguous_evaluated;
      run.unambiguous_right += est.link == t.link ? 1 : 0;
    }
    if (!t.has_point) continue;
    ++run.point_evaluated;
    point_err2.push_back((est.point - t.point).squaredNorm());
    dyn.updateKinematics(rec.samples[peak].q);
    const double s_true = t.has_s ? t.s : skel.sOfPoint(dyn, t.link, t.point);
    l_err2.push_back(std::pow((est.s - s_true) * skel.length(), 2));
    if (t.has_force) {
      dyn.pointJacobianWorld(t.link, t.point, J);
      const JointVector tau_true = J.transpose() * t.force;
      const JointVector used =
          method == LocalizationMethod::kEvent ? detection.tau_ext[peak] : torqueAt(peak);
      tau_err2.array() += (used - tau_true).array().square();
      tau_true2.array() += tau_true.array().square();
      ++tau_count;
    }
    if (t.has_force && t.force.norm() > 1e-6 && est.force.norm() > 1e-9) {
      force_err2.push_back(std::pow(est.force.norm() - t.force.norm(), 2));
      angles.push_back(
          std::acos(std::clamp(est.force.normalized().dot(t.force.normalized()), -1.0, 1.0)) *
          180.0 / M_PI);
    }
  }
  computeFigures(run);
  return run;
}

void computeFigures(LocalizationRun& run) {
  auto rms = [](const std::vector<double>& v) {
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    double sum = 0.0;
    for (double x : v) sum += x;
    return std::sqrt(sum / static_cast<double>(v.size()));
  };
  run.tau_error_rms.resize(0);
  run.tau_true_rms.resize(0);
  if (run.tau_count > 0) {
    run.tau_error_rms = (run.tau_err2_sum / run.tau_count).cwiseSqrt();
    run.tau_true_rms = (run.tau_true2_sum / run.tau_count).cwiseSqrt();
  }
  run.rmse_point_cm = 100.0 * rms(run.point_err2);
  run.rmse_l_cm = 100.0 * rms(run.l_err2);
  run.force_rmse_n = rms(run.force_err2);
  run.force_angle_deg_median = stats::quantile(run.angle_deg, 0.5);
  run.link_accuracy = run.evaluated ? static_cast<double>(run.link_right) / run.evaluated
                                    : std::numeric_limits<double>::quiet_NaN();
  run.us_median = stats::quantile(run.us, 0.5);
  run.us_p95 = stats::quantile(run.us, 0.95);
  run.us_max = run.us.empty() ? std::numeric_limits<double>::quiet_NaN()
                              : *std::max_element(run.us.begin(), run.us.end());
  run.estimates_made = static_cast<long>(run.us.size());
}

LocalizationRun combineRuns(const std::vector<LocalizationRun>& runs) {
  LocalizationRun all;
  auto append = [](std::vector<double>& to, const std::vector<double>& from) {
    to.insert(to.end(), from.begin(), from.end());
  };
  for (const LocalizationRun& r : runs) {
    all.estimates.insert(all.estimates.end(), r.estimates.begin(), r.estimates.end());
    all.sample.insert(all.sample.end(), r.sample.begin(), r.sample.end());
    all.events += r.events;
    all.estimated += r.estimated;
    all.evaluated += r.evaluated;
    all.link_right += r.link_right;
    all.ambiguous += r.ambiguous;
    all.point_evaluated += r.point_evaluated;
    all.unambiguous_evaluated += r.unambiguous_evaluated;
    all.unambiguous_right += r.unambiguous_right;
    append(all.point_err2, r.point_err2);
    append(all.l_err2, r.l_err2);
    append(all.force_err2, r.force_err2);
    append(all.angle_deg, r.angle_deg);
    append(all.us, r.us);
    if (r.tau_count > 0) {
      if (all.tau_count == 0) {
        all.tau_err2_sum = r.tau_err2_sum;
        all.tau_true2_sum = r.tau_true2_sum;
      } else if (all.tau_err2_sum.size() == r.tau_err2_sum.size()) {
        all.tau_err2_sum += r.tau_err2_sum;
        all.tau_true2_sum += r.tau_true2_sum;
      } else {
        continue;  // robots of different joint counts: no per-joint figure across them
      }
      all.tau_count += r.tau_count;
    }
  }
  computeFigures(all);
  return all;
}

}  // namespace proprio
