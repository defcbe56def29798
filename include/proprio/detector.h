// Forwarding header of proprio 0.1: proprio/detector.h is proprio/core/detector.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/detector.h.
#pragma once

#include "proprio/core/detector.h"  // IWYU pragma: export
