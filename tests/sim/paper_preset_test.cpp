// The paper preset's recordings: the paper's six kinds and durations in parts of at most 5
// minutes, each part its own seed and trajectory ids; the two-contact kinds after them without
// moving their seeds.
#include "proprio/sim/paper_preset.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "proprio/sim/simulator.h"

namespace proprio {
namespace {

TEST(PaperPreset, TheSixKindsWithThePapersDurations) {
  const std::vector<PresetPart> parts = paperPreset(7);
  ASSERT_EQ(parts.size(), 23u);
  std::map<std::string, double> minutes;
  std::set<std::string> names;
  for (size_t i = 0; i < parts.size(); ++i) {
    const PresetPart& p = parts[i];
    minutes[p.scenario] += p.duration_s / 60.0;
    EXPECT_LE(p.duration_s, 300.0 + 1e-9) << p.name;
    EXPECT_EQ(p.seed, 7u + i);
    EXPECT_EQ(p.first_traj_id, 100000LL * static_cast<long long>(i + 1));
    EXPECT_TRUE(names.insert(p.name).second) << p.name;
  }
  const std::map<std::string, double> paper = {{"mixed", 15},        {"free", 3},
                                               {"soft_dynamic", 16}, {"hard_dynamic", 13},
                                               {"hard_static", 26},  {"static_load", 30}};
  ASSERT_EQ(minutes.size(), paper.size());
  for (const auto& [kind, m] : paper) EXPECT_NEAR(minutes.at(kind), m, 1e-9) << kind;
  EXPECT_EQ(parts.front().name, "mixed_01");
  EXPECT_EQ(parts.back().name, "static_load_06");
}

TEST(PaperPreset, TwoContactKindsComeAfterWithoutMovingTheSix) {
  const std::vector<PresetPart> six = paperPreset(3), more = paperPreset(3, 7.0);
  ASSERT_EQ(more.size(), six.size() + 4);  // 7 min each: two parts of 3.5 min
  for (size_t i = 0; i < six.size(); ++i) {
    EXPECT_EQ(more[i].name, six[i].name);
    EXPECT_EQ(more[i].seed, six[i].seed);
    EXPECT_EQ(more[i].duration_s, six[i].duration_s);
  }
  const std::vector<std::string> scenarios = scenarioNames();
  for (size_t i = six.size(); i < more.size(); ++i) {
    EXPECT_TRUE(more[i].scenario == "two_push" || more[i].scenario == "post_push");
    EXPECT_NEAR(more[i].duration_s, 210.0, 1e-9);
    EXPECT_NE(std::find(scenarios.begin(), scenarios.end(), more[i].scenario), scenarios.end());
  }
  EXPECT_EQ(more[six.size()].name, "two_push_01");
  EXPECT_EQ(more.back().name, "post_push_02");
}

}  // namespace
}  // namespace proprio
