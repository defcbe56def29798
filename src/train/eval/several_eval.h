// The several-contacts figures of one event (LocalizationRun::several_truth ...), for
// localizeEvents.
#pragma once

#include "proprio/train/evaluation.h"

namespace proprio::eval {

/// Adds one event's several-contacts figures to a run: what its labels hold over [first, last)
/// (two contacts held together, each observable, and whether the torques can tell them apart)
/// and how the estimate's contacts compare.
/// @param[in,out] run the run
/// @param model the robot
/// @param rec the recording (labelled, else nothing is added)
/// @param first, last the event's samples
/// @param est the event's estimate
/// @param thresholds th per joint, N·m (observability)
/// @param dyn the robot's dynamics (its kinematics are moved)
void scoreSeveral(LocalizationRun& run, const RobotModel& model, const Recording& rec, size_t first,
                  size_t last, const ContactEstimate& est, const JointVector& thresholds,
                  Dynamics& dyn);

}  // namespace proprio::eval
