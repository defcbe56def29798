// Detection: the monitor's options, CollisionMonitor (per sample and over whole arrays), the
// offline run of a recording as `proprio detect` does it, events and their JSON.
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "bindings.h"
#include "convert.h"
#include "proprio/core/error.h"
#include "proprio/core/model_fit.h"
#include "proprio/core/monitor.h"
#include "proprio/core/offline.h"
#include "proprio/localization/events_json.h"
#include "proprio/train/evaluation.h"
#include "py_detection.h"
#include "py_recording.h"

namespace proprio::python {

DetectionResult::DetectionResult(py::ssize_t n, int dof_, bool with_offset,
                                 const MonitorOptions& options, double t_last_)
    : tau_ext(std::vector<py::ssize_t>{n, dof_}),
      thresholds(std::vector<py::ssize_t>{n, dof_}),
      status(n),
      in_collision(n),
      over_threshold(n),
      link(n),
      dof(dof_),
      estimator(toString(options.estimator)),
      continuous_after_s(options.detector.continuous_after_s),
      t_last(t_last_) {
  if (with_offset) {
    offset = py::array_t<double>(std::vector<py::ssize_t>{n, py::ssize_t{dof_}});
    off_ = offset.mutable_data();
  }
  tau_ = tau_ext.mutable_data();
  th_ = thresholds.mutable_data();
  status_ = status.mutable_data();
  inc_ = in_collision.mutable_data();
  over_ = over_threshold.mutable_data();
  link_ = link.mutable_data();
}

void DetectionResult::write(py::ssize_t i, const MonitorOutput& out) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  status_[i] = static_cast<std::uint8_t>(out.status);
  inc_[i] = out.detection.in_collision;
  over_[i] = out.detection.over_threshold;
  link_[i] = out.detection.link;
  for (int j = 0; j < dof; ++j) {
    const py::ssize_t k = i * dof + j;
    tau_[k] = out.tau_ext.size() == dof ? out.tau_ext[j] : nan;
    th_[k] = out.thresholds ? (*out.thresholds)[j] : nan;
    if (off_) off_[k] = out.offset && out.offset->size() == dof ? (*out.offset)[j] : 0.0;
  }
}

OwnedOutput::OwnedOutput(const MonitorOutput& o) { own(o); }

OwnedOutput& OwnedOutput::operator=(const OwnedOutput& o) {
  if (this != &o) own(o.out);
  return *this;
}

void OwnedOutput::own(const MonitorOutput& o) {
  out = o;
  if (o.event) event = *o.event;
  if (o.thresholds) thresholds = *o.thresholds;
  if (o.offset) offset = *o.offset;
  out.event = o.event ? &event : nullptr;
  out.thresholds = o.thresholds ? &thresholds : nullptr;
  out.offset = o.offset ? &offset : nullptr;
}

namespace {

// Flat Python properties over the nested MonitorOptions (estimator, detector, adaptive).
#define PROPRIO_OPTION(name, member, doc)                     \
  def_property(                                               \
      name, [](const MonitorOptions& o) { return o.member; }, \
      [](MonitorOptions& o, decltype(MonitorOptions{}.member) v) { o.member = v; }, doc)

void bindMonitorOptions(py::module_& m) {
  py::class_<MonitorOptions>(m, "MonitorOptions",
                             "CollisionMonitor's options; every default is the library's "
                             "(docs/design/defaults.md), as the CLI's.")
      .def(kwargsInit<MonitorOptions>("MonitorOptions"))
      .def_property(
          "estimator", [](const MonitorOptions& o) { return std::string(toString(o.estimator)); },
          [](MonitorOptions& o, const std::string& v) { o.estimator = parseEstimatorKind(v); },
          "'momentum' (default), 'direct' or 'robot' (the recording's tau_ext_robot).")
      .PROPRIO_OPTION("observer_gain", estimator_options.observer_gain, "K_O, 1/s.")
      .PROPRIO_OPTION("velocity_cutoff_hz", estimator_options.velocity_cutoff_hz,
                      "q-dot from q when a sample has no dq, Hz.")
      .PROPRIO_OPTION("acceleration_cutoff_hz", estimator_options.acceleration_cutoff_hz,
                      "Direct method's q-ddot filter, Hz.")
      .def_property(
          "thresholds",
          [](const MonitorOptions& o) -> py::object {
            if (o.detector.thresholds.size() == 0) return py::none();
            return toArray(o.detector.thresholds);
          },
          [](MonitorOptions& o, py::handle v) {
            o.detector.thresholds = v.is_none() ? JointVector() : jointVector(v, -1, "thresholds");
          },
          "Fixed thresholds on |tau_ext| per joint, N*m; None: the robot's.")
      .def_property(
          "adaptive",
          [](const MonitorOptions& o) -> py::object {
            if (!o.detector.adaptive.enabled) return py::none();
            return py::bool_(*o.detector.adaptive.enabled);
          },
          [](MonitorOptions& o, py::handle v) {
            if (v.is_none())
              o.detector.adaptive.enabled.reset();
            else
              o.detector.adaptive.enabled = v.cast<bool>();
          },
          "Adaptive thresholds: None (the robot's default), True or False.")
      .PROPRIO_OPTION("adaptive_multiple", detector.adaptive.multiple, "")
      .PROPRIO_OPTION("adaptive_floor_fraction", detector.adaptive.floor_fraction, "")
      .PROPRIO_OPTION("adaptive_window_s", detector.adaptive.window_s, "")
      .PROPRIO_OPTION("adaptive_warmup_s", detector.adaptive.warmup_s, "")
      .PROPRIO_OPTION("adaptive_speed_factor", detector.adaptive.speed_factor, "")
      .PROPRIO_OPTION("adaptive_rest_speed", detector.adaptive.rest_speed, "")
      .PROPRIO_OPTION("collision_ratio", detector.collision_ratio,
                      "Two levels: the collision level as a multiple of the thresholds.")
      .def_property(
          "collision_thresholds",
          [](const MonitorOptions& o) -> py::object {
            if (o.detector.collision_thresholds.size() == 0) return py::none();
            return toArray(o.detector.collision_thresholds);
          },
          [](MonitorOptions& o, py::handle v) {
            o.detector.collision_thresholds =
                v.is_none() ? JointVector() : jointVector(v, -1, "collision_thresholds");
          },
          "Two levels: the collision level per joint, N*m; None: collision_ratio's.")
      .PROPRIO_OPTION("release_ratio", detector.release_ratio, "")
      .PROPRIO_OPTION("min_duration_s", detector.min_duration_s, "")
      .PROPRIO_OPTION("announce_evidence_s", detector.announce_evidence_s, "")
      .PROPRIO_OPTION("release_hold_s", detector.release_hold_s, "")
      .PROPRIO_OPTION("continuous_after_s", detector.continuous_after_s, "")
      .PROPRIO_OPTION("max_time_step_s", max_time_step_s, "")
      .def_property(
          "calibration",
          [](const MonitorOptions& o) -> py::object {
            if (o.calibration.empty()) return py::none();
            return py::cast(o.calibration);
          },
          [](MonitorOptions& o, py::handle v) {
            o.calibration = v.is_none() ? Calibration{} : v.cast<Calibration>();
          },
          "A Calibration (proprio calibrate / fit_calibration) or None.");
}
#undef PROPRIO_OPTION

MonitorOptions optionsFrom(const py::object& options, const py::kwargs& kw) {
  return withOptions<MonitorOptions>(options, kw, "CollisionMonitor");
}

void bindEvent(py::module_& m) {
  py::class_<Event>(m, "Event", "One detected collision (t_end NaN while it lasts).")
      .def_readonly("id", &Event::id)
      .def_readonly("t_start", &Event::t_start)
      .def_readonly("t_detect", &Event::t_detect)
      .def_readonly("t_end", &Event::t_end)
      .def_readonly("link", &Event::link, "Threshold isolation: the most distal joint over.")
      .def_property_readonly("peak_tau_ext", [](const Event& e) { return toArray(e.peak_tau_ext); })
      .def_readonly("peak_ratio", &Event::peak_ratio)
      .def_readonly("t_peak", &Event::t_peak)
      .def_readonly("collision", &Event::collision, "It reached the collision level.")
      .def_readonly("t_collision", &Event::t_collision, "When (NaN before).")
      .def_property_readonly("ongoing", &Event::ongoing)
      .def("duration", &Event::duration, py::arg("t_now"))
      .def("__repr__", [](const Event& e) {
        return "<proprio.Event " + std::to_string(e.id) + ": t " + std::to_string(e.t_start) + "-" +
               std::to_string(e.t_end) + " s, link " + std::to_string(e.link) + ">";
      });
}

py::list eventsJson(const DetectionResult& r) {
  py::list out;
  const py::object loads = py::module_::import("json").attr("loads");
  for (const Event& e : r.events)
    out.append(
        loads(eventToJson(e, r.dof, "threshold", r.estimator, r.continuous_after_s, r.t_last)));
  return out;
}

void bindResult(py::module_& m) {
  py::class_<DetectionResult>(m, "DetectionResult",
                              "A detection run: per-sample arrays and the events.")
      .def_readonly("tau_ext", &DetectionResult::tau_ext, "(N, n) N*m; NaN where rejected.")
      .def_readonly("thresholds", &DetectionResult::thresholds,
                    "(N, n) N*m: what each sample was compared with.")
      .def_readonly("offset", &DetectionResult::offset,
                    "(N, n) N*m subtracted before detection (adaptive thresholds), else None.")
      .def_readonly("status", &DetectionResult::status, "(N,) proprio.Status codes.")
      .def_readonly("in_collision", &DetectionResult::in_collision)
      .def_readonly("over_threshold", &DetectionResult::over_threshold)
      .def_readonly("link", &DetectionResult::link, "(N,) threshold isolation, 0: none.")
      .def_readonly("events", &DetectionResult::events)
      .def_readonly("rejected", &DetectionResult::rejected)
      .def_readonly("warming_up", &DetectionResult::warming_up)
      .def_readonly("resets", &DetectionResult::resets)
      .def_readonly("us_per_sample", &DetectionResult::us_per_sample)
      .def(
          "events_json", &eventsJson,
          "The events as the dicts `proprio detect` writes (JSON Lines of docs/guide/formats.md).");
}

// Runs `step(i)` → MonitorOutput over n samples with the GIL released, filling a result.
template <class Step>
void runInto(DetectionResult& r, py::ssize_t n, Step step) {
  py::gil_scoped_release release;
  double busy_ns = 0.0;
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const MonitorOutput& out = step(i);
    busy_ns += static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count());
    r.write(i, out);
    trackEvents(r.events, out);
    if (out.status == Status::kWarmingUp)
      ++r.warming_up;
    else if (out.status != Status::kOk)
      ++r.rejected;
  }
  r.us_per_sample = n ? busy_ns / 1000.0 / static_cast<double>(n) : 0.0;
}

// A CollisionMonitor whose options stay with it (the C++ one keeps a reference to its model).
class PyMonitor {
 public:
  PyMonitor(const RobotModel& model, const MonitorOptions& options)
      : model_(model), monitor_(model_, options) {}
  OwnedOutput update(double t, py::handle q, py::handle dq, py::handle tau, py::handle ext) {
    const SampleArrays a(py::make_tuple(t), asRow(q), asRow(dq), asRow(tau), asRow(ext),
                         model_.dof());
    Sample s = Sample::zeros(model_.dof());
    a.fill(0, s);
    return OwnedOutput(monitor_.update(s));
  }
  DetectionResult run(py::handle t, py::handle q, py::handle dq, py::handle tau, py::handle ext) {
    const SampleArrays a(t, q, dq, tau, ext, model_.dof());
    DetectionResult r = makeResult(a.size(), a.size() ? a.tLast() : 0.0);
    Sample s = Sample::zeros(model_.dof());
    runInto(r, a.size(), [&](py::ssize_t i) -> const MonitorOutput& {
      a.fill(i, s);
      return monitor_.update(s);
    });
    return r;
  }
  DetectionResult runRecording(const PyRecording& rec) {
    checkDof(rec);
    const auto n = static_cast<py::ssize_t>(rec.rec.samples.size());
    DetectionResult r = makeResult(n, n ? rec.rec.samples.back().t : 0.0);
    runInto(r, n, [&](py::ssize_t i) -> const MonitorOutput& {
      return monitor_.update(rec.rec.samples[static_cast<size_t>(i)]);
    });
    return r;
  }
  void reset() { monitor_.reset(); }
  void setReacting(bool on) { monitor_.setReacting(on); }
  const MonitorOptions& options() const { return monitor_.options(); }
  const RobotModel& model() const { return model_; }

 private:
  static py::object asRow(py::handle v) {
    if (v.is_none()) return py::none();
    return Array::ensure(v).attr("reshape")(1, -1);
  }
  void checkDof(const PyRecording& rec) const {
    if (rec.rec.meta.joints != model_.dof())
      throw py::value_error("the recording has " + std::to_string(rec.rec.meta.joints) +
                            " joints, the monitor's robot " + std::to_string(model_.dof()));
  }
  // The monitor's options are normalized: adaptive is set.
  DetectionResult makeResult(py::ssize_t n, double t_last) const {
    const MonitorOptions& o = monitor_.options();
    return DetectionResult(n, model_.dof(), o.detector.adaptive.enabled.value_or(false), o, t_last);
  }
  RobotModel model_;
  CollisionMonitor monitor_;
};

void requireEstimatorInputs(const PyRecording& r, const MonitorOptions& o) {
  if (o.estimator != EstimatorKind::kRobot) return;
  for (const Sample& s : r.rec.samples)
    if (s.has_tau_ext_robot) return;
  throw Error((r.dir.empty() ? std::string("recording") : r.dir + "/samples.csv") +
              ": estimator 'robot' needs the tau_ext_robot columns, which this recording does "
              "not fill");
}

// `proprio detect`: the recording through StreamRun (the monitor reset across time gaps).
DetectionResult detect(const PyRecording& rec, const RobotModel* model_arg,
                       const py::object& options, double reset_gap_s, const py::kwargs& kw) {
  const RobotModel model = modelFor(rec, model_arg);
  OfflineOptions o;
  o.monitor = optionsFrom(options, kw);
  o.reset_gap_s = reset_gap_s;
  requireEstimatorInputs(rec, o.monitor);
  warnIfModelMisfits(rec, model, o.monitor);
  StreamRun run(model, o);
  const auto n = static_cast<py::ssize_t>(rec.rec.samples.size());
  const DetectorOptions d = withModelDefaults(model, o.monitor.detector);
  DetectionResult r(n, model.dof(), *d.adaptive.enabled, o.monitor,
                    n ? rec.rec.samples.back().t : 0.0);
  runInto(r, n, [&](py::ssize_t i) -> const MonitorOutput& {
    return run.step(rec.rec.samples[static_cast<size_t>(i)]);
  });
  const OfflineResult done = run.finish();
  r.resets = done.resets;
  r.us_per_sample = done.us_per_sample;
  return r;
}

py::dict evaluateDetection(const PyRecording& rec, const DetectionResult& r,
                           const RobotModel* model_arg, double match_tolerance_s) {
  if (!rec.rec.meta.labelled) throw py::value_error("the recording has no ground truth");
  const auto n = static_cast<py::ssize_t>(rec.rec.samples.size());
  if (r.in_collision.shape(0) != n)
    throw py::value_error("the result has " + std::to_string(r.in_collision.shape(0)) +
                          " samples, the recording " + std::to_string(n));
  const RobotModel model = modelFor(rec, model_arg);
  std::vector<char> predicted(static_cast<size_t>(n)), over(static_cast<size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    predicted[static_cast<size_t>(i)] = r.in_collision.data()[i] ? 1 : 0;
    over[static_cast<size_t>(i)] = r.over_threshold.data()[i] ? 1 : 0;
  }
  JointVector th(model.dof());
  for (int j = 0; j < model.dof(); ++j) th[j] = n ? r.thresholds.data()[j] : 0.0;
  const DetectionMetrics mm = proprio::evaluateDetection(
      rec.rec, r.events, predicted, {match_tolerance_s}, truthTorqueRatio(model, rec.rec, th));
  py::dict d;
  d["truth_events"] = mm.truth_events;
  d["detected_truth_events"] = mm.detected_truth_events;
  d["missed_events"] = mm.missed_events;
  d["detected_events"] = mm.detected_events;
  d["false_alarms"] = mm.false_alarms;
  d["false_alarms_per_hour"] = mm.false_alarms_per_hour;
  d["event_recall"] = mm.event_recall;
  d["delay_ms_median"] = mm.delay_ms_median;
  d["delay_ms_p95"] = mm.delay_ms_p95;
  d["delays_ms"] = mm.delays_ms;
  d["frame_accuracy_event_state"] = mm.frame_accuracy;
  d["frame_accuracy"] = frameAccuracy(rec.rec, over);
  d["link_accuracy"] = mm.link_accuracy;
  d["link_evaluated"] = mm.link_evaluated;
  return d;
}

void bindOutput(py::module_& m) {
  py::class_<OwnedOutput>(m, "MonitorOutput", "What CollisionMonitor.update said of a sample.")
      .def_property_readonly(
          "status", [](const OwnedOutput& o) { return o.out.status; }, "A proprio.Status.")
      .def_property_readonly(
          "status_text", [](const OwnedOutput& o) { return std::string(toString(o.out.status)); })
      .def_property_readonly("ok", [](const OwnedOutput& o) { return o.out.status == Status::kOk; })
      .def_property_readonly("tau_ext", [](const OwnedOutput& o) { return toArray(o.out.tau_ext); })
      .def_property_readonly("in_collision",
                             [](const OwnedOutput& o) { return o.out.detection.in_collision; })
      .def_property_readonly("over_threshold",
                             [](const OwnedOutput& o) { return o.out.detection.over_threshold; })
      .def_property_readonly("link", [](const OwnedOutput& o) { return o.out.detection.link; })
      .def_property_readonly("collision",
                             [](const OwnedOutput& o) { return o.out.detection.collision; })
      .def_property_readonly("escalated",
                             [](const OwnedOutput& o) { return o.out.detection.escalated; })
      .def_property_readonly("transition",
                             [](const OwnedOutput& o) {
                               switch (o.out.detection.transition) {
                                 case Transition::kStarted:
                                   return "started";
                                 case Transition::kEnded:
                                   return "ended";
                                 default:
                                   return "none";
                               }
                             })
      .def_property_readonly("event",
                             [](const OwnedOutput& o) -> py::object {
                               if (!o.out.event) return py::none();
                               return py::cast(o.event);
                             })
      .def_property_readonly(
          "thresholds",
          [](const OwnedOutput& o) -> py::object {
            if (!o.out.thresholds) return py::none();
            return toArray(o.thresholds);
          },
          "The thresholds the detector compared with (the adaptive ones once ready), N*m.")
      .def_property_readonly(
          "offset",
          [](const OwnedOutput& o) -> py::object {
            if (!o.out.offset) return py::none();
            return toArray(o.offset);
          },
          "With adaptive thresholds: the quiet mean subtracted before detection, N*m; None "
          "without them.");
}

}  // namespace

void bindDetection(py::module_& m) {
  py::enum_<Status>(m, "Status", "What the per-sample path said of a sample.")
      .value("OK", Status::kOk)
      .value("WRONG_SIZE", Status::kWrongSize)
      .value("NON_FINITE", Status::kNonFinite)
      .value("NON_INCREASING_TIME", Status::kNonIncreasingTime)
      .value("MISSING_ESTIMATE", Status::kMissingEstimate)
      .value("WARMING_UP", Status::kWarmingUp)
      .value("IMPLAUSIBLE", Status::kImplausible)
      .value("TIME_JUMP", Status::kTimeJump);
  bindMonitorOptions(m);
  bindEvent(m);
  bindResult(m);
  bindOutput(m);
  py::class_<PyMonitor>(m, "CollisionMonitor",
                        "The streaming monitor: checks each sample, estimates tau_ext and "
                        "detects collisions; its state carries on from call to call.")
      .def(py::init([](const RobotModel& model, const py::object& options, const py::kwargs& kw) {
             return std::make_unique<PyMonitor>(model, optionsFrom(options, kw));
           }),
           py::arg("model"), py::arg("options") = py::none(),
           "CollisionMonitor(model, options=None, **option_overrides); raises proprio.Error on "
           "bad options.")
      .def("update", &PyMonitor::update, py::arg("t"), py::arg("q"), py::arg("dq"), py::arg("tau"),
           py::arg("tau_ext_robot") = py::none(), "One sample (dq may be None): a MonitorOutput.")
      .def("run", &PyMonitor::run, py::arg("t"), py::arg("q"), py::arg("dq"), py::arg("tau"),
           py::arg("tau_ext_robot") = py::none(),
           "Every row of the arrays (t (N,), q/dq/tau (N, n); dq may be None) as samples, in "
           "order, the GIL released: a DetectionResult.")
      .def("run", &PyMonitor::runRecording, py::arg("recording"),
           "Every sample of a recording (no copy of its samples).")
      .def("reset", &PyMonitor::reset)
      .def("set_reacting", &PyMonitor::setReacting, py::arg("on"),
           "Whether a reaction moves the arm off its plan (after each Reaction.update: its "
           "command's mode is not 'nominal'): while it does and for the adaptive warm-up after, "
           "the adaptive thresholds learn nothing and stay at or above the fixed ones.")
      .def_property_readonly("options", &PyMonitor::options)
      .def_property_readonly("model", &PyMonitor::model);
  m.def("detect", &detect, py::arg("recording"), py::arg("model") = nullptr,
        py::arg("options") = py::none(), py::arg("reset_gap_s") = OfflineOptions{}.reset_gap_s,
        "The recording through a new monitor as `proprio detect` runs it (reset across time "
        "gaps longer than reset_gap_s); option overrides as keywords. model: the recording's "
        "robot unless given.");
  m.def(
      "check_model_fit",
      [](const PyRecording& rec, const RobotModel* model_arg, const py::object& options,
         double seconds, const py::kwargs& kw) {
        const RobotModel model = modelFor(rec, model_arg);
        const ModelFit f = checkModelFit(model, rec.rec.samples, optionsFrom(options, kw), seconds);
        py::dict d;
        d["samples"] = f.samples;
        d["judged"] = f.judged;
        d["fits"] = f.fits;
        d["warning"] = f.warning;
        d["median_ratio"] =
            f.median_ratio.size() ? py::object(toArray(f.median_ratio)) : py::none();
        d["beyond_limits"] =
            f.beyond_limits.size() ? py::object(toArray(f.beyond_limits)) : py::none();
        return d;
      },
      py::arg("recording"), py::arg("model") = nullptr, py::arg("options") = py::none(),
      py::arg("seconds") = 120.0,
      "Whether the model fits the recording's samples (its tau_ext against its thresholds, the "
      "joints against its limits) over its first `seconds`: dict with fits, warning, "
      "median_ratio, beyond_limits. detect() and localize() warn (UserWarning) when it does "
      "not.");
  m.def("evaluate_detection", &evaluateDetection, py::arg("recording"), py::arg("result"),
        py::arg("model") = nullptr,
        py::arg("match_tolerance_s") = DetectionEvaluationOptions{}.match_tolerance_s,
        "Detection figures of a result against the recording's ground truth (dict).");
}

}  // namespace proprio::python
