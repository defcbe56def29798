// Forwarding header of proprio 0.1: proprio/skeleton.h is proprio/core/skeleton.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/skeleton.h.
#pragma once

#include "proprio/core/skeleton.h"  // IWYU pragma: export
