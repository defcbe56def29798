// The localizers' options are checked once, when a localizer is built: a bad field is refused by
// name instead of turning into NaN estimates.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "proprio/core/error.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/localization/localization.h"
#include "support/helpers.h"

namespace proprio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The message checkOptions gives for o, or "" when it accepts them.
std::string refusal(const LocalizerOptions& o, int dof = 7) {
  return test::errorOf([&] { checkOptions(o, dof); });
}

struct Field {
  const char* name;
  std::function<void(LocalizerOptions&, double)> set;
  double bad;  // a finite value the rule refuses
};

std::vector<Field> fields() {
  return {
      {"min_torque_nm", [](LocalizerOptions& o, double v) { o.min_torque_nm = v; }, -1.0},
      {"paper.direct_evaluations",
       [](LocalizerOptions& o, double v) { o.paper.direct_evaluations = static_cast<int>(v); },
       0.0},
      {"paper.local_box", [](LocalizerOptions& o, double v) { o.paper.local_box = v; }, 0.0},
      {"surface.grid_spacing_m",
       [](LocalizerOptions& o, double v) { o.surface.grid_spacing_m = v; }, 1e-4},
      {"surface.refine_step_m", [](LocalizerOptions& o, double v) { o.surface.refine_step_m = v; },
       0.0},
      {"surface.friction", [](LocalizerOptions& o, double v) { o.surface.friction = v; }, -0.1},
      {"surface.tangential_penalty",
       [](LocalizerOptions& o, double v) { o.surface.tangential_penalty = v; }, -1},
      {"ambiguity_ratio", [](LocalizerOptions& o, double v) { o.ambiguity_ratio = v; }, -1.0},
      {"link_choice.distal_floor_nm",
       [](LocalizerOptions& o, double v) { o.link_choice.distal_floor_nm = v; }, -0.3},
      {"surface.warm_radius_m", [](LocalizerOptions& o, double v) { o.surface.warm_radius_m = v; },
       -0.1},
      {"link_choice.tolerance", [](LocalizerOptions& o, double v) { o.link_choice.tolerance = v; },
       -4.0},
      {"noise.min_joint_nm", [](LocalizerOptions& o, double v) { o.noise.min_joint_nm = v; }, -1},
      {"noise.relative", [](LocalizerOptions& o, double v) { o.noise.relative = v; }, -0.05},
      {"surface.posterior_temperature",
       [](LocalizerOptions& o, double v) { o.surface.posterior_temperature = v; }, -8.0},
      {"link_choice.temperature",
       [](LocalizerOptions& o, double v) { o.link_choice.temperature = v; }, 0.0},
      {"surface.force_scale_n", [](LocalizerOptions& o, double v) { o.surface.force_scale_n = v; },
       -5.0},
  };
}

TEST(LocalizerOptions, DefaultsAreAccepted) {
  EXPECT_EQ(refusal(LocalizerOptions{}), "");
  LocalizerOptions o;
  o.noise.joint_nm = JointVector::Constant(7, 0.1);
  o.surface.force_scale_n = 0.0;  // 0 switches the prior off: allowed
  o.surface.friction = 0.0;
  o.surface.posterior_temperature = 0.0;
  EXPECT_EQ(refusal(o), "");
}

TEST(LocalizerOptions, EachFieldIsRefusedByNameWithItsValue) {
  for (const Field& f : fields()) {
    SCOPED_TRACE(f.name);
    LocalizerOptions bad;
    f.set(bad, f.bad);
    const std::string why = refusal(bad);
    EXPECT_NE(why.find(std::string("option ") + f.name + " must be"), std::string::npos) << why;
    if (f.name != std::string("paper.direct_evaluations")) {  // an int: no NaN
      LocalizerOptions nan;
      f.set(nan, kNaN);
      const std::string nan_why = refusal(nan);
      EXPECT_NE(nan_why.find(f.name), std::string::npos) << nan_why;
      EXPECT_NE(nan_why.find("got nan"), std::string::npos) << nan_why;
    }
  }
}

TEST(LocalizerOptions, JointNoiseIsCheckedPerJoint) {
  LocalizerOptions o;
  o.noise.joint_nm = JointVector::Constant(6, 0.1);
  EXPECT_NE(refusal(o).find("noise.joint_nm has 6 values, the robot 7 joints"), std::string::npos);
  o.noise.joint_nm = JointVector::Constant(7, 0.1);
  o.noise.joint_nm[3] = -0.2;
  EXPECT_NE(refusal(o).find("joint 4"), std::string::npos) << refusal(o);
  o.noise.joint_nm[3] = 0.0;  // lifted to noise.min_joint_nm
  EXPECT_EQ(refusal(o), "");
  o.noise.min_joint_nm = 0.0;  // nothing lifts it: a division by zero
  EXPECT_NE(refusal(o).find("joint 4"), std::string::npos) << refusal(o);
}

TEST(LocalizerOptions, EveryLocalizerRefusesThemWhenBuilt) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions bad;
  bad.surface.force_scale_n = kNaN;
  EXPECT_THROW(SurfaceLocalizer(model, bad), Error);
  EXPECT_THROW(PaperLocalizer(model, bad), Error);
  EventLocalizerOptions eo;
  eo.localizer = bad;
  const JointVector th = JointVector::Constant(7, 1.0);
  EXPECT_THROW(EventLocalizer(model, th, eo), Error);
  eo.method = LocalizationMethod::kPaper;
  EXPECT_THROW(EventLocalizer(model, th, eo), Error);
}

TEST(EventLocalizerOptions, PeriodsWindowsAndThresholdsAreChecked) {
  const JointVector th = JointVector::Constant(7, 1.0);
  auto refused = [&](const EventLocalizerOptions& o, const JointVector& t) {
    return test::errorOf([&] { checkOptions(o, t, 7); });
  };
  EXPECT_EQ(refused(EventLocalizerOptions{}, th), "");
  EventLocalizerOptions o;
  o.period_s = 0.0;
  EXPECT_NE(refused(o, th).find("period_s"), std::string::npos);
  o = {};
  o.baseline.window_s = kNaN;
  EXPECT_NE(refused(o, th).find("baseline.window_s"), std::string::npos);
  o = {};
  o.rise.window_s = -0.2;
  EXPECT_NE(refused(o, th).find("rise.window_s"), std::string::npos);
  o = {};
  o.method = LocalizationMethod::kEvent;  // offline only; the stream would run the surface method
  EXPECT_NE(refused(o, th).find("method 'event'"), std::string::npos);
  o.method = LocalizationMethod::kTrack;
  EXPECT_EQ(refused(o, th), "");
  EXPECT_NE(refused({}, JointVector::Constant(6, 1.0)).find("6 thresholds"), std::string::npos);
  JointVector zero = th;
  zero[6] = 0.0;
  EXPECT_NE(refused({}, zero).find("threshold of joint 7"), std::string::npos);
}

TEST(SurfaceLocalizer, SetJointNoiseRefusesABadNoiseAndKeepsTheOld) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions o;
  o.noise.min_joint_nm = 0.0;
  SurfaceLocalizer loc(model, o);
  JointVector q = JointVector::Zero(7), tau = JointVector::Zero(7);
  q << 0.3, 0.6, -0.2, -1.2, 0.4, 0.8, 0.1;
  tau << 4.0, -6.0, 2.0, 5.0, -1.0, 0.5, 0.1;
  ASSERT_TRUE(loc.setJointNoise(JointVector::Constant(7, 0.2)));
  const ContactEstimate before = loc.estimate(q, tau);
  ASSERT_TRUE(before.valid);
  JointVector bad = JointVector::Constant(7, 0.2);
  for (double v : {kNaN, -0.1, 0.0}) {
    bad[2] = v;
    EXPECT_FALSE(loc.setJointNoise(bad)) << v;
  }
  EXPECT_FALSE(loc.setJointNoise(JointVector::Constant(6, 0.2)));
  const ContactEstimate after = loc.estimate(q, tau);
  EXPECT_EQ(after.link, before.link);
  EXPECT_EQ(after.point, before.point);
  EXPECT_EQ(after.force, before.force);
  EXPECT_TRUE(std::isfinite(after.link_probability[static_cast<size_t>(after.link - 1)]));
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// The smallest set holding the coverage, most probable first; ties in link order; NaN and
// negative probabilities count as none; no probability, no set.
TEST(LinkSet, HoldsTheCoverageWithTheFewestLinks) {
  std::array<double, kMaxDof> p{};
  p[0] = 0.05;
  p[1] = 0.5;
  p[2] = 0.3;
  p[3] = 0.15;
  std::array<int, kMaxDof> set{};
  ASSERT_EQ(linkSet(p, 7, 0.9, set), 3);
  EXPECT_EQ(set[0], 2);
  EXPECT_EQ(set[1], 3);
  EXPECT_EQ(set[2], 4);
  EXPECT_EQ(linkSet(p, 7, 0.5, set), 1);
  EXPECT_EQ(linkSet(p, 7, 1.0, set), 4);
  p[4] = std::numeric_limits<double>::quiet_NaN();
  p[5] = -1.0;
  EXPECT_EQ(linkSet(p, 7, 1.0, set), 4);
  std::array<double, kMaxDof> tie{};
  tie[4] = 0.5;
  tie[1] = 0.5;
  ASSERT_EQ(linkSet(tie, 7, 0.6, set), 2);
  EXPECT_EQ(set[0], 2);
  EXPECT_EQ(set[1], 5);
  EXPECT_EQ(linkSet(std::array<double, kMaxDof>{}, 7, 0.9, set), 0);
}

}  // namespace
}  // namespace proprio
