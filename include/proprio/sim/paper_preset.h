// The paper-sized corpus (`proprio simulate --preset paper`): which recordings, how long, with
// which seeds and trajectory ids.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace proprio {

/// One recording of the preset.
struct PresetPart {
  std::string scenario;
  std::string name;         ///< its directory's name, e.g. "hard_static_03"
  double duration_s = 0.0;  ///< its length, s
  std::uint64_t seed = 0;   ///< the simulation's seed
  long long first_traj_id = 0;
};

/// The preset's recordings: the paper's six kinds with its durations (mixed 15 min, free 3,
/// soft_dynamic 16, hard_dynamic 13, hard_static 26, static_load 30), each in parts of at most
/// 5 minutes; with several_min > 0 also that many minutes each of two_push and post_push (two
/// contacts at once), after the six, so that the six's parts keep their seeds. Part i gets seed
/// (seed + i) and trajectory ids from 100000·(i + 1).
/// @param seed the first part's seed
/// @param several_min minutes of each two-contact scenario (0: none)
/// @return the parts in order
std::vector<PresetPart> paperPreset(std::uint64_t seed, double several_min = 0.0);

}  // namespace proprio
