#include <algorithm>
#include <cmath>
#include <string>

#include "core/util/option_check.h"
#include "proprio/sim/simulator.h"

namespace proprio {

using detail::requireIn;
using detail::requireNonNegative;
using detail::requirePositive;

void checkOptions(const SimulationOptions& o) {
  const auto names = scenarioNames();
  if (std::find(names.begin(), names.end(), o.scenario) == names.end()) {
    std::string list;
    for (const auto& s : names) list += (list.empty() ? "" : ", ") + s;
    throw Error("simulate: unknown scenario '" + o.scenario + "' (" + list + ")");
  }
  const char* const who = "simulate";
  requireIn(who, "duration_s", o.duration_s, 0.0, 1e6, true);
  requireIn(who, "physics_rate_hz", o.physics_rate_hz, 100.0, 1e5);
  requireIn(who, "output_rate_hz", o.output_rate_hz, 0.0, o.physics_rate_hz, true);
  const double ratio = o.physics_rate_hz / o.output_rate_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    throw Error("simulate: output rate " + detail::shown(o.output_rate_hz) +
                " Hz must divide the physics rate " + detail::shown(o.physics_rate_hz) + " Hz");
  requireIn(who, "stiffness", o.stiffness, 0.0, 1e6, true);
  requireNonNegative(who, "damping_ratio", o.damping_ratio);
  requireIn(who, "speed_scale", o.speed_scale, 0.0, 1.0, true);
  requireIn(who, "torque_noise", o.torque_noise, 0.0, 1e3);
  requireNonNegative(who, "torque_offset", o.torque_offset);
  requireNonNegative(who, "ripple_amplitude", o.ripple_amplitude);
  requireNonNegative(who, "ripple_periods", o.ripple_periods);
  requireIn(who, "encoder_bits", o.encoder_bits, 1.0, 64.0);
  requireNonNegative(who, "velocity_noise", o.velocity_noise);
  requirePositive(who, "robot_estimate_cutoff_hz", o.robot_estimate_cutoff_hz);
  requireNonNegative(who, "robot_estimate_noise", o.robot_estimate_noise);
  requireIn(who, "mass_error", o.mass_error, 0.0, 0.9);  // 1: a link of mass 0
  requireIn(who, "com_error_m", o.com_error_m, 0.0, 1.0);
  requireIn(who, "payload_kg", o.payload_kg, 0.0, 1e3);
  requirePositive(who, "contact_gap_s", o.contact_gap_s);
  requirePositive(who, "contact_timeconst_scale", o.contact_timeconst_scale);
  requirePositive(who, "approach_speed_scale", o.approach_speed_scale);
  requirePositive(who, "force_scale", o.force_scale);
  requireIn(who, "touch_wander_scale", o.touch_wander_scale, 0.0, 3.0);
}

}  // namespace proprio
