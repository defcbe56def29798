#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "proprio/localization/contact_tracker.h"
#include "proprio/train/evaluation.h"
#include "train/eval/several_eval.h"
#include "train/eval/stats.h"

namespace proprio {

namespace {

// The torque peak of the samples [first, last): the largest |τ_ext,i| / th_i.
size_t torquePeak(const std::vector<JointVector>& tau_ext, const JointVector& thresholds,
                  size_t first, size_t last) {
  size_t peak = first;
  double best = -1.0;
  for (size_t i = first; i < last && i < tau_ext.size(); ++i) {
    const double r = tau_ext[i].cwiseAbs().cwiseQuotient(thresholds).maxCoeff();
    if (r > best) {
      best = r;
      peak = i;
    }
  }
  return peak;
}

// τ_ext at sample i: the mean over the samples within average_s of it.
JointVector meanAround(const Recording& rec, const std::vector<JointVector>& tau_ext, size_t i,
                       double average_s) {
  if (average_s <= 0.0) return tau_ext[i];
  JointVector tau = JointVector::Zero(tau_ext[i].size());
  int count = 0;
  size_t a = i;
  while (a > 0 && rec.samples[i].t - rec.samples[a - 1].t <= average_s + 1e-9) --a;
  for (size_t k = a; k < tau_ext.size() && rec.samples[k].t - rec.samples[i].t <= average_s + 1e-9;
       ++k) {
    tau += tau_ext[k];
    ++count;
  }
  return tau / count;
}

// Up to 8 samples of the event [first, last) with |τ_ext,i| ≥ th_i / 2 somewhere, evenly, and
// the peak last: the frames of the event method.
std::vector<size_t> eventFrames(const std::vector<JointVector>& tau_ext,
                                const JointVector& thresholds, size_t first, size_t last,
                                size_t peak) {
  std::vector<size_t> strong, frames;
  for (size_t i = first; i < last && i < tau_ext.size(); ++i)
    if (tau_ext[i].cwiseAbs().cwiseQuotient(thresholds).maxCoeff() >= 0.5) strong.push_back(i);
  const size_t step = std::max<size_t>(1, strong.size() / 8);
  for (size_t k = 0; k < strong.size(); k += step)
    if (strong[k] != peak) frames.push_back(strong[k]);
  frames.push_back(peak);
  return frames;
}

// Hard/soft by the rise of an event against the hardness label at its peak sample.
void scoreRise(LocalizationRun& run, const Recording& rec, size_t peak, double rise_s,
               const RiseOptions& options) {
  const char* called = riseHardness(rise_s, options);
  if (called == nullptr || !rec.meta.labelled || peak >= rec.truth.size()) return;
  const std::string& label = rec.truth[peak].hardness;
  if (label != "hard" && label != "soft") return;
  ++run.rise_confusion[label == "hard" ? 0 : 1][std::string(called) == "hard" ? 0 : 1];
}

// The rise of the event whose first sample is `first`, reading τ_ext back to `begin`.
double eventRise(const Recording& rec, const std::vector<JointVector>& tau_ext, size_t begin,
                 size_t first, size_t last, const JointVector& baseline,
                 const JointVector& thresholds, const RiseOptions& options) {
  const JointVector inv = thresholds.cwiseInverse();
  return torqueRise(
      static_cast<long>(begin), static_cast<long>(first),
      static_cast<long>(std::min(last, tau_ext.size())),
      [&](long k) { return rec.samples[static_cast<size_t>(k)].t; },
      [&](long k) -> const JointVector& { return tau_ext[static_cast<size_t>(k)]; }, baseline, inv,
      options);
}

// The estimate `est` of an event at sample `peak` against the labels there: counts, errors
// and the confusion matrix into `run`; `used` is the torque the estimate was given.
void scoreEstimate(LocalizationRun& run, const RobotModel& model, const Recording& rec, size_t peak,
                   const ContactEstimate& est, const JointVector& used, Dynamics& dyn,
                   const Skeleton& skel) {
  if (!est.valid) return;
  ++run.estimated;
  run.ambiguous += est.ambiguous ? 1 : 0;
  if (!rec.meta.labelled || peak >= rec.truth.size()) return;
  const TruthSample& t = rec.truth[peak];
  if (!t.contact || t.link < 1) return;
  ++run.evaluated;
  const size_t links = static_cast<size_t>(model.dof()) + 1;
  if (run.confusion.empty()) run.confusion.assign(links, std::vector<int>(links, 0));
  if (t.link < static_cast<int>(links) && est.link < static_cast<int>(links))
    ++run.confusion[static_cast<size_t>(t.link)][static_cast<size_t>(est.link)];
  run.link_right += est.link == t.link ? 1 : 0;
  double total = 0.0;
  for (double p : est.link_probability) total += p;
  if (total > 0.0 && t.link <= kMaxDof && est.link >= 1 && est.link <= kMaxDof) {
    ++run.probability_evaluated;
    run.log_loss_sum -=
        std::log(std::max(1e-6, est.link_probability[static_cast<size_t>(t.link - 1)]));
    const double confidence = est.link_probability[static_cast<size_t>(est.link - 1)] / total;
    run.confidence_sum += confidence;
    std::array<int, kMaxDof> set{};
    const int size = linkSet(est, model.dof(), set);
    run.link_set_size_sum += size;
    for (int i = 0; i < size; ++i) run.link_set_covered += set[static_cast<size_t>(i)] == t.link;
    // Top-label reliability of the probabilities themselves: their most probable link and its p.
    int top = 1;
    for (int k = 2; k <= model.dof() && k <= kMaxDof; ++k)
      if (est.link_probability[static_cast<size_t>(k - 1)] >
          est.link_probability[static_cast<size_t>(top - 1)])
        top = k;
    const double p_top = est.link_probability[static_cast<size_t>(top - 1)] / total;
    const auto bin = static_cast<size_t>(std::clamp(static_cast<int>(p_top * 10.0), 0, 9));
    ++run.reliability_events[bin];
    run.reliability_right[bin] += top == t.link ? 1 : 0;
    run.reliability_confidence[bin] += p_top;
  }
  if (!est.ambiguous) {
    ++run.unambiguous_evaluated;
    run.unambiguous_right += est.link == t.link ? 1 : 0;
  }
  if (!t.has_point) return;
  ++run.point_evaluated;
  run.point_err2.push_back((est.point - t.point).squaredNorm());
  if (std::isfinite(est.point_sd_m)) {
    ++run.spread_evaluated;
    run.within_2sd += (est.point - t.point).norm() <= 2.0 * est.point_sd_m ? 1 : 0;
  }
  if (run.point_err2_by_link.size() < links) {
    run.point_err2_by_link.resize(links);
    run.point_err2_by_link_right.resize(links);
  }
  if (t.link < static_cast<int>(links)) {
    run.point_err2_by_link[static_cast<size_t>(t.link)].push_back(run.point_err2.back());
    if (est.link == t.link)
      run.point_err2_by_link_right[static_cast<size_t>(t.link)].push_back(run.point_err2.back());
  }
  dyn.updateKinematics(rec.samples[peak].q);
  const double s_true = t.has_s ? t.s : skel.sOfPoint(dyn, t.link, t.point);
  run.l_err2.push_back(std::pow((est.s - s_true) * skel.length(), 2));
  if (!t.has_force) return;
  PointJacobian J;
  dyn.pointJacobianWorld(t.link, t.point, J);
  const JointVector tau_true = J.transpose() * t.force;
  run.tau_err2_sum.array() += (used - tau_true).array().square();
  run.tau_true2_sum.array() += tau_true.array().square();
  ++run.tau_count;
  if (t.force.norm() > 1e-6 && est.force.norm() > 1e-9) {
    run.force_err2.push_back(std::pow(est.force.norm() - t.force.norm(), 2));
    run.angle_deg.push_back(
        std::acos(std::clamp(est.force.normalized().dot(t.force.normalized()), -1.0, 1.0)) * 180.0 /
        M_PI);
  }
}

}  // namespace

std::vector<EventSpan> eventSpans(const Recording& rec, const OfflineResult& detection,
                                  const TorqueBaseline& options) {
  std::vector<EventSpan> spans;
  const int dof = detection.tau_ext.empty() ? 0 : static_cast<int>(detection.tau_ext[0].size());
  JointVector baseline = JointVector::Zero(dof);
  double previous_end = -std::numeric_limits<double>::infinity();
  for (const Event& e : detection.events) {
    EventSpan span;
    span.first = sampleIndexAt(rec.samples, e.t_start);
    span.last =
        std::min(sampleIndexAt(rec.samples, e.ongoing() ? rec.samples.back().t : e.t_end) + 1,
                 rec.samples.size());
    baseline = baselineBefore(rec, detection.tau_ext, e.t_start, previous_end + options.gap_s,
                              options, &baseline);
    span.baseline = baseline;
    span.begin = std::isfinite(previous_end) ? sampleIndexAt(rec.samples, previous_end) : 0;
    previous_end = e.ongoing() ? std::numeric_limits<double>::infinity() : e.t_end;
    spans.push_back(std::move(span));
  }
  return spans;
}

std::vector<double> eventRises(const Recording& rec, const OfflineResult& detection,
                               const JointVector& thresholds, const EventTorqueOptions& torque) {
  std::vector<double> rises;
  for (const EventSpan& span : eventSpans(rec, detection, torque.baseline))
    rises.push_back(eventRise(rec, detection.tau_ext, span.begin, span.first, span.last,
                              span.baseline, thresholds, torque.rise));
  return rises;
}

LocalizationRun localizeEvents(const RobotModel& model, const Recording& rec,
                               const OfflineResult& detection, const JointVector& thresholds,
                               LocalizationMethod method, const LocalizerOptions& options,
                               const EventTorqueOptions& torque,
                               const ContactTrackerOptions* tracker_options,
                               const SeveralContactsOptions* several) {
  LocalizationRun run;
  PaperLocalizer paper(model, options);
  SurfaceLocalizer surface(model, options);
  std::unique_ptr<SeveralContacts> tracker;
  if (method == LocalizationMethod::kTrack) {
    tracker = std::make_unique<SeveralContacts>(
        model, tracker_options ? *tracker_options : trackerOptions(options),
        several ? *several : SeveralContactsOptions{});
    if (options.noise.joint_nm.size() == model.dof())
      tracker->setJointNoise(options.noise.joint_nm);
  }
  Dynamics dyn(model);
  const Skeleton skel(model);
  const std::vector<JointVector>& tau_ext = detection.tau_ext;
  JointVector baseline = JointVector::Zero(model.dof());
  auto torque_at = [&](size_t i) {
    return JointVector(meanAround(rec, tau_ext, i, torque.average_s) - baseline);
  };
  auto estimate = [&](size_t i, const ContactEstimate* previous) {
    const Sample& s = rec.samples[i];
    return method == LocalizationMethod::kPaper ? paper.estimate(s.q, torque_at(i))
                                                : surface.estimate(s.q, torque_at(i), previous);
  };
  run.tau_err2_sum = JointVector::Zero(model.dof());
  run.tau_true2_sum = run.tau_err2_sum;
  LocalizationRun causal;
  causal.tau_err2_sum = run.tau_err2_sum;
  causal.tau_true2_sum = run.tau_err2_sum;
  for (const EventSpan& span : eventSpans(rec, detection, torque.baseline)) {
    ++run.events;
    const size_t first = span.first, last = span.last;
    baseline = span.baseline;
    const size_t peak = torquePeak(tau_ext, thresholds, first, last);
    if (peak >= tau_ext.size()) continue;
    const double rise_s =
        eventRise(rec, tau_ext, span.begin, first, last, baseline, thresholds, torque.rise);
    if (torque.track && method == LocalizationMethod::kSurface) {
      ContactEstimate previous;
      for (size_t i = first; i < last; ++i) {
        previous = estimate(i, previous.valid ? &previous : nullptr);
        run.us.push_back(previous.us);
      }
    }
    ContactEstimate est;
    JointVector used;  // the torque the estimate at the peak was given
    if (method == LocalizationMethod::kTrack) {
      // Every sample of the contact, then the posterior's estimate at the torque peak.
      tracker->start(rec.meta.rate_hz);
      const double t_causal = rec.samples[first].t + LocalizationRun::kCausalAfterS;
      bool causal_made = false;
      for (size_t i = first; i < last; ++i) {
        const JointVector tau = tau_ext[i] - baseline;
        const auto t0 = std::chrono::steady_clock::now();
        tracker->update(rec.samples[i].t, rec.samples[i].q, tau);
        run.us_sample.push_back(
            std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0)
                .count());
        if (!causal_made && rec.samples[i].t >= t_causal) {
          causal_made = true;
          ContactEstimate c = tracker->causalEstimate(rec.samples[i].q, tau);
          if (!c.valid) c = estimate(i, nullptr);
          scoreEstimate(causal, model, rec, i, c, tau, dyn, skel);
        }
      }
      used = torque_at(peak);
      est = tracker->estimate(rec.samples[peak].t, used);
      run.several_tests.push_back(tracker->lastTest());
      if (!est.valid) est = estimate(peak, nullptr);
      if (!causal_made) scoreEstimate(causal, model, rec, peak, est, used, dyn, skel);
    } else if (method == LocalizationMethod::kEvent) {
      std::vector<JointVector> qs, taus;
      for (size_t i : eventFrames(tau_ext, thresholds, first, last, peak)) {
        qs.push_back(rec.samples[i].q);
        taus.push_back(tau_ext[i] - baseline);
      }
      used = taus.back();
      est = surface.estimateEvent(qs, taus, qs.size() - 1);
    } else {
      used = torque_at(peak);
      est = estimate(peak, nullptr);
      // The single-sample estimate 200 ms after the start, from that sample's torque alone.
      const double t_causal = rec.samples[first].t + LocalizationRun::kCausalAfterS;
      size_t i = first;
      while (i < last && rec.samples[i].t < t_causal) ++i;
      if (i < last) {
        const JointVector tau = tau_ext[i] - baseline;
        const ContactEstimate c = method == LocalizationMethod::kPaper
                                      ? paper.estimate(rec.samples[i].q, tau)
                                      : surface.estimate(rec.samples[i].q, tau, nullptr);
        scoreEstimate(causal, model, rec, i, c, tau, dyn, skel);
      } else {
        scoreEstimate(causal, model, rec, peak, est, used, dyn, skel);
      }
    }
    est.t = rec.samples[peak].t;
    est.rise_s = rise_s;
    scoreRise(run, rec, peak, rise_s, torque.rise);
    run.us.push_back(est.us);
    run.estimates.push_back(est);
    run.sample.push_back(peak);
    if (run.several_tests.size() < run.estimates.size()) run.several_tests.emplace_back();
    scoreEstimate(run, model, rec, peak, est, used, dyn, skel);
    eval::scoreSeveral(run, model, rec, first, last, est, thresholds, dyn);
  }
  computeFigures(run);
  if (method != LocalizationMethod::kEvent) {
    causal.events = run.events;
    computeFigures(causal);
    run.causal.push_back(std::move(causal));
  }
  return run;
}

LocalizationRun scoreEstimates(const RobotModel& model, const Recording& rec, long events,
                               const std::vector<ContactEstimate>& estimates,
                               const std::vector<JointVector>& tau_ext, const RiseOptions& rise) {
  LocalizationRun run;
  Dynamics dyn(model);
  const Skeleton skel(model);
  run.tau_err2_sum = JointVector::Zero(model.dof());
  run.tau_true2_sum = run.tau_err2_sum;
  run.events = events;
  for (const ContactEstimate& est : estimates) {
    if (!est.valid || !std::isfinite(est.t) || rec.samples.empty()) continue;
    const size_t peak = std::min(sampleIndexAt(rec.samples, est.t), rec.samples.size() - 1);
    scoreRise(run, rec, peak, est.rise_s, rise);
    run.us.push_back(est.us);
    run.estimates.push_back(est);
    run.sample.push_back(peak);
    const JointVector used =
        peak < tau_ext.size() ? tau_ext[peak] : JointVector(JointVector::Zero(model.dof()));
    scoreEstimate(run, model, rec, peak, est, used, dyn, skel);
  }
  if (tau_ext.empty()) run.tau_count = 0;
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
  run.rmse_point_cm_by_link.clear();
  for (const auto& e : run.point_err2_by_link) run.rmse_point_cm_by_link.push_back(100.0 * rms(e));
  run.rmse_point_cm_by_link_right.clear();
  for (const auto& e : run.point_err2_by_link_right)
    run.rmse_point_cm_by_link_right.push_back(100.0 * rms(e));
  run.rmse_contact_point_cm_by_link.clear();
  for (const auto& e : run.contact_point_err2_by_link)
    run.rmse_contact_point_cm_by_link.push_back(100.0 * rms(e));
  auto share = [](int a, int b) {
    return b > 0 ? static_cast<double>(a) / b : std::numeric_limits<double>::quiet_NaN();
  };
  run.several_reported_fraction = share(run.several_reported, run.several_truth);
  run.several_links_accuracy = share(run.several_links_right, run.several_truth);
  run.several_false_flag_rate = share(run.single_reported_several, run.single_truth);
  run.rmse_l_cm = 100.0 * rms(run.l_err2);
  run.force_rmse_n = rms(run.force_err2);
  run.force_angle_deg_median = stats::quantile(run.angle_deg, 0.5);
  run.link_accuracy = run.evaluated ? static_cast<double>(run.link_right) / run.evaluated
                                    : std::numeric_limits<double>::quiet_NaN();
  const double np = run.probability_evaluated;
  run.link_log_loss = np > 0 ? run.log_loss_sum / np : std::numeric_limits<double>::quiet_NaN();
  run.link_confidence = np > 0 ? run.confidence_sum / np : std::numeric_limits<double>::quiet_NaN();
  run.within_2sd_fraction = run.spread_evaluated > 0
                                ? static_cast<double>(run.within_2sd) / run.spread_evaluated
                                : std::numeric_limits<double>::quiet_NaN();
  run.link_set_coverage =
      np > 0 ? run.link_set_covered / np : std::numeric_limits<double>::quiet_NaN();
  run.link_set_mean_size = np > 0 ? static_cast<double>(run.link_set_size_sum) / np
                                  : std::numeric_limits<double>::quiet_NaN();
  run.link_ece = np > 0 ? 0.0 : std::numeric_limits<double>::quiet_NaN();
  for (size_t b = 0; b < run.reliability_events.size() && np > 0; ++b) {
    const double n = run.reliability_events[b];
    if (n > 0)
      run.link_ece +=
          (n / np) * std::abs(run.reliability_right[b] / n - run.reliability_confidence[b] / n);
  }
  run.us_sample_median = stats::quantile(run.us_sample, 0.5);
  run.us_sample_p99 = stats::quantile(run.us_sample, 0.99);
  run.us_sample_max = run.us_sample.empty()
                          ? std::numeric_limits<double>::quiet_NaN()
                          : *std::max_element(run.us_sample.begin(), run.us_sample.end());
  run.us_median = stats::quantile(run.us, 0.5);
  run.us_p95 = stats::quantile(run.us, 0.95);
  run.us_max = run.us.empty() ? std::numeric_limits<double>::quiet_NaN()
                              : *std::max_element(run.us.begin(), run.us.end());
  run.estimates_made = static_cast<long>(run.us.size());
  const auto& c = run.rise_confusion;
  const int hard = c[0][0] + c[0][1], soft = c[1][0] + c[1][1];
  const double nan = std::numeric_limits<double>::quiet_NaN();
  run.rise_hardness_accuracy =
      hard + soft > 0 ? static_cast<double>(c[0][0] + c[1][1]) / (hard + soft) : nan;
  run.rise_hardness_balanced =
      hard > 0 && soft > 0
          ? 0.5 * (static_cast<double>(c[0][0]) / hard + static_cast<double>(c[1][1]) / soft)
          : nan;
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
    all.spread_evaluated += r.spread_evaluated;
    all.within_2sd += r.within_2sd;
    all.unambiguous_evaluated += r.unambiguous_evaluated;
    all.unambiguous_right += r.unambiguous_right;
    all.probability_evaluated += r.probability_evaluated;
    all.log_loss_sum += r.log_loss_sum;
    all.confidence_sum += r.confidence_sum;
    all.link_set_covered += r.link_set_covered;
    all.link_set_size_sum += r.link_set_size_sum;
    for (size_t b = 0; b < all.reliability_events.size(); ++b) {
      all.reliability_events[b] += r.reliability_events[b];
      all.reliability_right[b] += r.reliability_right[b];
      all.reliability_confidence[b] += r.reliability_confidence[b];
    }
    append(all.us_sample, r.us_sample);
    all.several_truth += r.several_truth;
    all.several_reported += r.several_reported;
    all.several_links_right += r.several_links_right;
    all.several_first_right += r.several_first_right;
    all.several_truth_separable += r.several_truth_separable;
    all.several_second_right += r.several_second_right;
    all.single_truth += r.single_truth;
    all.single_reported_several += r.single_reported_several;
    all.several_tests.insert(all.several_tests.end(), r.several_tests.begin(),
                             r.several_tests.end());
    if (all.contact_point_err2_by_link.size() < r.contact_point_err2_by_link.size())
      all.contact_point_err2_by_link.resize(r.contact_point_err2_by_link.size());
    for (size_t k = 0; k < r.contact_point_err2_by_link.size(); ++k)
      append(all.contact_point_err2_by_link[k], r.contact_point_err2_by_link[k]);
    for (size_t a = 0; a < 2; ++a)
      for (size_t b = 0; b < 2; ++b) all.rise_confusion[a][b] += r.rise_confusion[a][b];
    append(all.point_err2, r.point_err2);
    append(all.l_err2, r.l_err2);
    append(all.force_err2, r.force_err2);
    append(all.angle_deg, r.angle_deg);
    append(all.us, r.us);
    if (all.point_err2_by_link.size() < r.point_err2_by_link.size())
      all.point_err2_by_link.resize(r.point_err2_by_link.size());
    for (size_t k = 0; k < r.point_err2_by_link.size(); ++k)
      append(all.point_err2_by_link[k], r.point_err2_by_link[k]);
    if (all.point_err2_by_link_right.size() < r.point_err2_by_link_right.size())
      all.point_err2_by_link_right.resize(r.point_err2_by_link_right.size());
    for (size_t k = 0; k < r.point_err2_by_link_right.size(); ++k)
      append(all.point_err2_by_link_right[k], r.point_err2_by_link_right[k]);
    if (!r.confusion.empty()) {
      if (all.confusion.empty())
        all.confusion = r.confusion;
      else if (all.confusion.size() == r.confusion.size())
        for (size_t a = 0; a < r.confusion.size(); ++a)
          for (size_t b = 0; b < r.confusion.size(); ++b) all.confusion[a][b] += r.confusion[a][b];
    }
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
  std::vector<LocalizationRun> causal;
  for (const LocalizationRun& r : runs)
    if (!r.causal.empty()) causal.push_back(r.causal.front());
  if (!causal.empty()) all.causal.push_back(combineRuns(causal));
  computeFigures(all);
  return all;
}

size_t bestByLink(const std::vector<LocalizationRun>& candidates) {
  size_t best = 0;
  for (size_t c = 1; c < candidates.size(); ++c) {
    const LocalizationRun& a = candidates[c];
    const LocalizationRun& b = candidates[best];
    if (a.link_right > b.link_right ||
        (a.link_right == b.link_right && a.log_loss_sum < b.log_loss_sum))
      best = c;
  }
  return best;
}

}  // namespace proprio
