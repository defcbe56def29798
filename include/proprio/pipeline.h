// Forwarding header of proprio 0.1: proprio/pipeline.h is proprio/pipeline/pipeline.h since 0.2.0.
// It goes in 0.3.0; include proprio/pipeline/pipeline.h.
#pragma once

#include "proprio/pipeline/pipeline.h"  // IWYU pragma: export
