#include "proprio/sim/paper_preset.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace proprio {

std::vector<PresetPart> paperPreset(std::uint64_t seed, double several_min) {
  std::vector<std::pair<std::string, double>> kinds = {{"mixed", 15},        {"free", 3},
                                                       {"soft_dynamic", 16}, {"hard_dynamic", 13},
                                                       {"hard_static", 26},  {"static_load", 30}};
  if (several_min > 0.0) {
    kinds.emplace_back("two_push", several_min);
    kinds.emplace_back("post_push", several_min);
  }
  std::vector<PresetPart> parts;
  for (const auto& [scenario, minutes] : kinds) {
    const int count = std::max(1, static_cast<int>(std::ceil(minutes / 5.0)));
    for (int i = 0; i < count; ++i) {
      char name[64];
      std::snprintf(name, sizeof name, "%s_%02d", scenario.c_str(), i + 1);
      parts.push_back({scenario, name, minutes * 60.0 / count,
                       seed + static_cast<std::uint64_t>(parts.size()),
                       100000LL * static_cast<long long>(parts.size() + 1)});
    }
  }
  return parts;
}

}  // namespace proprio
