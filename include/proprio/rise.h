// Forwarding header of proprio 0.1: proprio/rise.h is proprio/core/rise.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/rise.h.
#pragma once

#include "proprio/core/rise.h"  // IWYU pragma: export
