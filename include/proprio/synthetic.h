// Forwarding header of proprio 0.1: proprio/synthetic.h is proprio/sim/synthetic.h since 0.2.0.
// It goes in 0.3.0; include proprio/sim/synthetic.h.
#pragma once

#include "proprio/sim/synthetic.h"  // IWYU pragma: export
