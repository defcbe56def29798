// Conversions between NumPy arrays and proprio's types for the Python module, with the checks
// that keep a wrong shape from reaching the library (JointVector has a fixed capacity, so an
// unchecked copy of a too-long array would overrun it).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "proprio/core/sample.h"
#include "proprio/core/types.h"

namespace proprio::python {

namespace py = pybind11;

/// A float64 C-contiguous view of `h` (no copy when it already is one, else converted).
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `h` as a joint vector of `dof` values (dof < 0: any length up to kMaxDof); ValueError
/// naming `what` otherwise.
JointVector jointVector(py::handle h, int dof, const char* what);
/// A new 1-D array holding v.
py::array_t<double> toArray(const JointVector& v);
/// `h` as a float64 array of `rows` × `cols` (rows < 0: any); ValueError naming `what`.
Array matrix(py::handle h, py::ssize_t rows, py::ssize_t cols, const char* what);
/// `h` as a float64 array of `rows` values (rows < 0: any); ValueError naming `what`.
Array vector(py::handle h, py::ssize_t rows, const char* what);

/// One sample from arrays (dq and tau_ext_robot may be None: absent), each checked to hold dof
/// values; ValueError naming the field otherwise.
Sample sampleOf(int dof, double t, py::handle q, py::handle dq, py::handle tau, py::handle ext);

/// Row i of a rows × dof C-contiguous array as the sample's field.
inline void copyRow(const double* data, py::ssize_t i, int dof, JointVector& out) {
  out.resize(dof);
  for (int j = 0; j < dof; ++j) out[j] = data[i * dof + j];
}

/// Samples from the arrays of run(t, q, dq, tau, tau_ext_robot): the shapes checked once, then
/// sample(i) fills a Sample without allocating (dq and tau_ext_robot optional: None).
class SampleArrays {
 public:
  SampleArrays(py::handle t, py::handle q, py::handle dq, py::handle tau, py::handle tau_ext_robot,
               int dof);
  py::ssize_t size() const { return n_; }
  double tLast() const { return t_.data()[n_ - 1]; }
  /// Sample i (a row of dq or tau_ext_robot with a NaN is taken as absent, as in a recording).
  void fill(py::ssize_t i, Sample& s) const;

 private:
  int dof_;
  py::ssize_t n_ = 0;
  Array t_, q_, tau_;
  Array dq_, ext_;  // empty when not given
  bool has_dq_ = false, has_ext_ = false;
};

/// Keyword arguments set as attributes of `target` (an options object); TypeError on a name it
/// does not have.
void setOptions(py::object target, const py::kwargs& kwargs, const char* what);

/// A copy of `base` (an Options object; None: the defaults) with `kwargs` set on it.
template <class Options>
Options withOptions(const py::object& base, const py::kwargs& kwargs, const char* what) {
  py::object o = base.is_none() ? py::cast(Options{}) : py::cast(base.cast<Options>());
  setOptions(o, kwargs, what);
  return o.cast<Options>();
}

/// The constructor Options(**kwargs) of a bound options class.
template <class Options>
auto kwargsInit(const char* what) {
  return py::init(
      [what](const py::kwargs& kw) { return withOptions<Options>(py::none(), kw, what); });
}

}  // namespace proprio::python
