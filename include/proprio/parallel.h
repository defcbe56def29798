// Forwarding header of proprio 0.1: proprio/parallel.h is proprio/core/parallel.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/parallel.h.
#pragma once

#include "proprio/core/parallel.h"  // IWYU pragma: export
