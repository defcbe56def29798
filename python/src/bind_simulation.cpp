// The simulator, the model-error calibration and the learned models.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "proprio/core/calibration.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/learned/learned.h"
#include "proprio/sim/simulator.h"
#include "proprio/train/calibration_fit.h"
#include "py_recording.h"

namespace proprio::python {

namespace {

#define PROPRIO_SIM_FIELD(name) def_readwrite(#name, &SimulationOptions::name)

void bindSimulationOptions(py::module_& m) {
  py::class_<SimulationOptions>(m, "SimulationOptions",
                                "The simulator's options (simulator.h, docs/design/simulator.md).")
      .def(kwargsInit<SimulationOptions>("SimulationOptions"))
      .PROPRIO_SIM_FIELD(scenario)
      .PROPRIO_SIM_FIELD(duration_s)
      .PROPRIO_SIM_FIELD(seed)
      .PROPRIO_SIM_FIELD(physics_rate_hz)
      .PROPRIO_SIM_FIELD(output_rate_hz)
      .PROPRIO_SIM_FIELD(stiffness)
      .PROPRIO_SIM_FIELD(damping_ratio)
      .PROPRIO_SIM_FIELD(speed_scale)
      .PROPRIO_SIM_FIELD(torque_noise)
      .PROPRIO_SIM_FIELD(torque_offset)
      .PROPRIO_SIM_FIELD(ripple_amplitude)
      .PROPRIO_SIM_FIELD(ripple_periods)
      .PROPRIO_SIM_FIELD(encoder_bits)
      .PROPRIO_SIM_FIELD(velocity_noise)
      .PROPRIO_SIM_FIELD(with_velocity)
      .PROPRIO_SIM_FIELD(robot_estimate_cutoff_hz)
      .PROPRIO_SIM_FIELD(robot_estimate_noise)
      .PROPRIO_SIM_FIELD(mass_error)
      .PROPRIO_SIM_FIELD(com_error_m)
      .PROPRIO_SIM_FIELD(payload_kg)
      .PROPRIO_SIM_FIELD(robot_seed)
      .PROPRIO_SIM_FIELD(contact_gap_s)
      .PROPRIO_SIM_FIELD(contact_timeconst_scale)
      .PROPRIO_SIM_FIELD(approach_speed_scale)
      .PROPRIO_SIM_FIELD(force_scale)
      .PROPRIO_SIM_FIELD(first_traj_id);
}
#undef PROPRIO_SIM_FIELD

RecordingPtr simulateRecording(const RobotModel& model, const py::object& options, bool randomized,
                               const py::kwargs& kw) {
  SimulationOptions so = withOptions<SimulationOptions>(options, kw, "simulate");
  auto r = std::make_shared<PyRecording>();
  py::gil_scoped_release release;
  Randomization drawn;
  if (randomized) so = randomize(so, so.seed, &drawn);  // as `simulate --randomize`
  r->rec = simulate(model, model.name(), so);
  r->rec.meta.randomization = drawn;
  return r;
}

void bindCalibration(py::module_& m) {
  py::class_<Calibration>(m, "Calibration",
                          "Model-error corrections fitted for one robot and estimator "
                          "(calibration.h); give it to MonitorOptions.calibration.")
      .def_static("load", &Calibration::load, py::arg("path"), py::arg("model"))
      .def_static("from_json", &Calibration::fromJson, py::arg("text"), py::arg("where"),
                  py::arg("model"))
      .def("save", &Calibration::save, py::arg("path"))
      .def("to_json", &Calibration::toJson)
      .def_readonly("robot", &Calibration::robot)
      .def_readonly("joints", &Calibration::joints)
      .def_readonly("estimator", &Calibration::estimator)
      .def_readonly("inertial", &Calibration::inertial)
      .def_readonly("parameters", &Calibration::parameters,
                    "Per link dm, dh (3), dI (6), then one offset per joint.")
      .def_readonly("samples", &Calibration::samples)
      .def_readonly("holdout_samples", &Calibration::holdout_samples)
      .def_readonly("rms_before", &Calibration::rms_before)
      .def_readonly("rms_after", &Calibration::rms_after)
      .def_readonly("holdout_rms_before", &Calibration::holdout_rms_before)
      .def_readonly("holdout_rms_after", &Calibration::holdout_rms_after)
      .def_readonly("data", &Calibration::data)
      .def_property_readonly("empty", &Calibration::empty);
  m.def(
      "fit_calibration",
      [](const RobotModel& model, const std::vector<std::string>& recordings,
         const std::string& estimator, double holdout_share, std::uint64_t seed) {
        OfflineOptions offline;
        offline.monitor.estimator = parseEstimatorKind(estimator);
        CalibrationOptions co;
        co.holdout_share = holdout_share;
        co.seed = seed;
        py::gil_scoped_release release;
        return fitCalibration(model, recordings, offline, co);
      },
      py::arg("model"), py::arg("recordings"), py::arg("estimator") = "momentum",
      py::arg("holdout_share") = CalibrationOptions{}.holdout_share,
      py::arg("seed") = CalibrationOptions{}.seed,
      "Fits a calibration on the contact-free samples of recordings (directories), as "
      "`proprio calibrate`.");
}

}  // namespace

void bindSimulation(py::module_& m) {
  bindSimulationOptions(m);
  m.def("scenario_names", &scenarioNames);
  m.def("simulate", &simulateRecording, py::arg("model"), py::arg("options") = py::none(),
        py::arg("randomize") = false,
        "Simulates the robot (MuJoCo) with labelled collisions: a Recording. Options as a "
        "SimulationOptions or keywords (scenario, duration_s, seed, output_rate_hz, ...); "
        "randomize: draw robot, sensors, controller and contacts from the seed as `simulate "
        "--randomize`. The GIL is released while it runs.");
  bindCalibration(m);
}

// Learned models over a whole recording: per-sample detector decisions and each event's classes.
namespace {

struct LearnedRun {
  py::array_t<bool> contact;
  py::list classes;
};

LearnedRun runLearned(const RobotModel& model, const std::string& dir, const PyRecording& rec,
                      const LearnedOptions& lo) {
  const std::string set = dir.empty() ? LearnedModels::defaultDirectory(model) : dir;
  if (set.empty()) throw Error("robot '" + model.name() + "' has no shipped learned models");
  if (rec.rec.meta.joints != model.dof()) throw py::value_error("recording and model differ");
  struct Decided {
    int event, link;
    const char *hardness, *motion, *intent;
  };
  std::vector<Decided> decided;
  const auto n = static_cast<py::ssize_t>(rec.rec.samples.size());
  LearnedRun out{py::array_t<bool>(n), py::list()};
  bool* contact = out.contact.mutable_data();
  {
    py::gil_scoped_release release;
    LearnedModels models(model, set, lo);
    MonitorOptions mo;
    mo.estimator = parseEstimatorKind(models.estimator());
    mo.calibration = models.calibration();
    CollisionMonitor monitor(model, mo);
    for (py::ssize_t i = 0; i < n; ++i) {
      const Sample& s = rec.rec.samples[static_cast<size_t>(i)];
      const MonitorOutput& mon = monitor.update(s);
      const LearnedOutput& l = models.update(s, mon);
      contact[i] = l.contact;
      if (l.classified)
        decided.push_back({l.classified_event, l.link, l.hardness, l.motion, l.intent});
    }
  }
  auto str = [](const char* c) -> py::object {
    if (!c) return py::none();
    return py::str(c);
  };
  for (const Decided& d : decided) {
    py::dict c;
    c["event"] = d.event;
    c["link"] = d.link;
    c["hardness"] = str(d.hardness);
    c["motion"] = str(d.motion);
    c["intent"] = str(d.intent);
    out.classes.append(c);
  }
  return out;
}

}  // namespace

void bindLearned(py::module_& m) {
  py::class_<LearnedOptions>(m, "LearnedOptions")
      .def(kwargsInit<LearnedOptions>("LearnedOptions"))
      .def_readwrite("detector", &LearnedOptions::detector)
      .def_readwrite("class_horizon_s", &LearnedOptions::class_horizon_s)
      .def_readwrite("min_duration_s", &LearnedOptions::min_duration_s)
      .def_readwrite("release_hold_s", &LearnedOptions::release_hold_s);
  py::class_<LearnedRun>(m, "LearnedRun")
      .def_readonly("contact", &LearnedRun::contact, "(N,) the learned detector's decision.")
      .def_readonly("classes", &LearnedRun::classes,
                    "Per classified event of the monitor: event id, link, hardness, motion, "
                    "intent.");
  m.def("default_models_directory", &LearnedModels::defaultDirectory, py::arg("model"));
  m.def(
      "run_learned",
      [](const PyRecording& rec, const RobotModel* model, const std::string& dir,
         const py::object& options) {
        const RobotModel mdl = modelFor(rec, model);
        const LearnedOptions lo =
            options.is_none() ? LearnedOptions{} : options.cast<LearnedOptions>();
        return runLearned(mdl, dir, rec, lo);
      },
      py::arg("recording"), py::arg("model") = nullptr, py::arg("models_dir") = "",
      py::arg("options") = py::none(),
      "A model set (models_dir; '' the robot's shipped set) over a recording, behind a "
      "monitor with the set's estimator and calibration: per-sample decisions and each "
      "event's classes.");
}

}  // namespace proprio::python
