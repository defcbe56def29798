#include <cmath>
#include <random>

#include "proprio/sim/simulator.h"

namespace proprio {

SimulationOptions randomize(const SimulationOptions& base, std::uint64_t seed,
                            Randomization* drawn) {
  SimulationOptions o = base;
  std::mt19937_64 rng(seed ^ 0x5eed5eed5eedULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Randomization d;
  auto draw = [&](const char* name, double& field, double lo, double hi, bool log_scale = false) {
    const double u = unit(rng);
    field = log_scale ? lo * std::pow(hi / lo, u) : lo + (hi - lo) * u;
    d.emplace_back(name, field);
  };
  draw("mass_error", o.mass_error, 0.0, 0.08);
  draw("com_error_m", o.com_error_m, 0.0, 0.008);
  draw("payload_kg", o.payload_kg, 0.0, 1.0);
  draw("torque_noise", o.torque_noise, 0.01, 0.15, true);
  draw("torque_offset", o.torque_offset, 0.0, 0.3);
  draw("ripple_amplitude", o.ripple_amplitude, 0.0, 0.1);
  draw("velocity_noise", o.velocity_noise, 0.0005, 0.005, true);
  draw("robot_estimate_cutoff_hz", o.robot_estimate_cutoff_hz, 10.0, 40.0);
  draw("robot_estimate_noise", o.robot_estimate_noise, 0.01, 0.1, true);
  draw("stiffness", o.stiffness, 100.0, 400.0, true);
  draw("damping_ratio", o.damping_ratio, 0.5, 1.0);
  draw("speed_scale", o.speed_scale, 0.2, 0.5);
  draw("contact_timeconst_scale", o.contact_timeconst_scale, 0.5, 2.0, true);
  draw("approach_speed_scale", o.approach_speed_scale, 0.5, 1.5);
  draw("force_scale", o.force_scale, 0.6, 1.3);
  draw("touch_wander_scale", o.touch_wander_scale, 0.6, 1.4);
  // A robot of its own: its model error is drawn from this (kept exact in a JSON number).
  o.robot_seed = seed & ((1ULL << 53) - 1);
  d.emplace_back("robot_seed", static_cast<double>(o.robot_seed));
  if (drawn) *drawn = d;
  return o;
}

}  // namespace proprio
