// Forwarding header of proprio 0.1: proprio/paper.h is proprio/train/paper.h since 0.2.0.
// It goes in 0.3.0; include proprio/train/paper.h.
#pragma once

#include "proprio/train/paper.h"  // IWYU pragma: export
