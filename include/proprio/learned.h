// Forwarding header of proprio 0.1: proprio/learned.h is proprio/learned/learned.h since 0.2.0.
// It goes in 0.3.0; include proprio/learned/learned.h.
#pragma once

#include "proprio/learned/learned.h"  // IWYU pragma: export
