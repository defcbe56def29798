// Forwarding header of proprio 0.1: proprio/types.h is proprio/core/types.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/types.h.
#pragma once

#include "proprio/core/types.h"  // IWYU pragma: export
