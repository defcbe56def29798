#include "convert.h"

#include <cmath>
#include <string>

namespace proprio::python {

namespace {

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

bool rowHasNan(const double* row, int dof) {
  for (int j = 0; j < dof; ++j)
    if (std::isnan(row[j])) return true;
  return false;
}

}  // namespace

Array vector(py::handle h, py::ssize_t rows, const char* what) {
  Array a = Array::ensure(h);
  if (!a) throw py::type_error(std::string(what) + ": expected an array of numbers");
  if (a.ndim() != 1 || (rows >= 0 && a.shape(0) != rows))
    throw py::value_error(std::string(what) + ": expected shape (" +
                          (rows >= 0 ? std::to_string(rows) : std::string("n")) + ",), got " +
                          shapeText(a));
  return a;
}

Array matrix(py::handle h, py::ssize_t rows, py::ssize_t cols, const char* what) {
  Array a = Array::ensure(h);
  if (!a) throw py::type_error(std::string(what) + ": expected an array of numbers");
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || a.shape(1) != cols)
    throw py::value_error(std::string(what) + ": expected shape (" +
                          (rows >= 0 ? std::to_string(rows) : std::string("N")) + ", " +
                          std::to_string(cols) + "), got " + shapeText(a));
  return a;
}

JointVector jointVector(py::handle h, int dof, const char* what) {
  const Array a = vector(h, dof, what);
  if (a.shape(0) > kMaxDof)
    throw py::value_error(std::string(what) + ": " + std::to_string(a.shape(0)) +
                          " values, at most " + std::to_string(kMaxDof) + " joints");
  JointVector v(a.shape(0));
  for (py::ssize_t j = 0; j < a.shape(0); ++j) v[j] = a.data()[j];
  return v;
}

py::array_t<double> toArray(const JointVector& v) {
  py::array_t<double> a(v.size());
  for (int j = 0; j < v.size(); ++j) a.mutable_data()[j] = v[j];
  return a;
}

SampleArrays::SampleArrays(py::handle t, py::handle q, py::handle dq, py::handle tau,
                           py::handle tau_ext_robot, int dof)
    : dof_(dof) {
  t_ = vector(t, -1, "t");
  n_ = t_.shape(0);
  q_ = matrix(q, n_, dof, "q");
  tau_ = matrix(tau, n_, dof, "tau");
  has_dq_ = !dq.is_none();
  if (has_dq_) dq_ = matrix(dq, n_, dof, "dq");
  has_ext_ = !tau_ext_robot.is_none();
  if (has_ext_) ext_ = matrix(tau_ext_robot, n_, dof, "tau_ext_robot");
}

void SampleArrays::fill(py::ssize_t i, Sample& s) const {
  s.t = t_.data()[i];
  copyRow(q_.data(), i, dof_, s.q);
  copyRow(tau_.data(), i, dof_, s.tau);
  s.has_dq = has_dq_ && !rowHasNan(dq_.data() + i * dof_, dof_);
  if (s.has_dq) copyRow(dq_.data(), i, dof_, s.dq);
  s.has_tau_ext_robot = has_ext_ && !rowHasNan(ext_.data() + i * dof_, dof_);
  if (s.has_tau_ext_robot) copyRow(ext_.data(), i, dof_, s.tau_ext_robot);
}

void setOptions(py::object target, const py::kwargs& kwargs, const char* what) {
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    if (name.empty() || name[0] == '_' || !py::hasattr(target, name.c_str()))
      throw py::type_error(std::string(what) + ": no option '" + name + "'");
    target.attr(name.c_str()) = value;
  }
}

Sample sampleOf(int dof, double t, py::handle q, py::handle dq, py::handle tau, py::handle ext) {
  Sample s = Sample::zeros(dof);
  s.t = t;
  s.q = jointVector(q, dof, "q");
  s.tau = jointVector(tau, dof, "tau");
  s.has_dq = !dq.is_none();
  if (s.has_dq) s.dq = jointVector(dq, dof, "dq");
  s.has_tau_ext_robot = !ext.is_none();
  if (s.has_tau_ext_robot) s.tau_ext_robot = jointVector(ext, dof, "tau_ext_robot");
  return s;
}

}  // namespace proprio::python
