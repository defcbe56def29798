// A recording as the Python module holds it: the library's Recording and the directory it came
// from (to resolve its robot), shared between the Python object and the array views of it.
#pragma once

#include <memory>
#include <string>

#include "proprio/core/monitor.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"

namespace proprio::python {

struct PyRecording {
  Recording rec;
  std::string dir;  ///< "" when made from arrays or by the simulator

  /// The robot meta.robot names (a path resolved against dir).
  std::string robot() const {
    return dir.empty() ? rec.meta.robot : Recording::resolveRobot(dir, rec.meta.robot);
  }
};

using RecordingPtr = std::shared_ptr<PyRecording>;

/// The model to run a recording with: `model` when given (its dof checked against the
/// recording's), else the recording's own robot.
RobotModel modelFor(const PyRecording& r, const RobotModel* model);

/// Warns (UserWarning, naming the recording) when the model does not fit its samples
/// (checkModelFit), as the CLI does before detecting; raises if warnings are errors.
void warnIfModelMisfits(const PyRecording& r, const RobotModel& model,
                        const MonitorOptions& options);

}  // namespace proprio::python
