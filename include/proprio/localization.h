// Forwarding header of proprio 0.1: proprio/localization.h is proprio/localization/localization.h
// since 0.2.0. It goes in 0.3.0; include proprio/localization/localization.h.
#pragma once

#include "proprio/localization/localization.h"  // IWYU pragma: export
