// Forwarding header of proprio 0.1: proprio/atomic_file.h is proprio/core/atomic_file.h since
// 0.2.0. It goes in 0.3.0; include proprio/core/atomic_file.h.
#pragma once

#include "proprio/core/atomic_file.h"  // IWYU pragma: export
