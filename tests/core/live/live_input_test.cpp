// The live-input adapter against what real streams do: reordered and extra joints, missing
// velocity, repeated and backward time, gaps, an external-torque stream that stops.
#include "proprio/core/live_input.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "proprio/core/error.h"

namespace proprio {
namespace {

class LiveInputTest : public ::testing::Test {
 protected:
  const RobotModel model = RobotModel::load("iiwa14");
  // Model-order values j+1 (position), 10(j+1) (velocity), 100(j+1) (effort).
  std::vector<double> pos, vel, eff;
  std::vector<std::string> names;
  void SetUp() override {
    for (int j = 0; j < 7; ++j) {
      pos.push_back(j + 1.0);
      vel.push_back(10.0 * (j + 1));
      eff.push_back(100.0 * (j + 1));
      names.push_back("iiwa_joint_" + std::to_string(j + 1));
    }
  }
  void expectModelOrder(const Sample& s) {
    for (int j = 0; j < 7; ++j) {
      EXPECT_EQ(s.q[j], j + 1.0);
      EXPECT_EQ(s.tau[j], 100.0 * (j + 1));
    }
  }
};

TEST_F(LiveInputTest, MapsIiwaStackNamesByTrailingNumber) {
  LiveInput in(model);
  const LiveVerdict v = in.jointState(1.0, names, pos, vel, eff);
  EXPECT_TRUE(v.accept);
  EXPECT_FALSE(v.has_issue);
  expectModelOrder(in.sample());
  EXPECT_TRUE(in.sample().has_dq);
  EXPECT_EQ(in.sample().dq[6], 70.0);
}

TEST_F(LiveInputTest, ReordersShuffledAndExtraJointsAndReportsOnce) {
  LiveInput in(model);
  // Reversed order plus two gripper joints in front.
  std::vector<std::string> n{"finger_1", "finger_2"};
  std::vector<double> p{9, 9}, v{9, 9}, e{9, 9};
  for (int j = 6; j >= 0; --j) {
    n.push_back(names[j]);
    p.push_back(pos[j]);
    v.push_back(vel[j]);
    e.push_back(eff[j]);
  }
  // "finger_1" ends in 1 too: ambiguous, so the user must name the joints.
  LiveVerdict r = in.jointState(1.0, n, p, v, e);
  EXPECT_FALSE(r.accept);
  EXPECT_EQ(r.issue, InputIssue::kUnmappedJoints);
  n[0] = "finger_left";
  n[1] = "finger_right";
  r = in.jointState(1.001, n, p, v, e);
  ASSERT_TRUE(r.accept);
  EXPECT_EQ(r.issue, InputIssue::kJointOrder);
  EXPECT_TRUE(r.first);
  expectModelOrder(in.sample());
  r = in.jointState(1.002, n, p, v, e);
  EXPECT_TRUE(r.accept);
  EXPECT_FALSE(r.first);  // logged once
  EXPECT_EQ(in.count(InputIssue::kJointOrder), 2u);
}

TEST_F(LiveInputTest, ConfiguredNamesWin) {
  LiveInputOptions o;
  for (int j = 0; j < 7; ++j) o.joint_names.push_back("a" + std::to_string(7 - j));
  LiveInput in(model, o);
  std::vector<std::string> n;
  for (int j = 0; j < 7; ++j) n.push_back("a" + std::to_string(j + 1));
  // Model joint j is message joint "a(7-j)" = index 6-j.
  ASSERT_TRUE(in.jointState(1.0, n, pos, vel, eff).accept);
  EXPECT_EQ(in.sample().q[0], 7.0);
  EXPECT_EQ(in.sample().q[6], 1.0);
  o.joint_names.pop_back();
  EXPECT_THROW(LiveInput(model, o), Error);
}

TEST_F(LiveInputTest, MissingJointIsDroppedWithMessage) {
  std::vector<std::string> n(names.begin(), names.begin() + 6);
  EXPECT_THROW(JointMapping::build(model.jointNames(), n), Error);
  try {
    JointMapping::build(model.jointNames(), n);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("model joint 7"), std::string::npos) << e.what();
  }
  LiveInput in(model);
  const LiveVerdict v = in.jointState(1.0, n, pos, vel, eff);
  EXPECT_FALSE(v.accept);
  EXPECT_EQ(v.issue, InputIssue::kUnmappedJoints);
}

TEST_F(LiveInputTest, MissingVelocityIsDerived) {
  LiveInput in(model);
  const LiveVerdict v = in.jointState(1.0, names, pos, {}, eff);
  EXPECT_TRUE(v.accept);
  EXPECT_EQ(v.issue, InputIssue::kMissingVelocity);
  EXPECT_FALSE(in.sample().has_dq);
}

TEST_F(LiveInputTest, ShortOrNonFiniteFieldsAreDropped) {
  LiveInput in(model);
  std::vector<double> short_eff(eff.begin(), eff.begin() + 5);
  EXPECT_EQ(in.jointState(1.0, names, pos, vel, short_eff).issue, InputIssue::kWrongSize);
  std::vector<double> bad = pos;
  bad[3] = std::nan("");
  const LiveVerdict v = in.jointState(1.0, names, bad, vel, eff);
  EXPECT_FALSE(v.accept);
  EXPECT_EQ(v.issue, InputIssue::kNonFinite);
  // Unnamed messages must have exactly the model's joints.
  EXPECT_EQ(in.jointState(1.0, {}, short_eff, {}, short_eff).issue, InputIssue::kWrongSize);
  EXPECT_TRUE(in.jointState(1.0, {}, pos, vel, eff).accept);
}

TEST_F(LiveInputTest, TimeRepeatsBackwardsAndGaps) {
  LiveInput in(model);
  EXPECT_FALSE(in.jointState(1.0, names, pos, vel, eff).reset);
  LiveVerdict v = in.jointState(1.0, names, pos, vel, eff);
  EXPECT_FALSE(v.accept);
  EXPECT_EQ(v.issue, InputIssue::kDuplicateTime);
  v = in.jointState(0.9, names, pos, vel, eff);  // late: overtaken by the message at 1.0
  EXPECT_FALSE(v.accept);
  EXPECT_EQ(v.issue, InputIssue::kLate);
  v = in.jointState(0.5, names, pos, vel, eff);  // a bag loop
  EXPECT_TRUE(v.accept);
  EXPECT_TRUE(v.reset);
  EXPECT_EQ(v.issue, InputIssue::kTimeBackwards);
  v = in.jointState(0.501, names, pos, vel, eff);
  EXPECT_TRUE(v.accept);
  EXPECT_FALSE(v.reset);
  v = in.jointState(2.0, names, pos, vel, eff);  // a restarted publisher
  EXPECT_TRUE(v.reset);
  EXPECT_EQ(v.issue, InputIssue::kGap);
  EXPECT_EQ(in.accepted(), 4u);
}

TEST_F(LiveInputTest, ExternalTorqueIsAttachedWhileFresh) {
  LiveInputOptions o;
  o.expect_external_torque = true;
  LiveInput in(model, o);
  std::vector<double> ext{1, 2, 3, 4, 5, 6, 7};
  std::vector<std::string> rev(names.rbegin(), names.rend());
  std::vector<double> ext_rev(ext.rbegin(), ext.rend());
  EXPECT_TRUE(in.externalTorque(1.0, rev, ext_rev).accept);
  LiveVerdict v = in.jointState(1.001, names, pos, vel, eff);
  EXPECT_FALSE(v.has_issue);
  ASSERT_TRUE(in.sample().has_tau_ext_robot);
  EXPECT_EQ(in.sample().tau_ext_robot[0], 1.0);
  EXPECT_EQ(in.sample().tau_ext_robot[6], 7.0);
  v = in.jointState(1.2, names, pos, vel, eff);
  EXPECT_FALSE(in.sample().has_tau_ext_robot);
  EXPECT_EQ(v.issue, InputIssue::kExternalTorqueStale);
  std::vector<double> bad = ext;
  bad[0] = INFINITY;
  EXPECT_EQ(in.externalTorque(1.3, names, bad).issue, InputIssue::kExternalTorqueBad);
}

TEST(InputIssue, EveryIssueHasNameAndDescription) {
  for (int i = 0; i < kInputIssueCount; ++i) {
    const auto issue = static_cast<InputIssue>(i);
    EXPECT_STRNE(toString(issue), "unknown");
    EXPECT_STRNE(describe(issue), "unknown");
  }
}

}  // namespace
}  // namespace proprio
