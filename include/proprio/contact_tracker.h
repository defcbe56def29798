// Forwarding header of proprio 0.1: proprio/contact_tracker.h is
// proprio/localization/contact_tracker.h since 0.2.0. It goes in 0.3.0; include
// proprio/localization/contact_tracker.h.
#pragma once

#include "proprio/localization/contact_tracker.h"  // IWYU pragma: export
