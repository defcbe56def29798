// A seeded split of recordings by trajectory (never by frame): the same trajectory always lands
// in the same part, whichever program asks (learning, calibration).
#pragma once

#include <cstdint>
#include <string>

namespace proprio::split {

inline std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// FNV-1a: a stable hash of a recording's name.
inline std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

/// A number in [0, 1) for trajectory `traj` of the recording named `recording` (ids may repeat
/// across recordings).
inline double unitOf(const std::string& recording, long long traj, std::uint64_t seed) {
  const std::uint64_t key =
      fnv1a(recording) ^ splitmix64(static_cast<std::uint64_t>(traj)) ^ (seed * 0x9e37ULL);
  return static_cast<double>(splitmix64(key) >> 11) * (1.0 / 9007199254740992.0);
}

}  // namespace proprio::split
