// Forwarding header of proprio 0.1: proprio/filters.h is proprio/core/filters.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/filters.h.
#pragma once

#include "proprio/core/filters.h"  // IWYU pragma: export
