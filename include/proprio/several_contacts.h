// Forwarding header of proprio 0.1: proprio/several_contacts.h is
// proprio/localization/several_contacts.h since 0.2.0. It goes in 0.3.0; include
// proprio/localization/several_contacts.h.
#pragma once

#include "proprio/localization/several_contacts.h"  // IWYU pragma: export
