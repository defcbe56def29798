// Forwarding header of proprio 0.1: proprio/learning.h is proprio/train/learning.h since 0.2.0.
// It goes in 0.3.0; include proprio/train/learning.h.
#pragma once

#include "proprio/train/learning.h"  // IWYU pragma: export
