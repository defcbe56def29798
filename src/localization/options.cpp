#include <cmath>
#include <string>

#include "core/util/option_check.h"
#include "localization/options.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/localization/localization.h"

namespace proprio {

namespace {

using detail::requireIn;
using detail::requireNonNegative;
using detail::requirePositive;

// Below this the grid of a 7-link arm holds millions of points (memory and a search without end).
constexpr double kMinGridSpacing = 1e-3;

}  // namespace

int localization::badJointNoise(const JointVector& noise, double min_joint_noise_nm) {
  const bool lifted = min_joint_noise_nm > 0.0;  // a zero is lifted to the floor
  for (int j = 0; j < noise.size(); ++j)
    if (!std::isfinite(noise[j]) || noise[j] < 0.0 || (!lifted && noise[j] == 0.0)) return j;
  return -1;
}

void checkOptions(const LocalizerOptions& o, int dof) {
  const char* const who = "localizer";
  requireNonNegative(who, "min_torque_nm", o.min_torque_nm);
  requireIn(who, "paper.direct_evaluations", o.paper.direct_evaluations, 1.0, 1e7);
  requirePositive(who, "paper.local_box", o.paper.local_box);
  requireIn(who, "surface.grid_spacing_m", o.surface.grid_spacing_m, kMinGridSpacing, 1.0);
  requirePositive(who, "surface.refine_step_m", o.surface.refine_step_m);
  requireIn(who, "surface.friction", o.surface.friction, 0.0, 10.0);
  requireIn(who, "surface.tangential_penalty", o.surface.tangential_penalty, 0.0, 1e6);
  requireNonNegative(who, "ambiguity_ratio", o.ambiguity_ratio);
  requireIn(who, "link_choice.distal_floor_nm", o.link_choice.distal_floor_nm, 0.0, 1e6);
  requireNonNegative(who, "surface.warm_radius_m", o.surface.warm_radius_m);
  requireIn(who, "link_choice.tolerance", o.link_choice.tolerance, 0.0, 1e6);
  requireIn(who, "noise.min_joint_nm", o.noise.min_joint_nm, 0.0, 1e3);
  requireIn(who, "noise.relative", o.noise.relative, 0.0, 10.0);
  requireIn(who, "surface.posterior_temperature", o.surface.posterior_temperature, 0.0, 1e6);
  requireIn(who, "link_choice.temperature", o.link_choice.temperature, 0.0, 1e6, true);
  requireIn(who, "link_choice.link_set_mass", o.link_choice.link_set_mass, 0.0, 1.0, true);
  requireIn(who, "surface.force_scale_n", o.surface.force_scale_n, 0.0, 1e6);
  const JointVector& noise = o.noise.joint_nm;
  if (noise.size() == 0) return;
  if (noise.size() != dof)
    throw Error("localizer option noise.joint_nm has " + std::to_string(noise.size()) +
                " values, the robot " + std::to_string(dof) + " joints");
  for (int j = 0; j < noise.size(); ++j)  // a zero is lifted to a positive floor
    requireIn(who, "noise.joint_nm of joint " + std::to_string(j + 1), noise[j], 0.0, 1e3,
              !(o.noise.min_joint_nm > 0.0));
}

void checkOptions(const EventLocalizerOptions& o, const JointVector& thresholds, int dof) {
  checkOptions(o.localizer, dof);
  const char* const who = "event localizer";
  if (o.method == LocalizationMethod::kEvent)
    throw Error(
        "event localizer: method 'event' (one fit over an event's frames) runs offline, over each "
        "recorded event (localizeEvents, proprio localize --method event); the stream localizes "
        "with 'surface', 'paper' or 'track'");
  requirePositive(who, "period_s", o.period_s);
  requirePositive(who, "noise_window_s", o.noise_window_s);
  requireNonNegative(who, "noise_min_s", o.noise_min_s);
  requireIn(who, "average_s", o.average_s, 0.0, 1.0);
  requireIn(who, "baseline.window_s", o.baseline.window_s, 0.0, 10.0);
  requireIn(who, "baseline.gap_s", o.baseline.gap_s, 0.0, 10.0);
  requireIn(who, "rise.window_s", o.rise.window_s, 0.0, 1.0, true);
  requireNonNegative(who, "rise.plateau_s", o.rise.plateau_s);
  requireNonNegative(who, "rise.plateau_rise", o.rise.plateau_rise);
  requireIn(who, "rise.hard_below_s", o.rise.hard_below_s, 0.0, 10.0);
  requireNonNegative(who, "rise.observer_gain", o.rise.observer_gain);
  if (thresholds.size() != dof)
    throw Error("event localizer: " + std::to_string(thresholds.size()) +
                " thresholds given, the robot has " + std::to_string(dof) + " joints");
  for (int j = 0; j < dof; ++j)
    requirePositive(who, "threshold of joint " + std::to_string(j + 1), thresholds[j]);
}

}  // namespace proprio
