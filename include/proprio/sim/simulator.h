// A MuJoCo simulation of a torque-sensing arm with labelled collisions: the paper's kinds of
// recording (free motion, hard static, hard dynamic, soft dynamic, static load, mixed) plus
// guided (intended) contacts, written as recordings of ../shared/DATASET.md with exact ground
// truth from the simulator's own contacts.
//
// The simulated robot is the nominal model with a model error (masses, centres of mass, an
// optional payload), under joint impedance control with gravity compensation from the nominal
// model, tracking random smooth point-to-point trajectories inside the limits and free of
// self-collision. Its sensors read like the real robot's: link-side joint torque with noise,
// offset and gear ripple; quantised encoders; the controller's own τ_ext estimate.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "proprio/core/reaction.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"

namespace proprio {

struct SimulationOptions {
  /// free, hard_static, hard_dynamic, soft_dynamic, clamp, static_load, mixed, guided,
  /// force_push (a force at a body-fixed point of a link, no obstacle), touch (a person's touch
  /// on the arm holding its pose: a body-fixed point, the force's direction wandering;
  /// docs/design/simulator.md).
  std::string scenario = "mixed";
  double duration_s = 120.0;
  std::uint64_t seed = 1;
  /// Physics and control rate; a step is divided (up to 64 substeps) where the impedance law
  /// would diverge at the arm's pose, and the recording's notes say so.
  double physics_rate_hz = 1000.0;
  /// Output rate; the physics rate divided by a whole number (100 Hz as the paper, up to 1 kHz).
  double output_rate_hz = 1000.0;

  // Control: joint impedance with gravity compensation and feed-forward from the nominal model.
  double stiffness = 200.0;    ///< N·m/rad, every joint (the paper's)
  double damping_ratio = 0.7;  ///< of each joint's own inertia at the home pose
  double speed_scale = 0.35;   ///< fraction of the velocity and acceleration limits used

  // Sensors.
  double torque_noise = 0.05;              ///< N·m, standard deviation, white
  double torque_offset = 0.1;              ///< N·m, per-joint constant offset drawn in ±this
  double ripple_amplitude = 0.05;          ///< N·m, gear ripple sin(ripple_periods · q)
  double ripple_periods = 100.0;           ///< ripple periods per radian of joint motion
  double encoder_bits = 20.0;              ///< encoder resolution 2π / 2^bits rad
  double velocity_noise = 0.002;           ///< rad/s, standard deviation of the measured dq
  bool with_velocity = true;               ///< write dq (else leave it empty, as FRI gives none)
  double robot_estimate_cutoff_hz = 20.0;  ///< low-pass of the emulated tau_ext_robot
  double robot_estimate_noise = 0.05;      ///< N·m

  // Model error of the simulated robot against the nominal model (fixed by robot_seed: one
  // physical robot across every recording of a corpus).
  double mass_error = 0.03;    ///< relative, each link's mass scaled by 1 + U(−e, e)
  double com_error_m = 0.003;  ///< each centre of mass moved by U(−e, e) per axis
  double payload_kg = 0.0;     ///< unmodelled point mass at the flange
  std::uint64_t robot_seed = 0;

  // Contacts.
  double contact_gap_s = 2.5;  ///< mean free time between two contact episodes
  /// Scales the obstacles' contact time constant (MuJoCo solref; stiffness ∝ 1 / scale²).
  double contact_timeconst_scale = 1.0;
  /// Scales the moving objects' approach speeds (how fast a strike's force rises).
  double approach_speed_scale = 1.0;
  /// Scales the episodes' force levels (the force cap and the 10-150 N range of a push).
  double force_scale = 1.0;
  /// Scales a touch's wander, the largest tilt of its force from the inward normal (10-25°).
  double touch_wander_scale = 1.0;
  long long first_traj_id = 1;  ///< trajectory ids start here (presets concatenate)
  /// Called with the fraction done, about every 1 % (may be empty).
  std::function<void(double)> progress;
  /// Called with every output sample as it is produced, with its ground truth as the physics
  /// sees it (event ids are renumbered in the returned recording), for online use (may be empty).
  std::function<void(const Sample&, const TruthSample&)> on_sample;
  /// Closed loop (`proprio simulate --react`): called with every output sample after
  /// on_sample, and the controller's own position reference then (its q_cmd); the command it
  /// returns (null: none) replaces the controller's, blended by its `blend`, from the next
  /// physics step until the next output sample. With a hook an obstacle that would appear
  /// inside the arm is dropped and a moving object presses toward its strike point fixed in the
  /// world (docs/design/reaction.md). Empty: the open loop, exactly as before.
  std::function<const ReactionCommand*(const Sample&, const JointVector& q_cmd)> react;
};

/// What randomize() drew, by option name (SimulationOptions' field names), for meta.json.
using Randomization = decltype(RecordingMeta::randomization);

/// `base` with the robot, its sensors, its controller and the contacts drawn at random
/// (docs/design/simulator.md gives the ranges): model error (mass, centre of mass, an unmodelled
/// payload, a robot of its own), torque noise, offset and ripple, velocity noise, the emulated
/// robot estimate's cut-off and noise, joint stiffness and damping, speed, contact stiffness,
/// approach speeds and force levels.
/// @param base the options drawn around
/// @param seed the draw's seed (the same seed, the same draw)
/// @param[out] drawn if given, what was drawn, for meta.json
/// @return the drawn options
SimulationOptions randomize(const SimulationOptions& base, std::uint64_t seed,
                            Randomization* drawn = nullptr);

/// @return the scenario names simulate() accepts
std::vector<std::string> scenarioNames();

/// Checks every field of a SimulationOptions (simulate calls it): the scenario's name, rates
/// that divide, finite non-negative noises and errors, positive scales, a duration within
/// (0, 1e6] s.
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const SimulationOptions& options);

/// Runs one simulation.
/// @param nominal the robot (the simulated one differs from it by the options' model error)
/// @param robot_name what meta.json names as the robot
/// @param options scenario, duration, seed, rates, sensors, contacts, closed-loop hook
/// @return the labelled recording
/// @throws proprio::Error on bad options (unknown scenario, a rate that does not divide the
///   physics rate, ...)
Recording simulate(const RobotModel& nominal, const std::string& robot_name,
                   const SimulationOptions& options);

}  // namespace proprio
