// Forwarding header of proprio 0.1: proprio/reaction.h is proprio/core/reaction.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/reaction.h.
#pragma once

#include "proprio/core/reaction.h"  // IWYU pragma: export
