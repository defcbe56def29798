// JSON Lines events of ../shared/DATASET.md, and the results object.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "proprio/detector.h"
#include "proprio/localization.h"

namespace proprio {

/// One event as a JSON object (one line, no newline). `method` names what produced it.
/// Extra keys beyond the contract: id, t_detect, peak_tau_ext, peak_ratio, estimator.
/// With a valid `estimate`, its link, point, force and s fill the event (added keys: residual,
/// ambiguous, alternatives); with `classes` (the classes of Fig. 7 a classifier gave the event),
/// its hardness, motion and intent (null members stay null in the JSON). Two-level events add
/// level ("contact" / "collision") and t_collision.
std::string eventToJson(const Event& e, int dof, const std::string& method,
                        const std::string& estimator, double continuous_after_s, double t_now,
                        const ContactEstimate* estimate = nullptr,
                        const EventClasses* classes = nullptr);

/// A row of the results object: {task, method, metric, value, paper} plus optional extras.
struct ResultRow {
  std::string task, method, metric;
  double value = 0.0;
  std::optional<double> paper;
  std::string scenario;   ///< extra key, written when not empty
  std::optional<long> n;  ///< extra key "n"
  std::string split;      ///< extra key, written when not empty
};

/// {"rows": [...]} plus any top-level info (as a JSON object text, may be empty).
void writeResults(std::ostream& os, const std::vector<ResultRow>& rows);

}  // namespace proprio
