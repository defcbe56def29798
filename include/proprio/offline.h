// Forwarding header of proprio 0.1: proprio/offline.h is proprio/core/offline.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/offline.h.
#pragma once

#include "proprio/core/offline.h"  // IWYU pragma: export
