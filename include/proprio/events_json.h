// Forwarding header of proprio 0.1: proprio/events_json.h is proprio/localization/events_json.h
// since 0.2.0. It goes in 0.3.0; include proprio/localization/events_json.h.
#pragma once

#include "proprio/core/results.h"              // IWYU pragma: export
#include "proprio/localization/events_json.h"  // IWYU pragma: export
