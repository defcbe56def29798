// The closed loop of simulate --react, demo --react and react-eval, and its figures.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "closed_loop.h"
#include "common.h"
#include "proprio/core/error.h"
#include "proprio/core/recording.h"

namespace proprio::cli {

namespace {

// The pipeline of the closed loop: with classes, the robot's shipped learned models (which must
// have been trained on this estimator) and, where they give no hardness, the event's rise.
PipelineOptions loopOptions(const RobotModel& model, const ReactionOptions& r,
                            const MonitorOptions& m, bool classify) {
  PipelineOptions o;
  o.monitor = m;
  o.react = true;
  o.reaction = r;
  o.localization = classify ? PipelineLocalization::kForHardness : PipelineLocalization::kOff;
  if (classify) o.learned_models = LearnedModels::defaultDirectory(model);
  return o;
}

// A model set that does not fit is refused naming the flag that asked for it.
CollisionPipeline makePipeline(const RobotModel& model, const ReactionOptions& r,
                               const MonitorOptions& m, bool classify) {
  try {
    return CollisionPipeline(model, loopOptions(model, r, m, classify));
  } catch (const Error& e) {
    if (!classify) throw;
    throw Error(std::string("--classes: ") + e.what());
  }
}

}  // namespace

ClosedLoop::ClosedLoop(const RobotModel& model, const ReactionOptions& r, const MonitorOptions& m,
                       bool classify)
    : pipeline(makePipeline(model, r, m, classify)) {}

void ClosedLoop::attach(SimulationOptions& o) {
  o.react = [this](const Sample& s, const JointVector& q_cmd) -> const ReactionCommand* {
    const PipelineOutput& p = pipeline.update(s, &q_cmd);
    const MonitorOutput& out = *p.monitor;
    if (p.learned && p.learned->classified && p.learned->intent &&
        std::string_view(p.learned->intent) == "intended")
      intended_event = p.learned->classified_event;
    if (p.classified && p.classes->hardness) hardness[p.classes_event] = p.classes->hardness[0];
    event.push_back(out.event ? out.event->id : 0);
    intended.push_back(
        out.detection.in_collision && out.event && out.event->id == intended_event ? 1 : 0);
    const ReactionCommand& c = *p.reaction;
    detected.push_back(out.detection.transition == Transition::kStarted ? 1 : 0);
    active.push_back(p.reacting ? 1 : 0);
    started.push_back(p.reacting && c.t_start != last_start ? 1 : 0);
    if (p.reacting) last_start = c.t_start;
    return &c;
  };
}

namespace {

// Per true event: its first and last sample.
std::map<int, std::pair<size_t, size_t>> eventSpans(const Recording& rec) {
  std::map<int, std::pair<size_t, size_t>> span;
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    const int e = rec.truth[i].event;
    if (e <= 0) continue;
    auto [it, fresh] = span.try_emplace(e, i, i);
    if (!fresh) it->second.second = i;
  }
  return span;
}

double eventForce(const Recording& rec, size_t i, int e) {
  const TruthSample& ts = rec.truth[i];
  return ts.event == e && ts.has_force ? ts.force.norm() : 0.0;
}

// `started`: per sample, a reaction (or, without one, a detection) began there; `active`: a
// reaction's command was on.
ContactOutcome contactOutcome(const Recording& rec, int e, std::pair<size_t, size_t> se,
                              const ClosedLoop& loop, bool without_reaction) {
  const std::vector<char>& started = without_reaction ? loop.detected : loop.started;
  const std::vector<char>& active = loop.active;
  ContactOutcome c;
  const double t0 = rec.samples[se.first].t, t1 = rec.samples[se.second].t;
  for (size_t i = se.first; i <= se.second; ++i) {
    const double f = eventForce(rec, i, e);
    c.peak_n = std::max(c.peak_n, f);
    if (i > se.first) c.impulse_ns += f * (rec.samples[i].t - rec.samples[i - 1].t);
    if (active[i]) c.untouched = false;
    if (loop.intended[i]) c.intended = true;
    if (!c.hardness && loop.event[i] > 0) {
      const auto h = loop.hardness.find(loop.event[i]);
      if (h != loop.hardness.end()) c.hardness = h->second;
    }
  }
  c.duration_s = t1 - t0;
  c.during = se.first > 0 && active[se.first - 1];
  for (size_t i = se.first; !c.during && i < rec.samples.size(); ++i) {
    if (rec.samples[i].t > t1 + 0.25) break;
    if (!started[i]) continue;
    c.latency_ms = 1000.0 * (rec.samples[i].t - t0);
    double later = 0.0;
    for (size_t k = i; k <= se.second; ++k)
      if (rec.samples[k].t >= rec.samples[i].t + 0.1)
        later = std::max(later, eventForce(rec, k, e));
    c.residual = c.peak_n > 0.0 ? later / c.peak_n : NAN;
    break;
  }
  return c;
}

}  // namespace

std::vector<ContactOutcome> contactOutcomes(const Recording& rec, const ClosedLoop& loop,
                                            bool without_reaction) {
  std::vector<ContactOutcome> out;
  for (const auto& [e, se] : eventSpans(rec)) {
    ContactOutcome c = contactOutcome(rec, e, se, loop, without_reaction);
    if (c.peak_n > 0.0) out.push_back(c);
  }
  return out;
}

double quantileOf(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// Reactions (or, without one, detections) that started with no true contact on and none in
// the 0.3 s before: false alarms of the closed loop.
int falseStarts(const Recording& rec, const std::vector<char>& started) {
  int count = 0;
  size_t last_contact = 0;
  bool seen = false;
  for (size_t i = 0; i < started.size() && i < rec.truth.size(); ++i) {
    if (rec.truth[i].event > 0) {
      last_contact = i;
      seen = true;
    }
    if (started[i] && (!seen || rec.samples[i].t - rec.samples[last_contact].t > 0.3)) ++count;
  }
  return count;
}

// The figures of one row, by name, in the table's order.
std::vector<std::pair<const char*, double>> reactionFigures(const ReactRow& r) {
  std::vector<double> peak, impulse, dur, lat, res;
  double total = 0.0, max_peak = 0.0;
  int below = 0, judged = 0, over140 = 0, during = 0, untouched = 0, intended = 0;
  int intended_untouched = 0, hard = 0, soft = 0;
  for (const ContactOutcome& c : r.contacts) {
    peak.push_back(c.peak_n);
    impulse.push_back(c.impulse_ns);
    dur.push_back(c.duration_s);
    lat.push_back(c.latency_ms);
    res.push_back(c.residual);
    total += c.impulse_ns;
    max_peak = std::max(max_peak, c.peak_n);
    during += c.during;
    if (!std::isnan(c.residual)) {
      ++judged;
      below += c.residual < 0.1;
    }
    over140 += c.peak_n > 140.0;
    untouched += c.untouched;
    intended += c.intended;
    intended_untouched += c.intended && c.untouched;
    hard += c.hardness == 'h';
    soft += c.hardness == 's';
  }
  const double n = static_cast<double>(r.contacts.size());
  return {{"contacts", static_cast<double>(r.contacts.size())},
          {"contacts_during_a_reaction", during},
          {"peak_force_n_median", quantileOf(peak, 0.5)},
          {"peak_force_n_max", max_peak},
          {"impulse_ns_median", quantileOf(impulse, 0.5)},
          {"impulse_ns_per_minute", r.minutes > 0 ? total / r.minutes : NAN},
          {"contact_duration_s_median", quantileOf(dur, 0.5)},
          {"latency_ms_median", quantileOf(lat, 0.5)},
          {"latency_ms_p95", quantileOf(lat, 0.95)},
          {"residual_after_100ms_median", quantileOf(res, 0.5)},
          {"residual_below_10pct_share", judged ? static_cast<double>(below) / judged : NAN},
          {"peak_over_140n", over140},
          {"contacts_untouched_share", n > 0 ? untouched / n : NAN},
          {"contacts_classified_intended", intended},
          {"contacts_classified_hard", hard},
          {"contacts_classified_soft", soft},
          {"intended_untouched_share",
           intended > 0 ? static_cast<double>(intended_untouched) / intended : NAN},
          {"false_starts", r.false_starts},
          {"false_starts_per_hour", r.minutes > 0 ? r.false_starts * 60.0 / r.minutes : NAN}};
}

void printDemoReaction(std::ostream& os, const Recording& rec, const ClosedLoop& loop,
                       const std::string& strategy) {
  ReactRow row{rec.meta.scenario, strategy, contactOutcomes(rec, loop, false),
               rec.duration() / 60.0, falseStarts(rec, loop.started)};
  std::map<std::string, double> f;
  for (const auto& [metric, value] : reactionFigures(row)) f[metric] = value;
  os << "The " << strategy
     << " reaction, closed loop (the simulator's contact forces): " << fmt("%.0f", f["contacts"])
     << " contacts (" << fmt("%.0f", f["contacts_during_a_reaction"])
     << " began during a reaction), peak |F| median " << fmt("%.1f", f["peak_force_n_median"])
     << " N (max " << fmt("%.0f", f["peak_force_n_max"]) << "), force-time integral median "
     << fmt("%.2f", f["impulse_ns_median"]) << " N*s; from contact onset to the reaction median "
     << fmt("%.0f", f["latency_ms_median"]) << " ms (p95 " << fmt("%.0f", f["latency_ms_p95"])
     << "); below 10 % of its peak 100 ms after the reaction: "
     << fmt("%.2f", f["residual_below_10pct_share"]) << " of the contacts; "
     << fmt("%.0f", f["false_starts"]) << " reactions without a contact\n";
}

}  // namespace proprio::cli
