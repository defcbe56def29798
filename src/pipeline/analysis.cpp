// A recording through the streaming pipeline.
#include "proprio/pipeline/analysis.h"

#include <chrono>

#include "proprio/core/offline.h"
#include "proprio/localization/quiet_noise.h"

namespace proprio {

namespace {

// The options with the noise held for the whole recording (`noise`, empty: as given).
PipelineOptions withRecordingNoise(const RobotModel& model, const Recording& rec,
                                   PipelineOptions options, const AnalysisOptions& analysis,
                                   JointVector& noise) {
  EventLocalizerOptions& lo = options.localizer;
  noise = lo.localizer.noise.joint_nm;
  if (noise.size() == 0 && analysis.noise == AnalysisNoise::kRecording &&
      options.localization != PipelineLocalization::kOff) {
    OfflineOptions first;
    first.monitor = options.monitor;
    first.reset_gap_s = analysis.reset_gap_s;
    first.keep_tau_ext = true;
    noise = quietTorqueRms(rec, runOffline(model, rec, first), 0.3, 200, lo.baseline);
  }
  if (noise.size() == model.dof()) {
    lo.localizer.noise.joint_nm = noise;
    lo.measure_noise = false;
  }
  return options;
}

}  // namespace

RecordingAnalysis analyzeRecording(const RobotModel& model, const Recording& rec,
                                   const PipelineOptions& given, const AnalysisOptions& analysis) {
  RecordingAnalysis out;
  const PipelineOptions options =
      withRecordingNoise(model, rec, given, analysis, out.joint_noise_nm);
  CollisionPipeline pipeline(model, options);
  if (analysis.keep_tau_ext) out.tau_ext.reserve(rec.samples.size());
  int current = -1;  // the index in out.events of the event over the last sample
  double prev_t = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const Sample& s = rec.samples[i];
    if (i > 0 && s.t - prev_t > analysis.reset_gap_s) {
      pipeline.reset();
      ++out.resets;
      current = -1;
    }
    prev_t = s.t;
    const PipelineOutput& p = pipeline.update(s);
    if (analysis.keep_tau_ext)
      out.tau_ext.push_back(p.monitor->status == Status::kOk ||
                                    p.monitor->status == Status::kWarmingUp
                                ? p.monitor->tau_ext
                                : JointVector(JointVector::Zero(model.dof())));
    if (!p.collision) continue;
    const CollisionEvent& c = *p.collision;
    if (c.phase == Transition::kStarted || current < 0) {
      out.events.push_back(c.event);
      out.estimates.emplace_back();
      out.classes.emplace_back();
      current = static_cast<int>(out.events.size()) - 1;
    }
    const auto k = static_cast<size_t>(current);
    out.events[k] = c.event;
    out.classes[k] = c.classes;
    if (c.located) out.estimates[k] = c.estimate;
    if (c.phase == Transition::kEnded) {
      if (!c.located) out.estimates[k] = ContactEstimate{};  // the final estimate found none
      current = -1;
    }
  }
  const double us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
  out.us_per_sample = rec.samples.empty() ? 0.0 : us / static_cast<double>(rec.samples.size());
  return out;
}

}  // namespace proprio
