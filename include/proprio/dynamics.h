// Forwarding header of proprio 0.1: proprio/dynamics.h is proprio/core/dynamics.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/dynamics.h.
#pragma once

#include "proprio/core/dynamics.h"  // IWYU pragma: export
