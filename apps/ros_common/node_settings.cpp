#include "node_settings.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "proprio/core/error.h"
#include "proprio/core/reaction.h"
#include "proprio/learned/learned.h"

namespace proprio::ros_common {

double Params::positive(const std::string& name, double fallback, bool zero_ok) const {
  const double v = value(name, fallback);
  if (!std::isfinite(v) || v < 0.0 || (!zero_ok && v == 0.0)) {
    std::ostringstream msg;
    msg << "parameter " << display(name) << " must be a finite number "
        << (zero_ok ? ">= 0" : "> 0") << ", not " << v;
    throw Error(msg.str());
  }
  return v;
}

namespace {

EstimatorKind estimatorKind(const Params& p, const std::string& s) {
  if (s == "momentum") return EstimatorKind::kMomentum;
  if (s == "direct") return EstimatorKind::kDirect;
  if (s == "robot") return EstimatorKind::kRobot;
  throw Error("parameter " + p.display("estimator") + ": '" + s +
              "' is not momentum, direct or robot");
}

JointVector jointVector(const std::vector<double>& v) {
  JointVector out(static_cast<int>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) out[static_cast<int>(i)] = v[i];
  return out;
}

// The estimator, the thresholds and the calibration.
MonitorOptions monitorOptions(const Params& p, const std::string& estimator,
                              const RobotModel& model) {
  MonitorOptions mo;
  mo.estimator = estimatorKind(p, estimator);
  const std::vector<double> th = p.value<std::vector<double>>("thresholds", {});
  if (!th.empty()) mo.detector.thresholds = jointVector(th);
  mo.detector.collision_thresholds =
      jointVector(p.value<std::vector<double>>("collision_thresholds", {}));
  DetectorOptions& d = mo.detector;
  d.collision_ratio = p.value("collision_ratio", d.collision_ratio);
  d.release_ratio = p.value("release_ratio", d.release_ratio);
  d.min_duration_s = p.value("min_duration", d.min_duration_s);
  d.announce_evidence_s = p.value("announce_evidence", d.announce_evidence_s);
  d.release_hold_s = p.value("release_hold", d.release_hold_s);
  d.continuous_after_s = p.value("continuous_after", d.continuous_after_s);
  const std::string adaptive = p.value<std::string>("adaptive_thresholds", "auto");
  if (adaptive != "auto" && adaptive != "on" && adaptive != "off")
    throw Error("parameter " + p.display("adaptive_thresholds") + ": '" + adaptive +
                "' is not auto, on or off");
  if (adaptive != "auto") d.adaptive.enabled = adaptive == "on";
  d.adaptive.multiple = p.checked("adaptive_multiple", d.adaptive.multiple, [](double v) {
    AdaptiveThresholdOptions a;
    a.multiple = v;
    checkOptions(a);
  });
  d.adaptive.warmup_s = p.checked("adaptive_warmup", d.adaptive.warmup_s, [](double v) {
    AdaptiveThresholdOptions a;
    a.warmup_s = v;
    checkOptions(a);
  });
  const std::string calibration = p.value<std::string>("calibration", "");
  if (!calibration.empty()) mo.calibration = Calibration::load(calibration, model);
  return mo;
}

// `localizer` (surface, paper, track or none) and its settings.
void localizerOptions(const Params& p, PipelineOptions& po) {
  const std::string loc = p.value<std::string>("localizer", "surface");
  if (loc == "none") {
    po.localization = PipelineLocalization::kOff;
    return;
  }
  if (loc != "surface" && loc != "paper" && loc != "track")
    throw Error("parameter " + p.display("localizer") + ": '" + loc +
                "' is not surface, paper, track or none");
  EventLocalizerOptions& eo = po.localizer;
  eo.method = loc == "paper"   ? LocalizationMethod::kPaper
              : loc == "track" ? LocalizationMethod::kTrack
                               : LocalizationMethod::kSurface;
  eo.period_s = p.value("localize_period", eo.period_s);
  // Each checked as the library checks the event localizer's options, the others at their
  // defaults.
  auto rule = [](auto set) {
    return [set](double v) {
      EventLocalizerOptions e;
      set(e, v);
      checkOptions(e, JointVector::Ones(1), 1);
    };
  };
  eo.rise.window_s = p.checked("rise_window", eo.rise.window_s,
                               rule([](auto& e, double v) { e.rise.window_s = v; }));
  eo.average_s =
      p.checked("localize_average", eo.average_s, rule([](auto& e, double v) { e.average_s = v; }));
  eo.baseline.window_s = p.checked("localize_baseline", eo.baseline.window_s,
                                   rule([](auto& e, double v) { e.baseline.window_s = v; }));
  eo.localizer.noise.min_joint_nm =
      p.checked("min_joint_noise", eo.localizer.noise.min_joint_nm,
                rule([](auto& e, double v) { e.localizer.noise.min_joint_nm = v; }));
  eo.localizer.surface.force_scale_n =
      p.checked("force_scale", eo.localizer.surface.force_scale_n,
                rule([](auto& e, double v) { e.localizer.surface.force_scale_n = v; }));
}

// `reaction` (a strategy, "none": off) and `reaction_policy` (rules on the learned classes).
void reactionOptions(const Params& p, PipelineOptions& po) {
  const std::string strategy = p.value<std::string>("reaction", "none");
  ReactionOptions& ro = po.reaction;
  try {
    ro.strategy = parseReactionStrategy(strategy);
    const auto rules = p.value<std::vector<std::string>>("reaction_policy", {});
    if (!rules.empty()) ro.policy.clear();
    for (const std::string& r : rules) ro.policy.push_back(parseReactionRule(r));
  } catch (const Error& e) {
    throw Error("parameter " + p.display("reaction") + " / " + p.display("reaction_policy") + ": " +
                e.what());
  }
  po.react = ro.strategy != ReactionStrategy::kNone;
}

}  // namespace

NodeSettings readNodeSettings(const Params& p, const RobotModel& model) {
  NodeSettings s;
  s.estimator = p.value("estimator", s.estimator);
  PipelineOptions& po = s.pipeline;
  po.monitor = monitorOptions(p, s.estimator, model);
  s.input.joint_names = p.value<std::vector<std::string>>("joint_names", {});
  s.input.gap_reset_s = p.value("gap_reset", s.input.gap_reset_s);
  s.input.external_max_age_s = p.value("external_max_age", s.input.external_max_age_s);
  s.external_torque_topic = p.value("external_torque_topic", s.external_torque_topic);
  s.input.expect_external_torque = !s.external_torque_topic.empty();
  s.joint_states_topic = p.value("joint_states_topic", s.joint_states_topic);
  localizerOptions(p, po);
  // Learned classes of each event (hard/soft, static/dynamic, accidental/intended), from the
  // robot's shipped models unless `learned_models` names another set ("none": off); a set
  // trained on another estimator is left out (the pipeline's notes say so).
  std::string learned_dir = p.value<std::string>("learned_models", "default");
  if (learned_dir == "default") learned_dir = LearnedModels::defaultDirectory(model);
  if (learned_dir != "none") po.learned_models = learned_dir;
  po.learned.class_horizon_s = p.value("class_horizon", po.learned.class_horizon_s);
  po.learned_must_match = false;
  reactionOptions(p, po);
  s.model_fit_window_s = p.positive("model_fit_window", s.model_fit_window_s);
  s.frame_id = p.value("frame_id", s.frame_id);
  s.marker_scale = p.value("marker_scale", s.marker_scale);
  s.queue_size = p.value("queue_size", s.queue_size);
  if (s.queue_size < 1)
    throw Error("parameter " + p.display("queue_size") + " must be >= 1, not " +
                std::to_string(s.queue_size));
  return s;
}

}  // namespace proprio::ros_common

namespace proprio::ros_common {

RobotModel robotFromUrdfText(const std::string& text, const std::string& name) {
  if (text.empty()) throw Error(name + ": the robot description is empty");
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("proprio_node_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string stem = fs::path(name).filename().string();
  if (stem.empty()) stem = "robot_description";
  const fs::path file = dir / (stem + ".urdf");
  std::ofstream(file) << text;
  try {
    RobotModel model = RobotModel::load(file.string());
    fs::remove_all(dir);
    return model;
  } catch (...) {
    fs::remove_all(dir);
    throw;
  }
}

EventFields eventFields(const CollisionEvent& c, const CollisionPipeline& pipeline) {
  const Event& e = c.event;
  const ContactEstimate& est = c.estimate;
  const int n = pipeline.model().dof();
  EventFields f;
  f.phase = c.phase == Transition::kStarted ? 0 : c.phase == Transition::kEnded ? 2 : 1;
  f.id = static_cast<std::uint32_t>(e.id);
  f.t_start = e.t_start;
  f.t_detect = e.t_detect;
  f.has_t_end = !e.ongoing();
  f.t_end = e.ongoing() ? 0.0 : e.t_end;
  f.located = c.located;
  f.link = static_cast<std::uint8_t>(c.located ? est.link : e.link);
  if (c.located) {
    f.point = est.point;
    f.force = est.force;
    f.s = est.s;
    f.ambiguous = est.ambiguous;
    f.residual = est.residual;
    f.t_peak = est.t;
    f.has_rise = std::isfinite(est.rise_s);
    f.rise = f.has_rise ? est.rise_s : 0.0;
    f.has_point_sd = std::isfinite(est.point_sd_m);
    f.point_sd = f.has_point_sd ? est.point_sd_m : 0.0;
    double total = 0.0;
    for (int k = 0; k < n; ++k) total += est.link_probability[static_cast<size_t>(k)];
    if (total > 0.0) {
      f.link_probabilities.assign(est.link_probability.begin(), est.link_probability.begin() + n);
      std::array<int, kMaxDof> set{};
      const int size = linkSet(est, n, set);
      f.link_set.assign(set.begin(), set.begin() + size);
    }
  }
  const double continuous_after = pipeline.monitor().options().detector.continuous_after_s;
  // As the JSON: "continuous" once longer than continuous_after, "single" once ended shorter,
  // "" (unknown) before.
  f.duration = e.duration(c.t) > continuous_after ? "continuous" : e.ongoing() ? "" : "single";
  const EventClasses& classes = c.classes;
  f.hardness = classes.hardness ? classes.hardness : "";
  f.hardness_from = classes.hardness && classes.hardness_from ? classes.hardness_from : "";
  f.motion = classes.motion ? classes.motion : "";
  f.intent = classes.intent ? classes.intent : "";
  f.method = pipeline.method();
  f.peak_ratio = e.peak_ratio;
  f.peak_tau_ext.assign(e.peak_tau_ext.data(), e.peak_tau_ext.data() + n);
  f.json = pipeline.toJson(c);
  return f;
}

}  // namespace proprio::ros_common
