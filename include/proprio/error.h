// Forwarding header of proprio 0.1: proprio/error.h is proprio/core/error.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/error.h.
#pragma once

#include "proprio/core/error.h"  // IWYU pragma: export
