// Localization: the localizers on one torque vector, the event localizer beside a monitor, and
// the offline localization of a recording's events as `proprio localize` does it.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>
#include <cmath>

#include <limits>
#include <memory>

#include "bindings.h"
#include "convert.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/localization/events_json.h"
#include "proprio/localization/localization.h"
#include "proprio/pipeline/analysis.h"
#include "proprio/train/evaluation.h"
#include "py_detection.h"
#include "py_localization.h"
#include "py_recording.h"

namespace proprio::python {

namespace {

LocalizationMethod parseMethod(const std::string& name) {
  if (name == "surface") return LocalizationMethod::kSurface;
  if (name == "paper") return LocalizationMethod::kPaper;
  if (name == "event") return LocalizationMethod::kEvent;
  if (name == "track") return LocalizationMethod::kTrack;
  throw Error("method: 'surface', 'paper', 'event' or 'track', got '" + name + "'");
}

void bindEstimate(py::module_& m) {
  py::class_<PyEstimate>(m, "ContactEstimate",
                         "Where and how hard: link 1..n, point and force in the base frame.")
      .def_property_readonly("valid", [](const PyEstimate& p) { return p.e.valid; })
      .def_property_readonly("link", [](const PyEstimate& p) { return p.e.link; })
      .def_property_readonly(
          "point", [](const PyEstimate& p) { return p.e.point; }, "m")
      .def_property_readonly(
          "force", [](const PyEstimate& p) { return p.e.force; }, "On the robot, N.")
      .def_property_readonly("s", [](const PyEstimate& p) { return p.e.s; })
      .def_property_readonly("residual", [](const PyEstimate& p) { return p.e.residual; })
      .def_property_readonly("objective", [](const PyEstimate& p) { return p.e.objective; })
      .def_property_readonly("ambiguous", [](const PyEstimate& p) { return p.e.ambiguous; })
      .def_property_readonly("alternatives",
                             [](const PyEstimate& p) {
                               py::list out;
                               for (const ContactCandidate& c : p.e.alternatives) {
                                 py::dict d;
                                 d["link"] = c.link;
                                 d["point"] = Eigen::Vector3d(c.point);
                                 d["residual"] = c.residual;
                                 out.append(d);
                               }
                               return out;
                             })
      .def_property_readonly(
          "link_set",
          [](const PyEstimate& p) {
            std::array<int, kMaxDof> set{};
            const int size = linkSet(p.e, p.dof, set);
            py::list out;
            for (int i = 0; i < size; ++i) out.append(set[static_cast<size_t>(i)]);
            return out;
          },
          "The smallest set of links holding 0.9 of link_probabilities, most probable first.")
      .def_property_readonly(
          "point_link", [](const PyEstimate& p) { return Eigen::Vector3d(p.e.point_link); },
          "The point in its link's frame, m (NaN where the method gives none: the track "
          "method gives it).")
      .def_property_readonly("link_probabilities",
                             [](const PyEstimate& p) {
                               py::array_t<double> a(p.dof);
                               for (int k = 0; k < p.dof; ++k)
                                 a.mutable_data()[k] = p.e.link_probability[static_cast<size_t>(k)];
                               return a;
                             })
      .def_property_readonly(
          "t", [](const PyEstimate& p) { return p.e.t; },
          "Time the estimate holds at (an event's torque peak), s; NaN "
          "when unknown.")
      .def_property_readonly(
          "rise_s", [](const PyEstimate& p) { return p.e.rise_s; },
          "The 10-90 % rise of the event's torque, the observer's lag removed, s; NaN when "
          "not measured.")
      .def_property_readonly(
          "point_sd", [](const PyEstimate& p) { return p.e.point_sd_m; },
          "Spread (RMS) of the point's posterior over every link around the point, m (the "
          "chosen link's points that fit and the other links' best, by link probability); NaN "
          "when not computed.")
      .def_property_readonly(
          "contacts",
          [](const PyEstimate& p) {
            py::list out;
            for (int k = 0; k < p.e.n_contacts && k < kMaxContacts; ++k) {
              const ContactPart& c = p.e.contacts[static_cast<size_t>(k)];
              py::dict d;
              d["id"] = c.id;
              d["link"] = c.link;
              d["point"] = Eigen::Vector3d(c.point);
              d["point_link"] = Eigen::Vector3d(c.point_link);
              d["force"] = Eigen::Vector3d(c.force);
              d["t_start"] = c.t_start;
              d["t_peak"] = c.t_peak;
              d["point_sd"] = c.point_sd_m;
              out.append(d);
            }
            return out;
          },
          "Several contacts (the track method): one dict per contact (id, link, point, "
          "point_link, force, t_start, t_peak, point_sd; NaN where the torques cannot place "
          "it), empty for one contact.")
      .def_property_readonly(
          "separable", [](const PyEstimate& p) { return p.e.separable; },
          "False when several contacts were found on one link (their points not told apart).")
      .def_property_readonly("us", [](const PyEstimate& p) { return p.e.us; })
      .def("__repr__", [](const PyEstimate& p) {
        if (!p.e.valid) return std::string("<proprio.ContactEstimate (none)>");
        return "<proprio.ContactEstimate link " + std::to_string(p.e.link) + ", |F| " +
               std::to_string(p.e.force.norm()) + " N>";
      });
}

void bindLocalizerOptions(py::module_& m) {
  py::class_<PaperLocalizerOptions>(m, "PaperLocalizerOptions",
                                    "The paper's method (localization.h).")
      .def(kwargsInit<PaperLocalizerOptions>("PaperLocalizerOptions"))
      .def_readwrite("direct_evaluations", &PaperLocalizerOptions::direct_evaluations)
      .def_readwrite("local_box", &PaperLocalizerOptions::local_box);
  py::class_<SurfaceLocalizerOptions>(m, "SurfaceLocalizerOptions",
                                      "The surface method's search and fit (localization.h).")
      .def(kwargsInit<SurfaceLocalizerOptions>("SurfaceLocalizerOptions"))
      .def_readwrite("grid_spacing_m", &SurfaceLocalizerOptions::grid_spacing_m)
      .def_readwrite("refine_step_m", &SurfaceLocalizerOptions::refine_step_m)
      .def_readwrite("friction", &SurfaceLocalizerOptions::friction)
      .def_readwrite("tangential_penalty", &SurfaceLocalizerOptions::tangential_penalty)
      .def_readwrite("warm_radius_m", &SurfaceLocalizerOptions::warm_radius_m)
      .def_readwrite("posterior_temperature", &SurfaceLocalizerOptions::posterior_temperature)
      .def_readwrite("force_scale_n", &SurfaceLocalizerOptions::force_scale_n);
  py::class_<LinkChoiceOptions>(m, "LinkChoiceOptions", "Choosing between links (localization.h).")
      .def(kwargsInit<LinkChoiceOptions>("LinkChoiceOptions"))
      .def_readwrite("distal_floor_nm", &LinkChoiceOptions::distal_floor_nm)
      .def_readwrite("tolerance", &LinkChoiceOptions::tolerance)
      .def_readwrite("temperature", &LinkChoiceOptions::temperature)
      .def_readwrite("link_set_mass", &LinkChoiceOptions::link_set_mass);
  py::class_<TorqueNoiseOptions>(m, "TorqueNoiseOptions",
                                 "The noise of the tau_ext estimate (localization.h).")
      .def(kwargsInit<TorqueNoiseOptions>("TorqueNoiseOptions"))
      .def_readwrite("min_joint_nm", &TorqueNoiseOptions::min_joint_nm)
      .def_readwrite("relative", &TorqueNoiseOptions::relative)
      .def_property(
          "joint_nm",
          [](const TorqueNoiseOptions& o) -> py::object {
            if (o.joint_nm.size() == 0) return py::none();
            return toArray(o.joint_nm);
          },
          [](TorqueNoiseOptions& o, py::handle v) {
            o.joint_nm = v.is_none() ? JointVector() : jointVector(v, -1, "joint_nm");
          },
          "The tau_ext estimate's noise per joint, N*m; None: distal_floor_nm / 2.");
  py::class_<LocalizerOptions>(m, "LocalizerOptions",
                               "The localizers' options (localization.h); the library's "
                               "defaults.")
      .def(kwargsInit<LocalizerOptions>("LocalizerOptions"))
      .def_readwrite("min_torque_nm", &LocalizerOptions::min_torque_nm)
      .def_readwrite("ambiguity_ratio", &LocalizerOptions::ambiguity_ratio)
      .def_readwrite("paper", &LocalizerOptions::paper)
      .def_readwrite("surface", &LocalizerOptions::surface)
      .def_readwrite("link_choice", &LocalizerOptions::link_choice)
      .def_readwrite("noise", &LocalizerOptions::noise);
}

LocalizerOptions localizerOptions(const py::object& options, const py::kwargs& kw,
                                  const char* what) {
  return withOptions<LocalizerOptions>(options, kw, what);
}

// One estimate from (q, τ_ext) arrays, the GIL released while the localizer works.
template <class Localizer>
PyEstimate estimateWith(Localizer& loc, int dof, py::handle q, py::handle tau) {
  const JointVector qv = jointVector(q, dof, "q");
  const JointVector tv = jointVector(tau, dof, "tau_ext");
  py::gil_scoped_release release;
  return {loc.estimate(qv, tv), dof};
}

// The surface localizer and its model's joint count.
class PySurface {
 public:
  PySurface(const RobotModel& model, const LocalizerOptions& o) : model_(model), loc_(model_, o) {}
  PyEstimate estimate(py::handle q, py::handle tau) {
    return estimateWith(loc_, model_.dof(), q, tau);
  }
  PyEstimate estimateEvent(py::handle qs, py::handle taus, size_t peak) {
    const Array qa = matrix(qs, -1, model_.dof(), "qs");
    const Array ta = matrix(taus, qa.shape(0), model_.dof(), "taus");
    if (qa.shape(0) == 0 || peak >= static_cast<size_t>(qa.shape(0)))
      throw py::value_error("peak: " + std::to_string(peak) + " is not a row of qs (" +
                            std::to_string(qa.shape(0)) + " rows)");
    std::vector<JointVector> qv(static_cast<size_t>(qa.shape(0))), tv(qv.size());
    for (size_t i = 0; i < qv.size(); ++i) {
      copyRow(qa.data(), static_cast<py::ssize_t>(i), model_.dof(), qv[i]);
      copyRow(ta.data(), static_cast<py::ssize_t>(i), model_.dof(), tv[i]);
    }
    py::gil_scoped_release release;
    return {loc_.estimateEvent(qv, tv, peak), model_.dof()};
  }
  std::pair<Eigen::VectorXd, Eigen::VectorXd> linkFits(py::handle q, py::handle tau,
                                                       double friction) {
    if (!(friction >= 0.0) || !std::isfinite(friction))
      throw py::value_error("friction: a finite coefficient >= 0 (0: normal pushes), got " +
                            std::to_string(friction));
    Eigen::VectorXd r(model_.dof()), s(model_.dof());
    loc_.linkFits(jointVector(q, model_.dof(), "q"), jointVector(tau, model_.dof(), "tau_ext"),
                  r.data(), s.data(), friction);
    return {r, s};
  }
  void setJointNoise(py::handle v) {
    if (!loc_.setJointNoise(jointVector(v, model_.dof(), "sigma_nm")))
      throw Error(
          "set_joint_noise: sigma_nm must be finite and >= 0 for every joint (> 0 with "
          "min_joint_noise_nm 0)");
  }
  size_t candidateCount() const { return loc_.candidateCount(); }

 private:
  RobotModel model_;
  SurfaceLocalizer loc_;
};

class PyPaper {
 public:
  PyPaper(const RobotModel& model, const LocalizerOptions& o) : model_(model), loc_(model_, o) {}
  PyEstimate estimate(py::handle q, py::handle tau) {
    return estimateWith(loc_, model_.dof(), q, tau);
  }

 private:
  RobotModel model_;
  PaperLocalizer loc_;
};

// EventLocalizer beside a CollisionMonitor: fed the same sample and the monitor's output.
class PyEventLocalizer {
 public:
  PyEventLocalizer(const RobotModel& model, py::handle thresholds, const EventLocalizerOptions& o)
      : model_(model), loc_(model_, jointVector(thresholds, model.dof(), "thresholds"), o) {}
  bool update(double t, py::handle q, py::handle dq, py::handle tau, const OwnedOutput& out,
              py::handle ext) {
    return loc_.update(sampleOf(model_.dof(), t, q, dq, tau, ext), out.out);
  }
  PyEstimate estimate() const { return {loc_.estimate(), model_.dof()}; }
  double peakTime() const { return loc_.peakTime(); }
  py::object jointNoise() const {
    const JointVector v = loc_.jointNoise();
    if (v.size() == 0) return py::none();
    return toArray(v);
  }
  void reset() { loc_.reset(); }

 private:
  RobotModel model_;
  EventLocalizer loc_;
};

struct PyLocalization {
  std::vector<PyEstimate> estimates;
  std::vector<Event> events;
  py::dict figures;
  py::list events_json;
  py::object joint_noise;
};

py::dict figuresOf(const LocalizationRun& run) {
  py::dict d;
  d["events"] = run.events;
  d["estimated"] = run.estimated;
  d["evaluated"] = run.evaluated;
  d["link_right"] = run.link_right;
  d["link_accuracy"] = run.link_accuracy;
  d["ambiguous"] = run.ambiguous;
  d["rmse_point_cm"] = run.rmse_point_cm;
  d["rmse_l_cm"] = run.rmse_l_cm;
  d["force_rmse_n"] = run.force_rmse_n;
  d["force_angle_deg_median"] = run.force_angle_deg_median;
  d["link_log_loss"] = run.link_log_loss;
  d["link_confidence"] = run.link_confidence;
  d["point_within_2sd"] = run.within_2sd_fraction;
  d["confusion"] = run.confusion;
  d["us_median"] = run.us_median;
  d["us_p95"] = run.us_p95;
  d["hardness_by_rise_accuracy"] = run.rise_hardness_accuracy;
  d["hardness_by_rise_balanced"] = run.rise_hardness_balanced;
  d["rise_confusion"] = run.rise_confusion;
  return d;
}

// `proprio localize` on one recording with its default flags: the surface and paper methods
// through the streaming pipeline with the recording's quiet noise (analyzeRecording); the event
// and track methods over each recorded event (localizeEvents), with the same noise.
PyLocalization localize(const PyRecording& rec, const RobotModel* model_arg,
                        const std::string& method_name, const py::object& localizer,
                        double average_s, double baseline_s, double baseline_gap_s,
                        const py::object& options, const py::kwargs& kw) {
  const RobotModel model = modelFor(rec, model_arg);
  const LocalizationMethod method = parseMethod(method_name);
  OfflineOptions o;
  o.monitor = withOptions<MonitorOptions>(options, kw, "localize");
  o.keep_tau_ext = true;
  warnIfModelMisfits(rec, model, o.monitor);
  LocalizerOptions lo =
      localizer.is_none() ? LocalizerOptions{} : localizer.cast<LocalizerOptions>();
  EventTorqueOptions torque;
  torque.average_s = average_s;
  torque.baseline = {baseline_s, baseline_gap_s};
  torque.rise.observer_gain = observerLagGain(o.monitor);
  const bool stream =
      method == LocalizationMethod::kSurface || method == LocalizationMethod::kPaper;
  LocalizationRun run;
  std::vector<Event> events;
  std::vector<ContactEstimate> estimates;
  std::vector<EventClasses> classes;
  JointVector noise;
  {
    py::gil_scoped_release release;
    if (stream) {
      PipelineOptions po;
      po.monitor = o.monitor;
      po.localizer.method = method;
      po.localizer.localizer = lo;
      po.localizer.average_s = torque.average_s;
      po.localizer.baseline = torque.baseline;
      AnalysisOptions ao;
      ao.reset_gap_s = o.reset_gap_s;
      ao.keep_tau_ext = true;
      RecordingAnalysis r = analyzeRecording(model, rec.rec, po, ao);
      run = scoreEstimates(model, rec.rec, static_cast<long>(r.events.size()), r.estimates,
                           r.tau_ext, torque.rise);
      events = std::move(r.events);
      estimates = std::move(r.estimates);
      classes = std::move(r.classes);
      noise = r.joint_noise_nm;
    } else {
      const OfflineResult det = runOffline(model, rec.rec, o);
      const JointVector quiet = quietTorqueRms(rec.rec, det, 0.3, 200, torque.baseline);
      if (lo.noise.joint_nm.size() == 0 && quiet.size() == model.dof()) lo.noise.joint_nm = quiet;
      noise = lo.noise.joint_nm;
      const JointVector th = withModelDefaults(model, o.monitor.detector).thresholds;
      run = localizeEvents(model, rec.rec, det, th, method, lo, torque);
      events = det.events;
      estimates = run.estimates;
      for (size_t i = 0; i < events.size(); ++i)  // the rise's hardness, as proprio localize's
        classes.push_back(riseClasses(i < estimates.size() ? &estimates[i] : nullptr, torque.rise));
    }
  }
  PyLocalization out;
  out.events = events;
  const py::object loads = py::module_::import("json").attr("loads");
  const double t_last = rec.rec.samples.empty() ? 0.0 : rec.rec.samples.back().t;
  for (size_t i = 0; i < events.size(); ++i) {
    const ContactEstimate* e = i < estimates.size() ? &estimates[i] : nullptr;
    out.events_json.append(
        loads(eventToJson(events[i], model.dof(), toString(method), toString(o.monitor.estimator),
                          o.monitor.detector.continuous_after_s, t_last, e, &classes[i])));
    if (e) out.estimates.push_back({*e, model.dof()});
  }
  if (rec.rec.meta.labelled) out.figures = figuresOf(run);
  out.joint_noise = noise.size() ? py::object(toArray(noise)) : py::none();
  return out;
}

void bindEventLocalizer(py::module_& m) {
  py::class_<EventLocalizerOptions>(m, "EventLocalizerOptions")
      .def(kwargsInit<EventLocalizerOptions>("EventLocalizerOptions"))
      .def_property(
          "method", [](const EventLocalizerOptions& o) { return std::string(toString(o.method)); },
          [](EventLocalizerOptions& o, const std::string& v) { o.method = parseMethod(v); })
      .def_readwrite("localizer", &EventLocalizerOptions::localizer)
      .def_readwrite("period_s", &EventLocalizerOptions::period_s)
      .def_readwrite("measure_noise", &EventLocalizerOptions::measure_noise)
      .def_readwrite("noise_window_s", &EventLocalizerOptions::noise_window_s)
      .def_readwrite("noise_min_s", &EventLocalizerOptions::noise_min_s)
      .def_readwrite("average_s", &EventLocalizerOptions::average_s)
      .def_property(
          "baseline_s", [](const EventLocalizerOptions& o) { return o.baseline.window_s; },
          [](EventLocalizerOptions& o, double v) { o.baseline.window_s = v; })
      .def_property(
          "baseline_gap_s", [](const EventLocalizerOptions& o) { return o.baseline.gap_s; },
          [](EventLocalizerOptions& o, double v) { o.baseline.gap_s = v; })
      .def_property(
          "rise_window_s", [](const EventLocalizerOptions& o) { return o.rise.window_s; },
          [](EventLocalizerOptions& o, double v) { o.rise.window_s = v; })
      .def_property(
          "rise_observer_gain", [](const EventLocalizerOptions& o) { return o.rise.observer_gain; },
          [](EventLocalizerOptions& o, double v) { o.rise.observer_gain = v; });
  py::class_<PyEventLocalizer>(m, "EventLocalizer",
                               "Localizes a CollisionMonitor's events as they happen: update() "
                               "after each CollisionMonitor.update with the same sample.")
      .def(py::init([](const RobotModel& model, py::handle thresholds, const py::object& options,
                       const py::kwargs& kw) {
             return std::make_unique<PyEventLocalizer>(
                 model, thresholds,
                 withOptions<EventLocalizerOptions>(options, kw, "EventLocalizer"));
           }),
           py::arg("model"), py::arg("thresholds"), py::arg("options") = py::none(),
           "thresholds: the monitor's (monitor.options.thresholds).")
      .def("update", &PyEventLocalizer::update, py::arg("t"), py::arg("q"), py::arg("dq"),
           py::arg("tau"), py::arg("output"), py::arg("tau_ext_robot") = py::none(),
           "True when a new estimate was made (at an event's start, every period_s, at its end "
           "at the torque peak).")
      .def_property_readonly("estimate", &PyEventLocalizer::estimate)
      .def_property_readonly("peak_time", &PyEventLocalizer::peakTime)
      .def_property_readonly("joint_noise", &PyEventLocalizer::jointNoise)
      .def("reset", &PyEventLocalizer::reset);
}

}  // namespace

void bindLocalization(py::module_& m) {
  bindEstimate(m);
  bindLocalizerOptions(m);
  py::class_<PySurface>(m, "SurfaceLocalizer",
                        "proprio's surface method: a point on the collision surface and a force "
                        "into it, from one tau_ext vector.")
      .def(py::init([](const RobotModel& model, const py::object& options, const py::kwargs& kw) {
             return std::make_unique<PySurface>(model,
                                                localizerOptions(options, kw, "SurfaceLocalizer"));
           }),
           py::arg("model"), py::arg("options") = py::none())
      .def("estimate", &PySurface::estimate, py::arg("q"), py::arg("tau_ext"))
      .def("estimate_event", &PySurface::estimateEvent, py::arg("qs"), py::arg("taus"),
           py::arg("peak"), "One estimate from several samples of an event (K x n each).")
      .def("link_fits", &PySurface::linkFits, py::arg("q"), py::arg("tau_ext"),
           py::arg("friction") = 0.0, "(residual, s) per link: the best push on each link alone.")
      .def("set_joint_noise", &PySurface::setJointNoise, py::arg("sigma_nm"),
           "Replaces options.joint_noise_nm; raises proprio.Error on a NaN or negative value.")
      .def_property_readonly("candidate_count", &PySurface::candidateCount);
  py::class_<PyPaper>(m, "PaperLocalizer",
                      "The paper's method: a point on the skeleton, DIRECT-L then BOBYQA.")
      .def(py::init([](const RobotModel& model, const py::object& options, const py::kwargs& kw) {
             return std::make_unique<PyPaper>(model,
                                              localizerOptions(options, kw, "PaperLocalizer"));
           }),
           py::arg("model"), py::arg("options") = py::none())
      .def("estimate", &PyPaper::estimate, py::arg("q"), py::arg("tau_ext"));
  bindEventLocalizer(m);
  py::class_<PyLocalization>(m, "LocalizationResult")
      .def_readonly("estimates", &PyLocalization::estimates, "Per event with an estimate.")
      .def_readonly("events", &PyLocalization::events)
      .def_readonly("figures", &PyLocalization::figures,
                    "Against the ground truth (empty when unlabelled).")
      .def_readonly("joint_noise", &PyLocalization::joint_noise,
                    "The noise per joint the link choice used, N*m.")
      .def(
          "events_json", [](const PyLocalization& r) { return r.events_json; },
          "The events as `proprio localize` writes them (dicts).");
  m.def("localize", &localize, py::arg("recording"), py::arg("model") = nullptr,
        py::arg("method") = "surface", py::arg("localizer") = py::none(),
        py::arg("average_s") = EventLocalizerOptions{}.average_s,
        py::arg("baseline_s") = TorqueBaseline{}.window_s,
        py::arg("baseline_gap_s") = TorqueBaseline{}.gap_s, py::arg("options") = py::none(),
        "Detects the recording's collisions and localizes each at its torque peak, as `proprio "
        "localize` with its defaults (monitor options as keywords): the surface and paper "
        "methods through the streaming pipeline, with the recording's quiet noise.");
}

}  // namespace proprio::python
