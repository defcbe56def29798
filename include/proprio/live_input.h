// Forwarding header of proprio 0.1: proprio/live_input.h is proprio/core/live_input.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/live_input.h.
#pragma once

#include "proprio/core/live_input.h"  // IWYU pragma: export
