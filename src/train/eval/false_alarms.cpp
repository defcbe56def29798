#include "proprio/train/false_alarms.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "proprio/core/error.h"
#include "proprio/core/monitor.h"

namespace proprio {

double RatioTail::probabilityOver(double level) const {
  if (!(scale > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return -std::expm1(-std::exp(-(level - location) / scale));
}

double RatioTail::perHour(double level) const { return probabilityOver(level) * 3600.0 / block_s; }

RatioTail fitRatioTail(const std::vector<double>& maxima, double block_s) {
  RatioTail fit;
  fit.block_s = block_s;
  fit.blocks = static_cast<long>(maxima.size());
  if (maxima.size() < 2) return fit;
  std::vector<double> x = maxima;
  std::sort(x.begin(), x.end());
  const double n = static_cast<double>(x.size());
  double b0 = 0.0, b1 = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    b0 += x[i];
    b1 += static_cast<double>(i) / (n - 1.0) * x[i];
  }
  b0 /= n;
  b1 /= n;
  const double l2 = 2.0 * b1 - b0;
  if (!(l2 > 0.0)) return fit;
  constexpr double kEulerGamma = 0.5772156649015329;
  fit.scale = l2 / std::log(2.0);
  fit.location = b0 - kEulerGamma * fit.scale;
  return fit;
}

namespace {

// Whether the detector's announcement rule fires on ratios r / scale: a stretch of consecutive
// samples over 1 that lasts min_duration_s, or whose ∫(r/scale − 1)dt (trapezoid, from its
// second sample) reaches evidence_s (> 0), as ThresholdDetector announces.
bool announces(const std::vector<double>& t, const std::vector<double>& r, double scale,
               double min_duration_s, double evidence_s) {
  bool in = false;
  double start = 0.0, evidence = 0.0, last_excess = 0.0, last_t = 0.0;
  for (size_t i = 0; i < r.size(); ++i) {
    const double excess = r[i] / scale - 1.0;
    if (!(excess > 0.0)) {
      in = false;
      continue;
    }
    if (!in) {
      in = true;
      start = t[i];
      evidence = 0.0;
    } else {
      evidence += 0.5 * (last_excess + excess) * (t[i] - last_t);
    }
    last_excess = excess;
    last_t = t[i];
    if (t[i] - start >= min_duration_s || (evidence_s > 0.0 && evidence >= evidence_s)) return true;
  }
  return false;
}

// The largest scale of the thresholds at which the rule still fires on the block (bisection:
// firing is monotone in the scale), relative to 1e-6.
double alarmScale(const std::vector<double>& t, const std::vector<double>& r,
                  const DetectorOptions& d) {
  double hi = 0.0;
  for (const double x : r) hi = std::max(hi, x);
  double lo = 0.0;
  if (!(hi > 0.0) || !announces(t, r, hi * 1e-9, d.min_duration_s, d.announce_evidence_s))
    return 0.0;
  while (hi - lo > 1e-6 * hi) {
    const double mid = 0.5 * (lo + hi);
    (announces(t, r, mid, d.min_duration_s, d.announce_evidence_s) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

QuietRatios quietRatios(const RobotModel& model, const Recording& rec,
                        const OfflineOptions& options, double block_s, double skip_after_s) {
  if (!rec.meta.labelled)
    throw Error(
        "quietRatios: the recording is not labelled (it needs to know when there is no "
        "contact)");
  QuietRatios out;
  CollisionMonitor monitor(model, options.monitor);
  const DetectorOptions& detector = monitor.options().detector;
  std::vector<double> block_t, block_r;
  const double t0 = rec.samples.empty() ? 0.0 : rec.samples.front().t;
  double last_contact = -1e300, prev_t = 0.0, block_start = 0.0, block_max = -1.0;
  bool in_block = false;
  double quiet_s = 0.0;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const Sample& s = rec.samples[i];
    if (i > 0 && s.t - prev_t > options.reset_gap_s) {
      monitor.reset();
      in_block = false;
    }
    prev_t = s.t;
    if (i < rec.truth.size() && rec.truth[i].contact) last_contact = s.t;
    const MonitorOutput& m = monitor.update(s);
    const bool quiet = s.t - t0 >= 0.5 && s.t - last_contact >= skip_after_s;
    if (quiet && m.detection.transition == Transition::kStarted) ++out.alarms;
    if (!quiet || m.status != Status::kOk || m.thresholds == nullptr) {
      in_block = false;
      continue;
    }
    double r = 0.0;
    for (int j = 0; j < model.dof(); ++j) {
      const double tau = m.tau_ext[j] - (m.offset ? (*m.offset)[j] : 0.0);
      r = std::max(r, std::abs(tau) / (*m.thresholds)[j]);
    }
    if (!in_block) {
      in_block = true;
      block_start = s.t;
      block_max = r;
      block_t.clear();
      block_r.clear();
    }
    block_max = std::max(block_max, r);
    block_t.push_back(s.t);
    block_r.push_back(r);
    if (s.t - block_start >= block_s) {
      out.maxima.push_back(block_max);
      out.alarm_scales.push_back(alarmScale(block_t, block_r, detector));
      quiet_s += s.t - block_start;
      in_block = false;
    }
  }
  out.hours = quiet_s / 3600.0;
  return out;
}

}  // namespace proprio
