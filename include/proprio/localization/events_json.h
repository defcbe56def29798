// JSON Lines events of ../shared/DATASET.md, and the results object.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "proprio/core/detector.h"
#include "proprio/core/rise.h"
#include "proprio/localization/localization.h"

namespace proprio {

/// One event as a JSON object (one line, no newline). Extra keys beyond the contract: id,
/// t_detect, peak_tau_ext, peak_ratio, estimator; two-level events add level ("contact" /
/// "collision") and t_collision.
/// @param e the event
/// @param dof the robot's number of joints
/// @param method what produced it ("threshold", "svm", ...)
/// @param estimator the τ_ext it came from
/// @param continuous_after_s events longer than this are "continuous", s
/// @param t_now the time now, for an event still open, s
/// @param estimate if valid, its link, point, force and s fill the event (added keys: residual,
///   ambiguous, alternatives)
/// @param classes if given, its hardness, motion and intent (null members stay null), and with a
///   hardness its hardness_from (added key: "model" or "rise")
/// @return the JSON text
std::string eventToJson(const Event& e, int dof, const std::string& method,
                        const std::string& estimator, double continuous_after_s, double t_now,
                        const ContactEstimate* estimate = nullptr,
                        const EventClasses* classes = nullptr);

/// A localized event's classes where no learned model gives them: its hardness from its rise
/// (withRiseHardness), when the estimate is valid and the rise was measured (the event's
/// rise_s is written then too).
/// @param estimate the event's estimate, or null
/// @param rise the hard threshold (RiseOptions::hard_below_s)
/// @return the classes, all null but hardness and hardness_from
EventClasses riseClasses(const ContactEstimate* estimate, const RiseOptions& rise);

}  // namespace proprio
