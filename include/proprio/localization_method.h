// Which localizer: the paper's, proprio's surface method, or the surface method over several
// samples of an event.
#pragma once

namespace proprio {

/// kEvent: the surface method over several samples of each event (SurfaceLocalizer::estimateEvent).
enum class LocalizationMethod { kPaper, kSurface, kEvent };
/// @param m a localization method
/// @return "paper", "surface" or "event"
const char* toString(LocalizationMethod m);

}  // namespace proprio
