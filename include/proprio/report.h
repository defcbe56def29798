// Forwarding header of proprio 0.1: proprio/report.h is proprio/train/report.h since 0.2.0.
// It goes in 0.3.0; include proprio/train/report.h.
#pragma once

#include "proprio/train/report.h"  // IWYU pragma: export
