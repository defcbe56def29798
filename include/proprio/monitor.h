// Forwarding header of proprio 0.1: proprio/monitor.h is proprio/core/monitor.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/monitor.h.
#pragma once

#include "proprio/core/monitor.h"  // IWYU pragma: export
