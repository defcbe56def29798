// Which localizer: the paper's, proprio's surface method, or the surface method over several
// samples of an event.
#pragma once

namespace proprio {

/// kEvent: the surface method over several samples of each event (SurfaceLocalizer::estimateEvent);
/// kTrack: the contact tracker over every sample of each contact (ContactTracker).
enum class LocalizationMethod { kPaper, kSurface, kEvent, kTrack };
/// @param m a localization method
/// @return "paper", "surface", "event" or "track"
const char* toString(LocalizationMethod m);

}  // namespace proprio
