// `proprio localize`'s stages: a recording loaded and detected, its events localized through the
// streaming pipeline (surface, paper) or over each recorded event (localizeEvents: event, track,
// --batch, --oracle-torque, --track), and their lines and summary.
#include "commands/localize.h"

namespace proprio::cli::localizing {

std::vector<LocalizationMethod> localizeMethods(const std::string& method) {
  std::vector<LocalizationMethod> methods;
  // The first method listed gives the events on stdout.
  if (method == "track" || method == "all") methods.push_back(LocalizationMethod::kTrack);
  if (method == "event" || method == "all") methods.push_back(LocalizationMethod::kEvent);
  if (method == "surface" || method == "both" || method == "all")
    methods.push_back(LocalizationMethod::kSurface);
  if (method == "paper" || method == "both" || method == "all")
    methods.push_back(LocalizationMethod::kPaper);
  return methods;
}

std::string runSummaryLine(LocalizationMethod method, const LocalizationRun& run, bool labelled) {
  std::ostringstream out;
  out << "localize (" << toString(method) << "): " << run.events << " events, " << run.estimated
      << " estimated (" << run.ambiguous << " ambiguous)";
  if (labelled)
    out << "; link " << fmt("%.3f", run.link_accuracy) << " of " << run.evaluated << " ("
        << run.unambiguous_right << " of " << run.unambiguous_evaluated << " not flagged ambiguous)"
        << ", point RMSE " << fmt("%.1f", run.rmse_point_cm) << " cm, l RMSE "
        << fmt("%.1f", run.rmse_l_cm) << " cm (paper " << kPaperRmseCm << "), force RMSE "
        << fmt("%.1f", run.force_rmse_n) << " N, direction error median "
        << fmt("%.1f", run.force_angle_deg_median) << " deg";
  if (labelled && run.spread_evaluated > 0)
    out << ", point within 2 point_sd " << run.within_2sd << " of " << run.spread_evaluated;
  out << "; " << fmt("%.0f", run.us_median) << " us per estimate (p95 " << fmt("%.0f", run.us_p95)
      << ", max " << fmt("%.0f", run.us_max) << ")";
  if (!run.us_sample.empty())
    out << "; " << fmt("%.1f", run.us_sample_median) << " us per sample (p99 "
        << fmt("%.1f", run.us_sample_p99) << ", max " << fmt("%.0f", run.us_sample_max) << ")";
  out << "\n";
  if (labelled && !run.causal.empty() && run.causal.front().evaluated > 0) {
    const LocalizationRun& c = run.causal.front();
    out << "localize: 200 ms after each event's start (the estimate from the samples so far): link "
        << fmt("%.3f", c.link_accuracy) << " of " << c.evaluated << ", point RMSE "
        << fmt("%.1f", c.rmse_point_cm) << " cm\n";
  }
  if (labelled && run.probability_evaluated > 0)
    out << "localize: link sets at " << fmt("%.2f", kLinkSetCoverage) << ": coverage "
        << fmt("%.3f", run.link_set_coverage) << ", mean size "
        << fmt("%.2f", run.link_set_mean_size)
        << "; link_probabilities: expected calibration error " << fmt("%.3f", run.link_ece)
        << ", mean confidence " << fmt("%.3f", run.link_confidence) << " ("
        << run.probability_evaluated << " events)\n";
  const auto& c = run.rise_confusion;
  if (labelled && c[0][0] + c[0][1] + c[1][0] + c[1][1] > 0)
    out << "localize: hard/soft by the rise (hard under --hard-rise): "
        << fmt("%.3f", run.rise_hardness_accuracy) << " (balanced "
        << fmt("%.3f", run.rise_hardness_balanced) << "); hard called hard " << c[0][0] << " of "
        << c[0][0] + c[0][1] << ", soft called soft " << c[1][1] << " of " << c[1][0] + c[1][1]
        << "\n";
  if (labelled && (run.several_truth > 0 || run.single_reported_several > 0)) {
    out << "localize: several contacts: " << run.several_reported << " of " << run.several_truth
        << " observable two-contact events (" << run.several_truth_separable
        << " separable) reported as two, right in " << run.several_links_right
        << " (both links and separable, or not separable where the torques cannot tell them "
           "apart; the first's link "
        << run.several_first_right << ", the second's " << run.several_second_right << "); "
        << run.single_reported_several << " of " << run.single_truth
        << " one-contact events reported as several";
    for (size_t k = 1; k < run.rmse_contact_point_cm_by_link.size(); ++k)
      if (!run.contact_point_err2_by_link[k].empty())
        out << (k == 1 ? "; " : ", ") << "link " << k << " "
            << fmt("%.1f", run.rmse_contact_point_cm_by_link[k]) << " cm ("
            << run.contact_point_err2_by_link[k].size() << ")";
    out << "\n";
  }
  // Per true link, where its events went (the links that had any).
  for (size_t k = 1; k < run.confusion.size(); ++k) {
    int total = 0;
    for (int c : run.confusion[k]) total += c;
    if (total == 0) continue;
    out << "  true link " << k << " (" << total << "): as";
    for (size_t m = 1; m < run.confusion[k].size(); ++m)
      if (run.confusion[k][m] > 0) out << " " << m << ":" << run.confusion[k][m];
    if (k < run.rmse_point_cm_by_link.size() && std::isfinite(run.rmse_point_cm_by_link[k])) {
      out << "; point RMSE " << fmt("%.1f", run.rmse_point_cm_by_link[k]) << " cm";
      if (k < run.rmse_point_cm_by_link_right.size() &&
          std::isfinite(run.rmse_point_cm_by_link_right[k]))
        out << " (" << fmt("%.1f", run.rmse_point_cm_by_link_right[k]) << " cm on the "
            << run.point_err2_by_link_right[k].size() << " given link " << k << ")";
    }
    out << "\n";
  }
  return out.str();
}

EventTorqueOptions eventTorqueOptions(const LocalizeArgs& a, const MonitorOptions& monitor) {
  EventTorqueOptions torque;
  torque.average_s = a.average_ms / 1000.0;
  torque.baseline = {a.baseline_ms / 1000.0, a.baseline_gap_ms / 1000.0};
  torque.track = a.track;
  torque.rise.window_s = a.rise_window_ms / 1000.0;
  torque.rise.hard_below_s = a.hard_rise_ms / 1000.0;
  torque.rise.observer_gain = a.oracle_torque ? 0.0 : observerLagGain(monitor);
  return torque;
}

// --oracle-torque: the labelled contact's own joint torque (the largest-force contact when there
// are several) in place of the estimate; zero without contact.
void useOracleTorque(const std::string& dir, const Recording& rec, const RobotModel& model,
                     OfflineResult& det) {
  if (!rec.meta.labelled)
    throw Error((fs::path(dir) / "meta.json").string() +
                ": --oracle-torque needs labelled contact points and forces");
  Dynamics dyn(model);
  PointJacobian J;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const TruthSample& t = rec.truth[i];
    det.tau_ext[i].setZero();
    if (!t.contact || !t.has_point || !t.has_force || t.link < 1) continue;
    dyn.updateKinematics(rec.samples[i].q);
    dyn.pointJacobianWorld(t.link, t.point, J);
    det.tau_ext[i].noalias() = J.transpose() * t.force;
  }
}

// `held_out`: a calibration to use in place of --calibration's (fitted without this recording);
// `need_labels`: refuse an unlabelled recording (naming its meta.json) before detecting.
DetectedRecording detectRecording(const LocalizeArgs& a, const std::string& dir, bool show_progress,
                                  const Calibration* held_out, const char* need_labels) {
  Recording rec = show_progress ? loadWithProgress(dir) : Recording::load(dir);
  if (need_labels && !rec.meta.labelled)
    throw Error((fs::path(dir) / "meta.json").string() + ": " + need_labels +
                " scores links against the labels; this recording has none");
  const RobotModel model = robotFor(dir, rec, a.robot);
  OfflineOptions options = makeOptions(model, a.common, rec.meta.rate_hz);
  if (held_out) options.monitor.calibration = *held_out;
  checkEstimatorInputs(dir, rec, options);
  warnIfModelMisfits(dir, rec, model, options.monitor);
  options.keep_tau_ext = true;
  OfflineResult det = show_progress ? runWithProgress(model, rec, options, "detecting")
                                    : runOffline(model, rec, options);
  const EventTorqueOptions torque = eventTorqueOptions(a, options.monitor);
  const JointVector quiet_rms = quietTorqueRms(rec, det, 0.3, 200, torque.baseline);
  if (a.oracle_torque) useOracleTorque(dir, rec, model, det);
  const JointVector th = withModelDefaults(model, options.monitor.detector).thresholds;
  return {dir, std::move(rec), model, options, std::move(det), torque, quiet_rms, th};
}

LocalizerOptions localizerOptions(const LocalizeArgs& a, double relative_noise) {
  LocalizerOptions lo;
  lo.surface.friction = a.friction;
  lo.surface.tangential_penalty = a.tangential_penalty;
  lo.link_choice.distal_floor_nm = a.distal_floor_nm;
  lo.link_choice.tolerance = a.link_tolerance;
  lo.surface.posterior_temperature = a.posterior_temperature;
  lo.noise.min_joint_nm = a.min_joint_noise;
  lo.noise.relative = relative_noise;
  lo.link_choice.temperature = a.link_temperature;
  lo.link_choice.link_set_mass = a.link_set_mass;
  lo.surface.force_scale_n = a.force_scale;
  return lo;
}

// The joint noise the link choice is given: --joint-noise, else the recording's quiet RMS
// (written to the summary).
void setJointNoise(const LocalizeArgs& a, const DetectedRecording& d, LocalizerOptions& lo,
                   std::ostringstream& summary) {
  const int dof = d.model.dof();
  if (a.joint_noise.empty() && d.quiet_rms.size() == dof) {
    lo.noise.joint_nm = d.quiet_rms;
    summary << "localize: tau_ext noise per joint (RMS over the samples 0.3 s or more from "
               "any event"
            << (a.baseline_ms > 0.0 ? ", less its baseline" : "") << "), N*m:";
    for (int j = 0; j < dof; ++j) summary << " " << fmt("%.3f", d.quiet_rms[j]);
    summary << "\n";
  }
  if (!a.joint_noise.empty()) {
    if (static_cast<int>(a.joint_noise.size()) != dof)
      throw Error("--joint-noise: " + std::to_string(a.joint_noise.size()) + " values for a " +
                  std::to_string(dof) + "-joint robot (" + d.dir + ")");
    lo.noise.joint_nm.resize(dof);
    for (int j = 0; j < dof; ++j) lo.noise.joint_nm[j] = a.joint_noise[static_cast<size_t>(j)];
  }
}

// The events of run as JSON Lines; `tag_events`: each names its recording (several recordings).
std::string eventLines(const LocalizeArgs& a, const DetectedRecording& d, LocalizationMethod method,
                       const LocalizationRun& run, bool tag_events) {
  std::string lines;
  const double t_last = d.rec.samples.back().t;
  for (size_t i = 0; i < d.det.events.size(); ++i) {
    const ContactEstimate* est = i < run.estimates.size() ? &run.estimates[i] : nullptr;
    // No learned models here: the hardness is the rise's (under --hard-rise: hard).
    const EventClasses classes = riseClasses(est, d.torque.rise);
    std::string line =
        eventToJson(d.det.events[i], d.model.dof(), toString(method), a.common.estimator,
                    d.options.monitor.detector.continuous_after_s, t_last, est, &classes);
    if (tag_events) {
      nlohmann::json j = nlohmann::json::parse(line);
      j["recording"] = d.dir;
      line = j.dump();
    }
    lines += line + "\n";
  }
  return lines;
}

// Whether `method`'s events go through the streaming pipeline: the surface and paper methods,
// unless the localizer is to be handed torques the stream does not compute (--oracle-torque),
// every sample's estimate (--track) or --batch.
bool throughStream(const LocalizeArgs& a, LocalizationMethod method) {
  return !a.batch && !a.oracle_torque && !a.track &&
         (method == LocalizationMethod::kSurface || method == LocalizationMethod::kPaper);
}

// The recording through the streaming pipeline with `method`, each event's estimate its final
// one; the noise `lo` holds is held for the whole recording (empty: measured causally). Scored
// as localizeEvents scores its own. The events' lines are the stream's.
LocalizationRun localizeStreaming(const LocalizeArgs& a, const DetectedRecording& d,
                                  LocalizationMethod method, const LocalizerOptions& lo,
                                  std::string* lines, bool tag_events) {
  PipelineOptions po;
  po.monitor = d.options.monitor;
  po.localizer.method = method;
  po.localizer.localizer = lo;
  po.localizer.average_s = d.torque.average_s;
  po.localizer.baseline = d.torque.baseline;
  po.localizer.rise = d.torque.rise;
  AnalysisOptions ao;
  ao.reset_gap_s = d.options.reset_gap_s;
  ao.keep_tau_ext = true;
  ao.noise = AnalysisNoise::kCausal;  // the recording's noise, where wanted, is in `lo` already
  const RecordingAnalysis r = analyzeRecording(d.model, d.rec, po, ao);
  if (lines) {
    const double t_last = d.rec.samples.back().t;
    for (size_t i = 0; i < r.events.size(); ++i) {
      std::string line = eventToJson(r.events[i], d.model.dof(), toString(method),
                                     a.common.estimator, po.monitor.detector.continuous_after_s,
                                     t_last, &r.estimates[i], &r.classes[i]);
      if (tag_events) {
        nlohmann::json j = nlohmann::json::parse(line);
        j["recording"] = d.dir;
        line = j.dump();
      }
      *lines += line + "\n";
    }
  }
  return scoreEstimates(d.model, d.rec, static_cast<long>(r.events.size()), r.estimates, r.tau_ext,
                        d.torque.rise);
}

// The second stage: the detected events localized by every --method, with this relative noise.
LocalizedRecording localizeDetected(const LocalizeArgs& a, const DetectedRecording& d,
                                    bool show_progress, bool tag_events, double relative_noise) {
  LocalizedRecording out;
  out.scenario = d.rec.meta.scenario;
  out.labelled = d.rec.meta.labelled;
  std::ostringstream summary;
  if (a.data.size() > 1) summary << "localize: " << d.dir << "\n";
  // The recording's quiet noise (or --joint-noise) for every method; --causal-noise: the stream
  // measures its own (before it has, --joint-noise's or the localizer's fallback).
  LocalizerOptions lo = localizerOptions(a, relative_noise);
  if (a.causal_noise) {
    if (!a.joint_noise.empty()) setJointNoise(a, d, lo, summary);
  } else {
    setJointNoise(a, d, lo, summary);
  }
  const std::vector<LocalizationMethod> methods = localizeMethods(a.method);
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    const LocalizationMethod method = methods[mi];
    std::string* lines = mi == 0 ? &out.lines : nullptr;
    std::unique_ptr<Progress> p;
    if (show_progress)
      p = std::make_unique<Progress>(std::string("localizing (") + toString(method) + ")");
    if (throughStream(a, method)) {
      out.runs.push_back(localizeStreaming(a, d, method, lo, lines, tag_events));
      if (a.causal_noise) summary << "(causal noise) ";
    } else {
      ContactTrackerOptions to = trackerOptions(lo);
      to.temperature = a.track_temperature;
      to.temperature_rate = a.track_temperature_rate;
      to.link_set_mass = a.track_set_mass;
      to.friction = a.track_friction;
      to.occam_nats = a.track_occam;
      SeveralContactsOptions several;
      several.max_contacts = a.max_contacts;
      several.max_chi2_rate = a.several_rate;
      out.runs.push_back(
          localizeEvents(d.model, d.rec, d.det, d.thresholds, method, lo, d.torque, &to, &several));
      if (lines) *lines = eventLines(a, d, method, out.runs.back(), tag_events);
    }
    if (p) p->done();
    summary << runSummaryLine(method, out.runs.back(), d.rec.meta.labelled);
  }
  out.summary = summary.str();
  return out;
}

// `held_out`: a calibration to use in place of --calibration's (fitted without this recording).
LocalizedRecording localizeRecording(const LocalizeArgs& a, const std::string& dir,
                                     bool show_progress, bool tag_events,
                                     const Calibration* held_out) {
  const DetectedRecording d = detectRecording(a, dir, show_progress, held_out);
  return localizeDetected(a, d, show_progress, tag_events, a.relative_noise);
}

}  // namespace proprio::cli::localizing
