// Reaction: the strategies of proprio/core/reaction.h, one call per sample after a monitor's
// update.
#include <pybind11/stl.h>

#include <string>
#include <vector>

#include "bindings.h"
#include "convert.h"
#include "proprio/core/reaction.h"
#include "py_detection.h"

namespace proprio::python {

namespace {

// A Reaction with the sample built from arrays (checked) and its command copied out.
class PyReaction {
 public:
  PyReaction(const RobotModel& model, const ReactionOptions& o)
      : model_(model), reaction_(model_, o) {}
  ReactionCommand update(double t, py::handle q, py::handle dq, py::handle tau,
                         const OwnedOutput& out, py::handle nominal_q, py::handle ext) {
    const Sample s = sampleOf(model_.dof(), t, q, dq, tau, ext);
    if (nominal_q.is_none()) return reaction_.update(s, out.out);
    const JointVector nominal = jointVector(nominal_q, model_.dof(), "nominal_q");
    return reaction_.update(s, out.out, &nominal);
  }
  void classify(int event_id, const py::object& hardness, const py::object& motion,
                const py::object& intent) {
    const std::string h = str(hardness, "hardness"), m = str(motion, "motion"),
                      i = str(intent, "intent");
    reaction_.classify(event_id, {cstr(hardness, h), cstr(motion, m), cstr(intent, i)});
  }
  std::string choose(const py::object& hardness, const py::object& motion,
                     const py::object& intent) const {
    const std::string h = str(hardness, "hardness"), m = str(motion, "motion"),
                      i = str(intent, "intent");
    return toString(reaction_.choose({cstr(hardness, h), cstr(motion, m), cstr(intent, i)}));
  }
  std::string strategy() const { return toString(reaction_.strategy()); }
  void reset() { reaction_.reset(); }
  const ReactionOptions& options() const { return reaction_.options(); }

 private:
  // A class as the learned models name it (None: unknown); another word would match no rule
  // and fall silently to the default strategy.
  static std::string str(const py::object& o, const char* what) {
    if (o.is_none()) return "";
    const std::string v = o.cast<std::string>();
    const auto [a, b] = classValues(what);
    if (v != a && v != b)
      throw py::value_error(std::string(what) + ": '" + a + "', '" + b + "' or None, got '" + v +
                            "'");
    return v;
  }
  static const char* cstr(const py::object& o, const std::string& s) {
    return o.is_none() ? nullptr : s.c_str();
  }
  RobotModel model_;
  Reaction reaction_;
};

void bindOptions(py::module_& m) {
  py::class_<ReactionOptions>(m, "ReactionOptions")
      .def(kwargsInit<ReactionOptions>("ReactionOptions"))
      .def_property(
          "strategy", [](const ReactionOptions& o) { return std::string(toString(o.strategy)); },
          [](ReactionOptions& o, const std::string& v) { o.strategy = parseReactionStrategy(v); },
          "'none', 'stop' (default), 'reflex', 'compliance' or 'admittance'.")
      .def_property(
          "policy",
          [](const ReactionOptions& o) {
            std::vector<std::string> rules;
            for (const ReactionRule& r : o.policy) {
              std::string match;
              for (const auto& [key, value] :
                   {std::pair<const char*, const std::string&>{"hardness", r.hardness},
                    {"motion", r.motion},
                    {"intent", r.intent}})
                if (!value.empty()) {
                  if (!match.empty()) match += ',';
                  match.append(key).append("=").append(value);
                }
              rules.push_back((match.empty() ? "*" : match) + ":" + toString(r.strategy));
            }
            return rules;
          },
          [](ReactionOptions& o, const std::vector<std::string>& rules) {
            o.policy.clear();
            for (const std::string& r : rules) o.policy.push_back(parseReactionRule(r));
          },
          "Rules 'MATCH:STRATEGY' on the learned classes, e.g. ['intent=intended:none'].")
      .def_readwrite("reflex_rad", &ReactionOptions::reflex_rad)
      .def_readwrite("reflex_s", &ReactionOptions::reflex_s)
      .def_readwrite("limit_margin", &ReactionOptions::limit_margin)
      .def_readwrite("compliance_damping", &ReactionOptions::compliance_damping)
      .def_readwrite("compliance_s", &ReactionOptions::compliance_s)
      .def_readwrite("admittance_damping", &ReactionOptions::admittance_damping)
      .def_readwrite("admittance_max_speed", &ReactionOptions::admittance_max_speed)
      .def_readwrite("hold_s", &ReactionOptions::hold_s)
      .def_readwrite("recover_speed", &ReactionOptions::recover_speed)
      .def_readwrite("recover_tolerance", &ReactionOptions::recover_tolerance)
      .def_readwrite("recover_s", &ReactionOptions::recover_s);
}

void bindCommand(py::module_& m) {
  py::class_<ReactionCommand>(m, "ReactionCommand",
                              "What to send: blend * this + (1 - blend) * the normal command.")
      .def_property_readonly("mode",
                             [](const ReactionCommand& c) { return std::string(toString(c.mode)); })
      .def_property_readonly(
          "state", [](const ReactionCommand& c) { return std::string(toString(c.state)); })
      .def_property_readonly("q_ref", [](const ReactionCommand& c) { return toArray(c.q_ref); })
      .def_property_readonly("dq_ref", [](const ReactionCommand& c) { return toArray(c.dq_ref); })
      .def_property_readonly("tau", [](const ReactionCommand& c) { return toArray(c.tau); })
      .def_property_readonly("damping", [](const ReactionCommand& c) { return toArray(c.damping); })
      .def_readonly("blend", &ReactionCommand::blend)
      .def_readonly("t_start", &ReactionCommand::t_start)
      .def("__repr__", [](const ReactionCommand& c) {
        return std::string("<proprio.ReactionCommand ") + toString(c.state) + ", " +
               toString(c.mode) + ">";
      });
}

}  // namespace

void bindReaction(py::module_& m) {
  bindOptions(m);
  bindCommand(m);
  py::class_<PyReaction>(m, "Reaction",
                         "The robot's reaction to the monitor's collisions: update() after each "
                         "CollisionMonitor.update with the same sample and its output.")
      .def(py::init([](const RobotModel& model, const py::object& options, const py::kwargs& kw) {
             return std::make_unique<PyReaction>(
                 model, withOptions<ReactionOptions>(options, kw, "Reaction"));
           }),
           py::arg("model"), py::arg("options") = py::none(),
           "Reaction(model, options=None, **option_overrides); raises proprio.Error on bad "
           "options.")
      .def("update", &PyReaction::update, py::arg("t"), py::arg("q"), py::arg("dq"), py::arg("tau"),
           py::arg("output"), py::arg("nominal_q") = py::none(),
           py::arg("tau_ext_robot") = py::none(),
           "The command for this sample (a ReactionCommand); nominal_q: the controller's own "
           "position reference, for the recovery.")
      .def("classify", &PyReaction::classify, py::arg("event_id"), py::arg("hardness") = py::none(),
           py::arg("motion") = py::none(), py::arg("intent") = py::none(),
           "The learned classes of an event (run_learned / LearnedModels): the policy applies.")
      .def("choose", &PyReaction::choose, py::arg("hardness") = py::none(),
           py::arg("motion") = py::none(), py::arg("intent") = py::none(),
           "The policy's strategy for these classes.")
      .def_property_readonly("strategy", &PyReaction::strategy)
      .def_property_readonly("options", &PyReaction::options)
      .def("reset", &PyReaction::reset);
}

}  // namespace proprio::python
