// Forwarding header of proprio 0.1: proprio/event_localizer.h is
// proprio/localization/event_localizer.h since 0.2.0. It goes in 0.3.0; include
// proprio/localization/event_localizer.h.
#pragma once

#include "proprio/localization/event_localizer.h"  // IWYU pragma: export
