// Forwarding header of proprio 0.1: proprio/sample.h is proprio/core/sample.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/sample.h.
#pragma once

#include "proprio/core/sample.h"  // IWYU pragma: export
