// Forwarding header of proprio 0.1: proprio/robot_model.h is proprio/core/robot_model.h since
// 0.2.0. It goes in 0.3.0; include proprio/core/robot_model.h.
#pragma once

#include "proprio/core/robot_model.h"  // IWYU pragma: export
