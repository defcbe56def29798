// proprio demo: the whole pipeline, live, on a simulated stream.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "closed_loop.h"
#include "commands.h"
#include "common.h"
#include "proprio/core/monitor.h"
#include "proprio/core/offline.h"
#include "proprio/core/reaction.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/learned/learned.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/localization/localization.h"
#include "proprio/sim/simulator.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/report.h"

namespace proprio::cli {
namespace {

struct DemoArgs {
  SequenceArgs sequence;
  CommonDetectOptions common;
  std::string report = "demo-report.html";  // the HTML report written at the end; "": none
  // Closed loop: the reaction strategy (reaction.h; "none": the closed loop without a reaction,
  // for comparison); "": the open loop.
  std::string react;
};

// The demo's live part: each sample of the simulated stream through the threshold detector,
// the surface localizer and (when the robot has them) the shipped learned models, printed as
// it happens and tallied against the truth for the summary.
class Demo {
 public:
  Demo(const RobotModel& model, const DemoArgs& args, const OfflineOptions& options)
      : model_(model),
        args_(args),
        options_(options),
        run_(model, options, [this](const Event& e, Transition tr) { printEvent(e, tr); }),
        where_(model, withModelDefaults(model, options.monitor.detector).thresholds,
               whereOptions(options)) {}

  // The localizer's defaults, each collision's rise measured without the observer's lag.
  static EventLocalizerOptions whereOptions(const OfflineOptions& options) {
    EventLocalizerOptions eo;
    eo.rise.observer_gain = observerLagGain(options.monitor);
    return eo;
  }

  // The shipped learned models, when the robot has them: the SVM detector beside the threshold
  // one, and each collision's classes 200 ms after its start.
  void loadLearned() {
    const std::string dir = LearnedModels::defaultDirectory(model_);
    if (dir.empty()) return;
    learned_ = std::make_unique<LearnedModels>(model_, dir);
    if (learned_->estimator() == args_.common.estimator) {
      std::cout << "learned models: " << learned_->describe() << "\n";
    } else {
      std::cout << "learned models: not used (trained on the " << learned_->estimator()
                << " estimate, this run uses " << args_.common.estimator << ")\n";
      learned_.reset();
    }
  }

  void step(const Sample& s, const TruthSample& ts) {
    now_ = s.t;
    if (ts.contact) {
      recent_truth_ = ts;
      recent_truth_t_ = s.t;
    }
    const MonitorOutput& out = run_.step(s);
    truth_log_.emplace_back(s.t, ts);
    localize(s, out);
    if (learned_) classify(s, out);
  }

  void summary(const Recording& rec) {
    const OfflineResult r = run_.finish();
    const JointVector th = withModelDefaults(model_, options_.monitor.detector).thresholds;
    const DetectionMetrics m =
        evaluateDetection(rec, r.events, r.in_collision, {}, truthTorqueRatio(model_, rec, th));
    std::cout << "Comparison with ground truth:\n";
    printMetrics(std::cout, m);
    std::cout << "  cost: " << fmt("%.2f", r.us_per_sample)
              << " us per sample (estimate + detect)\n";
    printWhereSummary();
    if (learned_ && learned_state_.size() == rec.samples.size()) printLearnedSummary(rec, m);
  }

 private:
  bool truthIsRecent() const { return now_ - recent_truth_t_ < 0.3; }

  void printEvent(const Event& e, Transition tr) {
    if (tr == Transition::kStarted) {
      int j_peak = 0;
      e.peak_tau_ext.cwiseAbs().maxCoeff(&j_peak);
      std::cout << "  t = " << fmt("%7.3f", e.t_detect) << " s  collision: link " << e.link
                << "  peak |tau_ext| " << fmt("%5.2f", std::abs(e.peak_tau_ext[j_peak]))
                << " N*m (joint " << j_peak + 1 << ")";
      if (truthIsRecent())
        std::cout << "   [truth: link " << recent_truth_.link << ", "
                  << fmt("%.0f", recent_truth_.force.norm()) << " N, " << recent_truth_.hardness
                  << " " << recent_truth_.motion << "]";
      else
        std::cout << "   [truth: no contact]";
      std::cout << "\n" << std::flush;
      return;
    }
    const double dur = e.duration(e.t_end);
    std::cout << "  t = " << fmt("%7.3f", e.t_end) << " s  ended after " << fmt("%.2f", dur)
              << " s ("
              << (dur > options_.monitor.detector.continuous_after_s ? "continuous" : "single")
              << ")\n"
              << std::flush;
  }

  // Where and how hard: the surface localizer on the same stream (EventLocalizer, the noise
  // measured as it goes); each collision's final estimate at its torque peak, against the truth
  // there.
  void localize(const Sample& s, const MonitorOutput& out) {
    if (!where_.update(s, out) || out.detection.transition != Transition::kEnded ||
        !where_.estimate().valid)
      return;
    const ContactEstimate& e = where_.estimate();
    const auto at = std::lower_bound(
        truth_log_.begin(), truth_log_.end(), where_.peakTime() - 1e-9,
        [](const std::pair<double, TruthSample>& x, double t) { return x.first < t; });
    std::cout << "  t = " << fmt("%7.3f", s.t) << " s  where (surface method, at the torque "
              << "peak t = " << fmt("%.3f", where_.peakTime()) << " s): link " << e.link
              << ", point (" << fmt("%.3f", e.point.x()) << ", " << fmt("%.3f", e.point.y()) << ", "
              << fmt("%.3f", e.point.z()) << ") m";
    // The spread of the point's posterior over the links (not a bound on the error).
    if (std::isfinite(e.point_sd_m))
      std::cout << " +- " << fmt("%.1f", 100.0 * e.point_sd_m) << " cm";
    std::cout << ", " << fmt("%.0f", e.force.norm()) << " N" << (e.ambiguous ? " (ambiguous)" : "");
    // A rise of 0: the torque rose faster than the observer's own step (an impulse-like strike).
    const char* by_rise = riseHardness(e.rise_s, RiseOptions{});
    if (by_rise)
      std::cout << ", rise " << (e.rise_s > 0.0 ? fmt("%.0f", 1000.0 * e.rise_s) : "~0") << " ms ("
                << by_rise << ")";
    if (at != truth_log_.end() && at->second.contact && at->second.has_point) {
      const TruthSample& t = at->second;
      const double err = 100.0 * (e.point - t.point).norm();
      std::cout << "   [truth: link " << t.link << ", " << fmt("%.1f", err) << " cm away, "
                << fmt("%.0f", t.force.norm()) << " N" << (t.hardness.empty() ? "" : ", ")
                << t.hardness << "]";
      ++where_judged_;
      where_right_ += e.link == t.link;
      if (by_rise && !t.hardness.empty()) {
        ++rise_judged_;
        rise_right_ += t.hardness == by_rise;
      }
      where_err_cm_.push_back(err);
    }
    std::cout << "\n" << std::flush;
  }

  void classify(const Sample& s, const MonitorOutput& out) {
    const LearnedOutput& lo = learned_->update(s, out);
    learned_state_.push_back(lo.detection.in_collision);
    if (lo.detection.transition == Transition::kStarted) learned_events_.push_back(*lo.event);
    if (lo.detection.transition == Transition::kEnded) learned_events_.back() = *lo.event;
    if (!lo.classified) return;
    std::cout << "  t = " << fmt("%7.3f", s.t) << " s  classes of collision " << lo.classified_event
              << " (its first 200 ms): link " << lo.link << ", "
              << (lo.hardness ? lo.hardness : "?") << ", " << (lo.motion ? lo.motion : "?") << ", "
              << (lo.intent ? lo.intent : "?");
    if (truthIsRecent()) {
      std::cout << "   [truth: link " << recent_truth_.link << ", " << recent_truth_.hardness
                << ", " << recent_truth_.motion << ", " << recent_truth_.intent << "]";
      if (lo.link > 0) {
        ++link_judged_;
        link_right_ += lo.link == recent_truth_.link;
      }
      const char* got[3] = {lo.hardness, lo.motion, lo.intent};
      const std::string* want[3] = {&recent_truth_.hardness, &recent_truth_.motion,
                                    &recent_truth_.intent};
      for (int c = 0; c < 3; ++c)
        if (got[c] && !want[c]->empty()) {
          ++class_judged_[c];
          class_right_[c] += *want[c] == got[c];
        }
    }
    std::cout << "\n" << std::flush;
  }

  void printWhereSummary() const {
    if (where_judged_ == 0) return;
    double sq = 0.0;
    for (double e : where_err_cm_) sq += e * e;
    std::vector<double> sorted = where_err_cm_;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::cout << "  where (surface method, at each detected collision's torque peak in contact): "
              << "link " << where_right_ << "/" << where_judged_ << ", point error median "
              << fmt("%.1f", median) << " cm, RMS "
              << fmt("%.1f", std::sqrt(sq / static_cast<double>(where_err_cm_.size()))) << " cm";
    if (rise_judged_ > 0)
      std::cout << "; hard/soft by the rise (under 40 ms: hard) " << rise_right_ << "/"
                << rise_judged_;
    std::cout << "\n";
  }

  void printLearnedSummary(const Recording& rec, const DetectionMetrics& m) const {
    std::cout << "The learned detector (shipped SVM) on the same stream:\n";
    printMetrics(std::cout, evaluateDetection(rec, learned_events_, learned_state_), false);
    const char* names[3] = {"hard/soft", "static/dynamic", "accidental/intended"};
    std::cout << "  link of the detected collisions (event forest, first 200 ms): " << link_right_
              << "/" << link_judged_ << " (threshold isolation: " << fmt("%.3f", m.link_accuracy)
              << " of " << m.link_evaluated << " events)\n";
    std::cout << "  classes of the detected collisions, against the truth:";
    for (int c = 0; c < 3; ++c)
      std::cout << " " << names[c] << " " << class_right_[c] << "/" << class_judged_[c]
                << (c < 2 ? ";" : "\n");
  }

  const RobotModel& model_;
  const DemoArgs& args_;
  const OfflineOptions& options_;
  StreamRun run_;
  EventLocalizer where_;
  std::unique_ptr<LearnedModels> learned_;
  TruthSample recent_truth_;
  double recent_truth_t_ = -1e9, now_ = 0.0;
  std::vector<std::pair<double, TruthSample>> truth_log_;  // for the truth at a past peak
  long where_judged_ = 0, where_right_ = 0, rise_judged_ = 0, rise_right_ = 0;
  std::vector<double> where_err_cm_;
  std::vector<Event> learned_events_;
  std::vector<char> learned_state_;
  long class_right_[3] = {0, 0, 0}, class_judged_[3] = {0, 0, 0}, link_right_ = 0, link_judged_ = 0;
};

int runDemo(const DemoArgs& args) {
  const SequenceArgs& a = args.sequence;
  checkSampleCount(a.duration_s, a.rate_hz);
  const RobotModel model = loadRobot(a.robot);
  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = a.duration_s;
  so.output_rate_hz = a.rate_hz;
  so.seed = a.seed;
  so.with_velocity = !a.no_velocity;
  const OfflineOptions options = makeOptions(model, args.common, a.rate_hz);
  std::cout << "proprio demo: simulating " << model.name() << " for " << fmt("%.0f", a.duration_s)
            << " s at " << fmt("%.0f", a.rate_hz)
            << " Hz (MuJoCo; mixed hard and soft collisions on random links; joint impedance 200 "
               "N*m/rad; model error and sensor noise), detecting online with the "
            << args.common.estimator << " estimator and the paper's thresholds\n";
  // The monitor sees each sample as the simulated robot produces it.
  Demo demo(model, args, options);
  demo.loadLearned();
  so.on_sample = [&](const Sample& s, const TruthSample& ts) { demo.step(s, ts); };
  std::unique_ptr<ClosedLoop> loop;
  if (!args.react.empty()) {
    ReactionOptions r;
    r.strategy = parseReactionStrategy(args.react);
    MonitorOptions m = options.monitor;
    m.detector = reactionDetectorOptions(m.detector);
    loop = std::make_unique<ClosedLoop>(model, r, m);
    loop->attach(so);
    std::cout << "closed loop: the " << args.react
              << " reaction drives the controller (docs/design/reaction.md)\n";
  }
  const Recording rec = simulate(model, a.robot, so);
  demo.summary(rec);
  if (loop) printDemoReaction(std::cout, rec, *loop, args.react);
  if (!args.report.empty()) {
    ReportOptions ro;
    ro.offline = options;
    ro.title = "proprio demo: " + model.name() + ", " + fmt("%.0f", a.duration_s) +
               " s of mixed collisions";
    writeReport(args.report,
                {{"demo (simulated " + model.name() + ", seed " + std::to_string(a.seed) + ")",
                  &rec, model}},
                ro, std::cout);
  }
  return 0;
}

}  // namespace

void addDemo(CLI::App& app, Commands& commands) {
  auto demo = std::make_shared<DemoArgs>();
  auto* c_demo = app.add_subcommand(
      "demo",
      "The main job: the simulated iiwa 14 (MuJoCo) moving through mixed hard and soft "
      "collisions, detected online sample by sample as it moves; prints each collision as it is "
      "detected (time, link, peak torque, the truth beside it), then a comparison with the "
      "ground truth.");
  demo->sequence.duration_s = 120.0;
  addSequenceOptions(c_demo, demo->sequence, false);
  addDetectorOptions(c_demo, demo->common);
  c_demo
      ->add_option("--report", demo->report,
                   "Write the HTML report of the run here at its end (\"\": none)")
      ->capture_default_str();
  c_demo
      ->add_option("--react", demo->react,
                   "Closed loop: this reaction strategy's command drives the simulated "
                   "controller (its own monitor announcing after 3 ms); prints what the "
                   "contacts did to the robot (stop, reflex, compliance, admittance; none: the "
                   "same without a reaction, to compare)")
      ->check(CLI::IsMember({"none", "stop", "reflex", "compliance", "admittance"}));
  commands.push_back({c_demo, [demo] { return runDemo(*demo); }});
}

}  // namespace proprio::cli
