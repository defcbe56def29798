// RobotModel and Dynamics.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/robot_model.h"

namespace proprio::python {

namespace {

void checkLink(const RobotModel& m, int k) {
  if (k < 1 || k > m.dof())
    throw py::value_error("link " + std::to_string(k) + " is not in 1.." + std::to_string(m.dof()));
}

// Dynamics at a state given with the call: the Python face of the workspace.
class PyDynamics {
 public:
  explicit PyDynamics(const RobotModel& model) : dyn_(model) {}
  int dof() const { return dyn_.dof(); }
  Eigen::MatrixXd massMatrix(py::handle q) {
    setState(q, py::none());
    return dyn_.massMatrix();
  }
  Eigen::VectorXd bias(py::handle q, py::handle dq) {
    setState(q, dq);
    return dyn_.bias();
  }
  Eigen::VectorXd gravity(py::handle q) {
    dyn_.updateKinematics(jointVector(q, dof(), "q"));
    JointVector g;
    dyn_.gravity(g);
    return g;
  }
  Eigen::MatrixXd pointJacobian(py::handle q, int link, const Eigen::Vector3d& p,
                                const std::string& frame) {
    checkLink(dyn_.model(), link);
    dyn_.updateKinematics(jointVector(q, dof(), "q"));
    PointJacobian J;
    if (frame == "link")
      dyn_.pointJacobian(link, p, J);
    else if (frame == "world")
      dyn_.pointJacobianWorld(link, p, J);
    else
      throw py::value_error("frame: 'link' or 'world', got '" + frame + "'");
    return J;
  }
  std::pair<Eigen::Vector3d, Eigen::Matrix3d> linkPose(py::handle q, int link) {
    checkLink(dyn_.model(), link);
    dyn_.updateKinematics(jointVector(q, dof(), "q"));
    return {dyn_.linkPosition(link), dyn_.linkRotation(link)};
  }
  // Rows: the base origin, joint 1..n's origins, the flange (the skeleton's vertices), m.
  Eigen::MatrixXd skeleton(py::handle q) {
    dyn_.updateKinematics(jointVector(q, dof(), "q"));
    Eigen::MatrixXd out(dof() + 2, 3);
    out.row(0) = dyn_.baseOrigin().transpose();
    for (int k = 1; k <= dof(); ++k) out.row(k) = dyn_.jointOrigin(k).transpose();
    out.row(dof() + 1) = dyn_.flange().transpose();
    return out;
  }

 private:
  void setState(py::handle q, py::handle dq) {
    const JointVector qv = jointVector(q, dof(), "q");
    const JointVector dqv =
        dq.is_none() ? JointVector(JointVector::Zero(dof())) : jointVector(dq, dof(), "dq");
    dyn_.update(qv, dqv);
  }
  Dynamics dyn_;
};

}  // namespace

void bindModel(py::module_& m) {
  py::class_<RobotModel>(m, "RobotModel",
                         "A robot model (kinematics, inertias, limits, collision geometry and "
                         "detector defaults), loaded once and shared read-only.")
      .def_static("load", &RobotModel::load, py::arg("name_or_path"),
                  py::call_guard<py::gil_scoped_release>(),
                  "Loads a built-in model by name ('iiwa14', 'panda') or an MJCF (.xml) or "
                  "URDF (.urdf) file. Raises proprio.Error naming the file and the problem.")
      .def_static("builtin_names", &RobotModel::builtinNames)
      .def_static("models_directory", &RobotModel::modelsDirectory)
      .def_property_readonly("name", &RobotModel::name)
      .def_property_readonly("path", &RobotModel::path)
      .def_property_readonly("dof", &RobotModel::dof, "Number of joints.")
      .def_property_readonly("joint_names", &RobotModel::jointNames)
      .def_property_readonly("notes", &RobotModel::notes,
                             "What proprio put in place of the model file's own geometry, one "
                             "sentence each (a URDF's meshes and boxes as capsules).")
      .def_property_readonly("position_lower",
                             [](const RobotModel& r) { return toArray(r.positionLower()); })
      .def_property_readonly("position_upper",
                             [](const RobotModel& r) { return toArray(r.positionUpper()); })
      .def_property_readonly("velocity_limit",
                             [](const RobotModel& r) { return toArray(r.velocityLimit()); })
      .def_property_readonly("torque_limit",
                             [](const RobotModel& r) { return toArray(r.torqueLimit()); })
      .def_property_readonly(
          "default_thresholds",
          [](const RobotModel& r) { return toArray(r.defaults().thresholds); },
          "The detector's fixed thresholds on |tau_ext| per joint (robot.json), N*m.")
      .def_property_readonly(
          "adaptive_thresholds_default",
          [](const RobotModel& r) { return r.defaults().adaptive_thresholds; },
          "Whether detection uses adaptive thresholds by default on this robot.")
      .def("__repr__", [](const RobotModel& r) {
        return "<proprio.RobotModel '" + r.name() + "', " + std::to_string(r.dof()) + " joints>";
      });

  py::class_<PyDynamics>(m, "Dynamics",
                         "Rigid-body dynamics of a model (MuJoCo): each call takes the state.")
      .def(py::init<const RobotModel&>(), py::arg("model"), py::keep_alive<1, 2>())
      .def_property_readonly("dof", &PyDynamics::dof)
      .def("mass_matrix", &PyDynamics::massMatrix, py::arg("q"), "M(q), kg*m^2 (n x n).")
      .def("bias", &PyDynamics::bias, py::arg("q"), py::arg("dq"), "C(q, dq) dq + g(q), N*m.")
      .def("gravity", &PyDynamics::gravity, py::arg("q"), "g(q), N*m.")
      .def("point_jacobian", &PyDynamics::pointJacobian, py::arg("q"), py::arg("link"),
           py::arg("point"), py::arg("frame") = "link",
           "Translational Jacobian (3 x n, base frame) of a point fixed to link 1..n, given in "
           "the link's frame (frame='link') or in the base frame at q (frame='world').")
      .def("link_pose", &PyDynamics::linkPose, py::arg("q"), py::arg("link"),
           "(position, rotation) of link 1..n's body frame in the base frame.")
      .def("skeleton", &PyDynamics::skeleton, py::arg("q"),
           "(n + 2) x 3: the base origin, each joint's origin and the flange, m.");
}

}  // namespace proprio::python
