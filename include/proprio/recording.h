// Forwarding header of proprio 0.1: proprio/recording.h is proprio/core/recording.h since 0.2.0.
// It goes in 0.3.0; include proprio/core/recording.h.
#pragma once

#include "proprio/core/recording.h"  // IWYU pragma: export
