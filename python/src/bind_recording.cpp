// Recording: load/save, NumPy views of its samples (no copy), ground truth as arrays.
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "bindings.h"
#include "convert.h"
#include "proprio/core/error.h"
#include "proprio/core/model_fit.h"
#include "py_recording.h"

namespace proprio::python {

RobotModel modelFor(const PyRecording& r, const RobotModel* model) {
  if (!model) return RobotModel::load(r.robot());
  if (model->dof() != r.rec.meta.joints)
    throw py::value_error("the recording has " + std::to_string(r.rec.meta.joints) +
                          " joints, robot '" + model->name() + "' has " +
                          std::to_string(model->dof()));
  return *model;
}

void warnIfModelMisfits(const PyRecording& r, const RobotModel& model,
                        const MonitorOptions& options) {
  const ModelFit fit = checkModelFit(model, r.rec.samples, options);
  if (fit.fits) return;
  const std::string text = (r.dir.empty() ? std::string("recording") : r.dir) + ": " + fit.warning;
  if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) != 0) throw py::error_already_set();
}

namespace {

py::object jsonLoads(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

// A view of one field of every sample: rows strided by sizeof(Sample), kept alive by `self`.
py::array sampleView(const py::object& self, const double* first, py::ssize_t cols) {
  const PyRecording& r = self.cast<const PyRecording&>();
  const auto n = static_cast<py::ssize_t>(r.rec.samples.size());
  const auto stride = static_cast<py::ssize_t>(sizeof(Sample));
  if (cols == 0) return py::array(py::dtype::of<double>(), {n}, {stride}, first, self);
  return py::array(py::dtype::of<double>(), {n, cols},
                   {stride, static_cast<py::ssize_t>(sizeof(double))}, first, self);
}

py::object timeView(const py::object& self) {
  const PyRecording& r = self.cast<const PyRecording&>();
  if (r.rec.samples.empty()) return py::array_t<double>(0);
  return sampleView(self, &r.rec.samples[0].t, 0);
}

py::object jointView(const py::object& self, JointVector Sample::*field) {
  const PyRecording& r = self.cast<const PyRecording&>();
  const int n = r.rec.meta.joints;
  if (r.rec.samples.empty())
    return py::array_t<double>(std::vector<py::ssize_t>{py::ssize_t{0}, py::ssize_t{n}});
  return sampleView(self, (r.rec.samples[0].*field).data(), n);
}

// dq and tau_ext_robot: a view when every sample has it, None when none does, else a copy
// with NaN rows where a sample lacks it.
py::object optionalView(const py::object& self, JointVector Sample::*field, bool Sample::*present) {
  const PyRecording& r = self.cast<const PyRecording&>();
  size_t have = 0;
  for (const Sample& s : r.rec.samples) have += (s.*present) ? 1 : 0;
  if (have == 0) return py::none();
  if (have == r.rec.samples.size()) return jointView(self, field);
  const int n = r.rec.meta.joints;
  py::array_t<double> out({static_cast<py::ssize_t>(r.rec.samples.size()), py::ssize_t{n}});
  double* d = out.mutable_data();
  for (const Sample& s : r.rec.samples)
    for (int j = 0; j < n; ++j)
      *d++ = (s.*present) ? (s.*field)[j] : std::numeric_limits<double>::quiet_NaN();
  return out;
}

py::array_t<double> vec3Rows(const std::vector<TruthSample>& truth,
                             Eigen::Vector3d TruthSample::*field, bool TruthSample::*present) {
  py::array_t<double> out({static_cast<py::ssize_t>(truth.size()), py::ssize_t{3}});
  double* d = out.mutable_data();
  for (const TruthSample& t : truth)
    for (int a = 0; a < 3; ++a)
      *d++ = (t.*present) ? (t.*field)[a] : std::numeric_limits<double>::quiet_NaN();
  return out;
}

template <class T, class Get>
py::array_t<T> column(const std::vector<TruthSample>& truth, Get get) {
  py::array_t<T> out(static_cast<py::ssize_t>(truth.size()));
  T* d = out.mutable_data();
  for (const TruthSample& t : truth) *d++ = get(t);
  return out;
}

py::list labels(const std::vector<TruthSample>& truth, std::string TruthSample::*field) {
  py::list out;
  for (const TruthSample& t : truth) out.append(t.*field);
  return out;
}

py::object truthDict(const PyRecording& r) {
  if (!r.rec.meta.labelled) return py::none();
  const auto& tr = r.rec.truth;
  py::dict d;
  d["contact"] = column<bool>(tr, [](const TruthSample& t) { return t.contact; });
  d["n_contacts"] = column<int>(tr, [](const TruthSample& t) { return t.n_contacts; });
  d["link"] = column<int>(tr, [](const TruthSample& t) { return t.link; });
  d["event"] = column<int>(tr, [](const TruthSample& t) { return t.event; });
  d["point"] = vec3Rows(tr, &TruthSample::point, &TruthSample::has_point);
  d["force"] = vec3Rows(tr, &TruthSample::force, &TruthSample::has_force);
  d["s"] = column<double>(tr, [](const TruthSample& t) {
    return t.has_s ? t.s : std::numeric_limits<double>::quiet_NaN();
  });
  d["hardness"] = labels(tr, &TruthSample::hardness);
  d["motion"] = labels(tr, &TruthSample::motion);
  d["intent"] = labels(tr, &TruthSample::intent);
  d["contact_id"] = column<int>(tr, [](const TruthSample& t) { return t.contact_id; });
  // Several contacts (DATASET.md §4): link_K, point_K, force_K, contact_id_K for K = 2, …
  size_t further = 0;
  for (const TruthSample& t : tr) further = std::max(further, t.further.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t k = 0; k < further; ++k) {
    const std::string K = "_" + std::to_string(k + 2);
    d[("link" + K).c_str()] = column<int>(
        tr, [k](const TruthSample& t) { return k < t.further.size() ? t.further[k].link : 0; });
    d[("contact_id" + K).c_str()] = column<int>(
        tr, [k](const TruthSample& t) { return k < t.further.size() ? t.further[k].id : 0; });
    for (const bool force : {false, true}) {
      py::array_t<double> out({static_cast<py::ssize_t>(tr.size()), py::ssize_t{3}});
      double* v = out.mutable_data();
      for (const TruthSample& t : tr)
        for (int a = 0; a < 3; ++a)
          *v++ = k < t.further.size() ? (force ? t.further[k].force : t.further[k].point)[a] : nan;
      d[((force ? "force" : "point") + K).c_str()] = out;
    }
  }
  return d;
}

RecordingPtr fromArrays(const py::dict& meta, py::handle t, py::handle q, py::handle tau,
                        py::handle dq, py::handle tau_ext_robot, py::handle traj) {
  auto r = std::make_shared<PyRecording>();
  // meta.json's defaults (format, version, ...) under the keys given.
  py::dict full = jsonLoads(RecordingMeta{}.toJson());
  full.attr("update")(meta);
  const std::string text = py::module_::import("json").attr("dumps")(full).cast<std::string>();
  r->rec.meta = RecordingMeta::fromJson(text, "meta");
  if (r->rec.meta.labelled)
    throw py::value_error("meta: labelled recordings are made by the simulator or loaded");
  const int n = r->rec.meta.joints;
  const SampleArrays arrays(t, q, dq, tau, tau_ext_robot, n);
  r->rec.samples.resize(static_cast<size_t>(arrays.size()), Sample::zeros(n));
  for (py::ssize_t i = 0; i < arrays.size(); ++i) {
    arrays.fill(i, r->rec.samples[static_cast<size_t>(i)]);
    if (i > 0 &&
        !(r->rec.samples[static_cast<size_t>(i)].t > r->rec.samples[static_cast<size_t>(i - 1)].t))
      throw py::value_error("t[" + std::to_string(i) +
                            "] = " + std::to_string(r->rec.samples[static_cast<size_t>(i)].t) +
                            " is not after the previous sample's (time must strictly increase)");
  }
  if (traj.is_none()) {
    r->rec.traj.assign(r->rec.samples.size(), 1);
  } else {
    const auto a = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(traj);
    if (!a || a.ndim() != 1 || a.shape(0) != arrays.size())
      throw py::value_error("traj: expected one integer per sample");
    r->rec.traj.assign(a.data(), a.data() + a.shape(0));
  }
  return r;
}

}  // namespace

void bindRecording(py::module_& m) {
  py::class_<PyRecording, RecordingPtr>(
      m, "Recording",
      "A recording of ../shared/DATASET.md's format. t, q, dq, tau and tau_ext_robot are NumPy "
      "views of the samples (no copy; writable; valid while the recording lives).")
      .def_static(
          "load",
          [](const std::string& dir) {
            auto r = std::make_shared<PyRecording>();
            {
              py::gil_scoped_release release;
              r->rec = Recording::load(dir);
            }
            r->dir = dir;
            return r;
          },
          py::arg("dir"),
          "Loads and validates dir/meta.json and dir/samples.csv; raises proprio.Error naming "
          "the file, line, column and value of the first problem.")
      .def(
          "save",
          [](const PyRecording& r, const std::string& dir) {
            py::gil_scoped_release release;
            r.rec.save(dir);
          },
          py::arg("dir"), "Writes meta.json and samples.csv (through temporary files).")
      .def_static("from_arrays", &fromArrays, py::arg("meta"), py::arg("t"), py::arg("q"),
                  py::arg("tau"), py::arg("dq") = py::none(), py::arg("tau_ext_robot") = py::none(),
                  py::arg("traj") = py::none(),
                  "An unlabelled recording from arrays: meta a dict of meta.json's keys (robot, "
                  "joints, rate_hz, source, ...), t (N,), q and tau (N, n), dq and "
                  "tau_ext_robot (N, n) or None (a row with NaN: absent), traj (N,) or None.")
      .def_property_readonly(
          "meta", [](const PyRecording& r) { return jsonLoads(r.rec.meta.toJson()); },
          "meta.json as a dict (a copy).")
      .def_property_readonly("directory", [](const PyRecording& r) { return r.dir; })
      .def_property_readonly("robot", &PyRecording::robot,
                             "The robot to run it with (a built-in name or a path).")
      .def_property_readonly("t", &timeView, "Sample times (N,), s: a view.")
      .def_property_readonly(
          "q", [](const py::object& self) { return jointView(self, &Sample::q); },
          "Joint positions (N, n), rad: a view.")
      .def_property_readonly(
          "tau", [](const py::object& self) { return jointView(self, &Sample::tau); },
          "Measured joint torques (N, n), N*m: a view.")
      .def_property_readonly(
          "dq",
          [](const py::object& self) { return optionalView(self, &Sample::dq, &Sample::has_dq); },
          "Joint velocities (N, n), rad/s: a view, None without any, NaN rows where absent.")
      .def_property_readonly(
          "tau_ext_robot",
          [](const py::object& self) {
            return optionalView(self, &Sample::tau_ext_robot, &Sample::has_tau_ext_robot);
          },
          "The robot's own external torque estimate (N, n), N*m, as dq.")
      .def_property_readonly(
          "traj",
          [](const py::object& self) {
            const PyRecording& r = self.cast<const PyRecording&>();
            return py::array_t<long long>({static_cast<py::ssize_t>(r.rec.traj.size())},
                                          {static_cast<py::ssize_t>(sizeof(long long))},
                                          r.rec.traj.data(), self);
          },
          "Trajectory id per sample (N,): a view.")
      .def_property_readonly(
          "truth", &truthDict,
          "Ground truth as a dict of arrays (contact, n_contacts, link, event, point (N, 3), "
          "force (N, 3), s; NaN where absent), lists (hardness, motion, intent) and contact_id; "
          "with several contacts also link_2, point_2, force_2, contact_id_2 (and _3, ...); "
          "None when unlabelled.")
      .def_property_readonly("duration", [](const PyRecording& r) { return r.rec.duration(); })
      .def("__len__", [](const PyRecording& r) { return r.rec.samples.size(); })
      .def("__repr__", [](const PyRecording& r) {
        return "<proprio.Recording " + (r.dir.empty() ? std::string("(in memory)") : r.dir) + ": " +
               r.rec.meta.robot + ", " + std::to_string(r.rec.samples.size()) + " samples, " +
               std::to_string(r.rec.duration()) + " s>";
      });
}

}  // namespace proprio::python
