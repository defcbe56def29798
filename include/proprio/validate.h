// Forwarding header of proprio 0.1: proprio/validate.h is proprio/core/validate.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/validate.h.
#pragma once

#include "proprio/core/validate.h"  // IWYU pragma: export
