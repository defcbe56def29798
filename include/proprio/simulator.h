// Forwarding header of proprio 0.1: proprio/simulator.h is proprio/sim/simulator.h since 0.2.0.
// It goes in 0.3.0; include proprio/sim/simulator.h.
#pragma once

#include "proprio/sim/simulator.h"  // IWYU pragma: export
