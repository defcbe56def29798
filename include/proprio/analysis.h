// Forwarding header of proprio 0.1: proprio/analysis.h is proprio/pipeline/analysis.h since 0.2.0.
// It goes in 0.3.0; include proprio/pipeline/analysis.h.
#pragma once

#include "proprio/pipeline/analysis.h"  // IWYU pragma: export
