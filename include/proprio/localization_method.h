// Forwarding header of proprio 0.1: proprio/localization_method.h is
// proprio/localization/localization_method.h since 0.2.0. It goes in 0.3.0; include
// proprio/localization/localization_method.h.
#pragma once

#include "proprio/localization/localization_method.h"  // IWYU pragma: export
