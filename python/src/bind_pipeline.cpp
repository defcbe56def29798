// CollisionPipeline: the whole streaming chain per sample, as the ROS node and the closed loop
// run it.
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "bindings.h"
#include "convert.h"
#include "proprio/core/error.h"
#include "proprio/pipeline/pipeline.h"
#include "py_detection.h"
#include "py_localization.h"

namespace proprio::python {
namespace {

PipelineLocalization parseLocalization(const std::string& s) {
  if (s == "on") return PipelineLocalization::kOn;
  if (s == "off") return PipelineLocalization::kOff;
  if (s == "for_hardness") return PipelineLocalization::kForHardness;
  throw Error("localization: 'on', 'off' or 'for_hardness', got '" + s + "'");
}

py::object orNone(const char* s) { return s ? py::object(py::str(s)) : py::object(py::none()); }

class PyPipeline {
 public:
  PyPipeline(const RobotModel& model, const PipelineOptions& o) : model_(model), p_(model_, o) {}

  py::dict update(double t, py::handle q, py::handle dq, py::handle tau, py::handle nominal_q,
                  py::handle ext) {
    const Sample s = sampleOf(model_.dof(), t, q, dq, tau, ext);
    const bool nominal = !nominal_q.is_none();
    const JointVector nq = nominal ? jointVector(nominal_q, model_.dof(), "nominal_q")
                                   : JointVector::Zero(model_.dof());
    const PipelineOutput& o = p_.update(s, nominal ? &nq : nullptr);
    py::dict d;
    d["monitor"] = OwnedOutput(*o.monitor);
    d["estimated"] = o.estimated;
    d["estimate"] = o.estimate ? py::cast(PyEstimate{*o.estimate, model_.dof()}) : py::none();
    d["classified"] = o.classified;
    d["classes_event"] = o.classes_event;
    py::dict c;
    c["hardness"] = orNone(o.classes->hardness);
    c["hardness_from"] = orNone(o.classes->hardness_from);
    c["motion"] = orNone(o.classes->motion);
    c["intent"] = orNone(o.classes->intent);
    d["classes"] = c;
    d["reaction"] = o.reaction ? py::cast(*o.reaction) : py::none();
    d["reacting"] = o.reacting;
    d["event_changed"] = o.event_changed;
    return d;
  }
  void reset() { p_.reset(); }
  const std::string& method() const { return p_.method(); }
  const std::vector<std::string>& notes() const { return p_.notes(); }
  const MonitorOptions& monitorOptions() const { return p_.monitor().options(); }

 private:
  RobotModel model_;
  CollisionPipeline p_;
};

}  // namespace

void bindPipeline(py::module_& m) {
  py::class_<PyPipeline>(
      m, "CollisionPipeline",
      "The whole streaming chain, one sample at a time: the monitor, each event's contact "
      "point and force, its learned classes (or its hardness from the rise), the reaction.")
      .def(py::init([](const RobotModel& model, const py::object& monitor,
                       const std::string& localization, const py::object& localizer,
                       const std::string& learned_models, const py::object& reaction,
                       bool learned_must_match) {
             PipelineOptions o;
             if (!monitor.is_none()) o.monitor = monitor.cast<MonitorOptions>();
             o.localization = parseLocalization(localization);
             if (!localizer.is_none()) o.localizer = localizer.cast<EventLocalizerOptions>();
             o.learned_models = learned_models == "default" ? LearnedModels::defaultDirectory(model)
                                                            : learned_models;
             o.learned_must_match = learned_must_match;
             o.react = !reaction.is_none();
             if (o.react) o.reaction = reaction.cast<ReactionOptions>();
             return std::make_unique<PyPipeline>(model, o);
           }),
           py::arg("model"), py::arg("monitor") = py::none(), py::arg("localization") = "on",
           py::arg("localizer") = py::none(), py::arg("learned_models") = "",
           py::arg("reaction") = py::none(), py::arg("learned_must_match") = true,
           "CollisionPipeline(model, monitor=MonitorOptions, localization='on'|'off'|"
           "'for_hardness', localizer=EventLocalizerOptions, learned_models=''|'default'|DIR, "
           "reaction=ReactionOptions (None: no reaction), learned_must_match=True); raises "
           "proprio.Error on bad options.")
      .def("update", &PyPipeline::update, py::arg("t"), py::arg("q"), py::arg("dq"), py::arg("tau"),
           py::arg("nominal_q") = py::none(), py::arg("tau_ext_robot") = py::none(),
           "One sample: a dict with monitor (MonitorOutput), estimated, estimate "
           "(ContactEstimate or None), classified, classes_event, classes (hardness, "
           "hardness_from, motion, intent), reaction (ReactionCommand or None), reacting, "
           "event_changed.")
      .def("reset", &PyPipeline::reset)
      .def_property_readonly("method", &PyPipeline::method)
      .def_property_readonly("notes", &PyPipeline::notes)
      .def_property_readonly("monitor_options", &PyPipeline::monitorOptions);
}

}  // namespace proprio::python
