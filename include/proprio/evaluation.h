// Forwarding header of proprio 0.1: proprio/evaluation.h is proprio/train/evaluation.h since 0.2.0.
// It goes in 0.3.0; include proprio/train/evaluation.h.
#pragma once

#include "proprio/train/evaluation.h"  // IWYU pragma: export
