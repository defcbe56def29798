// Forwarding header of proprio 0.1: proprio/estimator.h is proprio/core/estimator.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/estimator.h.
#pragma once

#include "proprio/core/estimator.h"  // IWYU pragma: export
