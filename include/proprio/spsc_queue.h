// Forwarding header of proprio 0.1: proprio/spsc_queue.h is proprio/pipeline/spsc_queue.h since
// 0.2.0. It goes in 0.3.0; include proprio/pipeline/spsc_queue.h.
#pragma once

#include "proprio/pipeline/spsc_queue.h"  // IWYU pragma: export
