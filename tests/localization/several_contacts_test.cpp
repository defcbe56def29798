// Several contacts against touches of known points and forces: a second touch beginning while a
// first one lasts, on an arm holding its pose, each force's direction wandering.
#include "proprio/localization/several_contacts.h"

#include <gtest/gtest.h>

#include <random>

#include "localization/pushes.h"
#include "proprio/core/error.h"

namespace proprio {
namespace {

// A touch's force at time s: 20–60 N about the inward normal, tilted up to 20° and turning.
struct Wander {
  double f, f1, f2, ph;
  Eigen::Vector3d n, u1, u2;
  Eigen::Vector3d at(double s) const {
    const double tilt = 20.0 * M_PI / 180.0 * (0.5 - 0.5 * std::cos(2 * M_PI * f1 * s + ph));
    const double turn = 2 * M_PI * f2 * s;
    return f * (-std::cos(tilt) * n + std::sin(tilt) * (std::cos(turn) * u1 + std::sin(turn) * u2));
  }
};

Wander randomWander(std::mt19937_64& rng, const Eigen::Vector3d& n) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Eigen::Vector3d u1 = n.unitOrthogonal();
  return {20.0 + 40.0 * u(rng), 0.5 + u(rng), 0.3 + 0.5 * u(rng), 2 * M_PI * u(rng), n, u1,
          n.cross(u1)};
}

struct TwoTouches {
  JointVector q;
  std::array<int, 2> link{};
  std::array<Eigen::Vector3d, 2> point;  // base frame
  std::vector<double> t;
  std::vector<JointVector> tau;
};

// The first touch from 0 s, the second (when link2 > 0) from `second_s`, both to `end_s`, at
// 1 kHz with white noise `noise` N·m.
TwoTouches makeTouches(const RobotModel& model, std::mt19937_64& rng, int link1, int link2,
                       double second_s, double end_s, double noise) {
  TwoTouches out;
  const test::Push a = test::randomPush(model, rng, link1);
  out.q = a.q;
  Dynamics dyn(model);
  std::array<test::Push, 2> push{a, a};
  if (link2 > 0) push[1] = test::randomPush(model, rng, link2);  // its point, moved to a's pose
  dyn.updateKinematics(out.q);
  std::array<PointJacobian, 2> J;
  std::array<Wander, 2> w;
  const int touches = link2 > 0 ? 2 : 1;
  for (int k = 0; k < touches; ++k) {
    const auto kk = static_cast<size_t>(k);
    const int link = k == 0 ? link1 : link2;
    out.link[kk] = link;
    const Eigen::Matrix3d R = dyn.linkRotation(link);
    out.point[kk] = dyn.linkPosition(link) + R * push[kk].p_L;
    dyn.pointJacobianWorld(link, out.point[kk], J[kk]);
    w[kk] = randomWander(rng, R * push[kk].n_L);
  }
  std::normal_distribution<double> gauss(0.0, noise);
  for (int i = 0; i < static_cast<int>(end_s * 1000.0); ++i) {
    const double s = i / 1000.0;
    JointVector tau = J[0].transpose() * w[0].at(s);
    if (touches == 2 && s >= second_s) tau += J[1].transpose() * w[1].at(s - second_s);
    for (int j = 0; j < tau.size(); ++j) tau[j] += gauss(rng);
    out.t.push_back(s);
    out.tau.push_back(tau);
  }
  return out;
}

ContactEstimate estimate(SeveralContacts& several, const TwoTouches& touches) {
  several.start(1000.0);
  for (size_t i = 0; i < touches.t.size(); ++i)
    several.update(touches.t[i], touches.q, touches.tau[i]);
  return several.estimate(touches.t.back(), touches.tau.back());
}

// With the first contact known, the tracker finds the second one in what the first cannot
// explain: its χ² grows as the noise model expects, where the tracker that knows nothing of the
// first fits one point to two and its χ² grows tens of times faster.
TEST(ContactTracker, AKnownContactIsProjectedOut) {
  const RobotModel model = RobotModel::load("iiwa14");
  ContactTracker tracker(model);
  tracker.setJointNoise(JointVector::Constant(7, 0.05));
  std::mt19937_64 rng(11);
  int right = 0;
  for (int i = 0; i < 6; ++i) {
    const TwoTouches t = makeTouches(model, rng, 7, 5, 0.0, 1.0, 0.02);
    Dynamics dyn(model);
    dyn.updateKinematics(t.q);
    const Eigen::Vector3d p1_L =
        dyn.linkRotation(7).transpose() * (t.point[0] - dyn.linkPosition(7));
    double rate[2];
    ContactEstimate e;
    for (int known = 0; known < 2; ++known) {
      ASSERT_TRUE(tracker.setKnownContact(known ? 7 : 0, p1_L));
      tracker.start(1000.0);
      for (const JointVector& tau : t.tau) tracker.update(t.q, tau);
      tracker.flush();
      double dof = 0.0;
      for (size_t b = 0; b < tracker.historySize(); ++b) dof += tracker.history(b).dof;
      rate[known] = tracker.history(tracker.historySize() - 1).cost_min / dof;
      e = tracker.estimate(t.q, t.tau.back());
    }
    EXPECT_LT(rate[1], 2.0);
    EXPECT_GT(rate[0], 10.0 * rate[1]);
    right += e.link == 5 && (e.point - t.point[1]).norm() < 0.02;
  }
  EXPECT_GE(right, 5);
  EXPECT_FALSE(tracker.setKnownContact(8, Eigen::Vector3d::Zero()));
  EXPECT_FALSE(tracker.setKnownContact(5, Eigen::Vector3d::Constant(NAN)));
}

// A second touch 0.4 s into a first one: reported as two, the second's start at the change
// point. Where the torques can tell them apart (the joints that see them outnumber their forces'
// torque directions: here, one of them on link 7) each is on its link and placed within
// centimetres; where they cannot (links 6 and 4: six joints, six force components) it says so
// and gives no points.
TEST(SeveralContacts, ReportsASecondContactWhereOneDoesNotExplainTheTorques) {
  const RobotModel model = RobotModel::load("iiwa14");
  SeveralContacts several(model);
  ASSERT_TRUE(several.setJointNoise(JointVector::Constant(7, 0.05)));
  std::mt19937_64 rng(12);
  const std::array<std::array<int, 2>, 4> pairs{{{7, 5}, {6, 4}, {5, 7}, {7, 4}}};
  int reported = 0, right = 0, separable = 0, placed = 0, onset = 0;
  Dynamics dyn(model);
  for (int i = 0; i < 12; ++i) {
    const auto& links = pairs[static_cast<size_t>(i % 4)];
    const TwoTouches t = makeTouches(model, rng, links[0], links[1], 0.4, 1.4, 0.02);
    dyn.updateKinematics(t.q);
    const bool truth_separable = separableContacts(dyn, links[0], t.point[0], links[1], t.point[1]);
    EXPECT_EQ(truth_separable, links[0] == 7 || links[1] == 7);
    const ContactEstimate e = estimate(several, t);
    ASSERT_TRUE(e.valid);
    if (e.n_contacts != 2) continue;
    ++reported;
    EXPECT_EQ(e.contacts[0].id, 1);
    EXPECT_EQ(e.contacts[1].id, 2);
    EXPECT_NEAR(e.contacts[0].t_start, 0.0, 1e-9);
    EXPECT_EQ(e.contacts[1].t_start, several.lastTest().t_change);
    onset += std::abs(e.contacts[1].t_start - 0.4) < 0.1;
    const bool both = e.contacts[0].link == links[0] && e.contacts[1].link == links[1];
    right += truth_separable ? e.separable && both : !e.separable;
    if (!e.separable) {
      EXPECT_FALSE(e.contacts[1].point.allFinite());
      continue;
    }
    ++separable;
    EXPECT_GE(e.contacts[1].t_peak, e.contacts[1].t_start);
    placed += (e.contacts[0].point - t.point[0]).norm() < 0.02 &&
              (e.contacts[1].point - t.point[1]).norm() < 0.1;
    // The event's own point is one of its contacts'.
    EXPECT_TRUE(e.link == e.contacts[0].link || e.link == e.contacts[1].link);
  }
  EXPECT_GE(reported, 11);
  EXPECT_GE(onset, reported - 1) << "second contacts begun within 0.1 s of the truth";
  EXPECT_GE(right, 9) << "of " << reported;
  EXPECT_GE(placed, separable - 1) << "of " << separable;
}

// One touch, however its direction wanders, is one contact.
TEST(SeveralContacts, OneTouchIsOneContact) {
  const RobotModel model = RobotModel::load("iiwa14");
  SeveralContacts several(model);
  ASSERT_TRUE(several.setJointNoise(JointVector::Constant(7, 0.05)));
  std::mt19937_64 rng(13);
  int several_reported = 0;
  for (int i = 0; i < 16; ++i) {
    const TwoTouches t = makeTouches(model, rng, 4 + i % 4, 0, 0.0, 1.4, 0.02);
    const ContactEstimate e = estimate(several, t);
    ASSERT_TRUE(e.valid);
    several_reported += e.n_contacts >= 2;
  }
  EXPECT_LE(several_reported, 1);
  // With the test off, a second touch is not reported either.
  SeveralContactsOptions off;
  off.max_contacts = 1;
  SeveralContacts single(model, {}, off);
  const TwoTouches two = makeTouches(model, rng, 7, 5, 0.4, 1.4, 0.02);
  EXPECT_LT(estimate(single, two).n_contacts, 2);
}

TEST(SeveralContacts, RefusesBadOptions) {
  const RobotModel model = RobotModel::load("iiwa14");
  for (auto bad : {+[](SeveralContactsOptions& o) { o.max_contacts = 3; },
                   +[](SeveralContactsOptions& o) { o.max_contacts = 0; },
                   +[](SeveralContactsOptions& o) { o.max_chi2_rate = NAN; },
                   +[](SeveralContactsOptions& o) { o.min_blocks = 0; },
                   +[](SeveralContactsOptions& o) { o.occam_nats = -1.0; }}) {
    SeveralContactsOptions o;
    bad(o);
    EXPECT_THROW(SeveralContacts(model, {}, o), Error);
  }
}

}  // namespace
}  // namespace proprio
