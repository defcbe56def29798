#include "proprio/localization/quiet_noise.h"

namespace proprio {

JointVector baselineBefore(const Recording& rec, const std::vector<JointVector>& tau_ext, double t,
                           double not_before, const TorqueBaseline& baseline,
                           const JointVector* fallback) {
  const int dof = tau_ext.empty() ? 0 : static_cast<int>(tau_ext.front().size());
  JointVector sum = JointVector::Zero(dof);
  if (baseline.window_s <= 0.0) return sum;
  const double to = t - baseline.gap_s;
  const double from = std::max(to - baseline.window_s, not_before);
  int count = 0;
  for (size_t i = sampleIndexAt(rec.samples, from); i < tau_ext.size() && rec.samples[i].t <= to;
       ++i) {
    if (!tau_ext[i].allFinite()) continue;
    sum += tau_ext[i];
    ++count;
  }
  if (count == 0 && fallback) return *fallback;
  return count > 0 ? JointVector(sum / count) : sum;
}

JointVector quietTorqueRms(const Recording& rec, const OfflineResult& detection, double margin_s,
                           long min_samples, const TorqueBaseline& baseline) {
  const size_t n = std::min(rec.samples.size(), detection.tau_ext.size());
  if (n == 0) return {};
  const int dof = static_cast<int>(detection.tau_ext.front().size());
  JointVector sum2 = JointVector::Zero(dof);
  long count = 0;
  size_t next = 0;  // the first event that ends after the sample's time − margin
  const auto& events = detection.events;
  const bool with_baseline = baseline.window_s > 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double t = rec.samples[i].t;
    while (next < events.size() && !events[next].ongoing() && events[next].t_end + margin_s < t)
      ++next;
    if (next < events.size() && events[next].t_start - margin_s <= t) continue;
    if (!detection.tau_ext[i].allFinite()) continue;
    if (!with_baseline) {
      sum2.array() += detection.tau_ext[i].array().square();
      ++count;
      continue;
    }
    // The baseline's whole window quiet too: after the last event's end + margin.
    const double quiet_since = next > 0 ? events[next - 1].t_end + margin_s : rec.samples[0].t;
    const double from = t - baseline.gap_s - baseline.window_s;
    if (from < quiet_since) continue;
    const JointVector b = baselineBefore(rec, detection.tau_ext, t, from, baseline);
    sum2.array() += (detection.tau_ext[i] - b).array().square();
    ++count;
  }
  if (count < min_samples) return {};
  return (sum2 / static_cast<double>(count)).cwiseSqrt();
}

}  // namespace proprio
