// Forwarding header of proprio 0.1: proprio/model_fit.h is proprio/core/model_fit.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/model_fit.h.
#pragma once

#include "proprio/core/model_fit.h"  // IWYU pragma: export
