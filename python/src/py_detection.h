// What the detection bindings share with the others: a whole run's per-sample arrays, and a
// monitor output copied out of the monitor (for EventLocalizer.update).
#pragma once

#include <pybind11/numpy.h>

#include <string>
#include <vector>

#include "proprio/core/detector.h"
#include "proprio/core/monitor.h"

namespace proprio::python {

namespace py = pybind11;

/// A run over N samples as NumPy arrays, written in place while the GIL is released.
struct DetectionResult {
  py::array_t<double> tau_ext, thresholds, offset;  // (N, n); offset only with adaptive
  py::array_t<std::uint8_t> status;
  py::array_t<bool> in_collision, over_threshold;
  py::array_t<int> link;
  std::vector<Event> events;
  long rejected = 0, warming_up = 0, resets = 0;
  double us_per_sample = 0.0;
  // For events_json(): what eventToJson needs beside each event.
  int dof = 0;
  std::string estimator;
  double continuous_after_s = 1.0, t_last = 0.0;

  /// For n samples of a monitor run with `options` (estimator, continuous_after_s for the
  /// events' JSON); t_last: the last sample's time.
  DetectionResult(py::ssize_t n, int dof, bool with_offset, const MonitorOptions& options,
                  double t_last);
  /// Row i from the monitor's output of sample i (no Python calls: GIL-free).
  void write(py::ssize_t i, const MonitorOutput& out);

 private:
  double *tau_, *th_, *off_ = nullptr;
  std::uint8_t* status_;
  bool *inc_, *over_;
  int* link_;
};

/// A MonitorOutput that owns what it points to (the event, thresholds, offset).
struct OwnedOutput {
  MonitorOutput out;
  Event event;
  JointVector thresholds, offset;
  explicit OwnedOutput(const MonitorOutput& o);
  // A copy points into its own members (pybind11 moves the returned object onto the heap: the
  // implicit copy kept pointers into the temporary it came from).
  OwnedOutput(const OwnedOutput& o) : OwnedOutput(o.out) {}
  OwnedOutput& operator=(const OwnedOutput& o);
  ~OwnedOutput() = default;

 private:
  void own(const MonitorOutput& o);  // copies o and what it points to, pointing at the copies
};

}  // namespace proprio::python
