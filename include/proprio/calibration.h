// Forwarding header of proprio 0.1: proprio/calibration.h is proprio/core/calibration.h since
// 0.2.0. It goes in 0.3.0; include proprio/core/calibration.h.
#pragma once

#include "proprio/core/calibration.h"       // IWYU pragma: export
#include "proprio/train/calibration_fit.h"  // IWYU pragma: export
