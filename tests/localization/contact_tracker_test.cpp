// The contact tracker against touches of known point and force: a point fixed on a link of an
// arm holding its pose, the force's direction wandering around the inward normal.
#include "proprio/localization/contact_tracker.h"

#include <gtest/gtest.h>

#include <random>

#include "localization/pushes.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

struct Touch {
  test::Push push;
  std::vector<JointVector> tau;  // per sample, N·m
};

// A touch of `samples` at 1 kHz at randomPush's point and pose: 20–60 N, the direction tilted
// up to `wander_deg` from the inward normal and turning around it, with white noise `noise`.
Touch makeTouch(const RobotModel& model, std::mt19937_64& rng, int link, int samples,
                double wander_deg, double noise) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, noise);
  Touch t;
  t.push = test::randomPush(model, rng, link);
  Dynamics dyn(model);
  dyn.updateKinematics(t.push.q);
  PointJacobian J;
  dyn.pointJacobianWorld(link, t.push.point, J);
  const Eigen::Matrix3d R = dyn.linkRotation(link);
  const Eigen::Vector3d n = R * t.push.n_L;
  Eigen::Vector3d u1 = n.unitOrthogonal(), u2 = n.cross(u1);
  const double f = 20.0 + 40.0 * u(rng), w = wander_deg * M_PI / 180.0;
  const double f1 = 0.5 + u(rng), f2 = 0.3 + 0.5 * u(rng), ph = 2 * M_PI * u(rng);
  for (int i = 0; i < samples; ++i) {
    const double s = i / 1000.0;
    const double tilt = w * (0.5 - 0.5 * std::cos(2 * M_PI * f1 * s + ph));
    const double turn = 2 * M_PI * f2 * s;
    const Eigen::Vector3d F =
        f * (-std::cos(tilt) * n + std::sin(tilt) * (std::cos(turn) * u1 + std::sin(turn) * u2));
    JointVector tau = J.transpose() * F;
    for (int j = 0; j < tau.size(); ++j) tau[j] += gauss(rng);
    t.tau.push_back(tau);
  }
  return t;
}

ContactEstimate track(ContactTracker& tracker, const Touch& t) {
  tracker.start(1000.0);
  for (const JointVector& tau : t.tau) tracker.update(t.push.q, tau);
  tracker.flush();
  return tracker.estimate(t.push.q, t.tau.back());
}

// Links 4-7: four or more joints see the touch, and its wandering direction fills a 3-D
// subspace of their torques whose place gives the point; one second of samples pins it down on
// links 5-7 (RMS under 1.5 cm, most within millimetres). On link 4 (a 3-D subspace of R^4) the
// noise leaves a valley of a few centimetres, and the spread says so.
TEST(ContactTracker, FindsTheLinkAndPointOfAWanderingTouch) {
  const RobotModel model = RobotModel::load("iiwa14");
  ContactTracker tracker(model);
  tracker.setJointNoise(JointVector::Constant(7, 0.05));
  std::mt19937_64 rng(3);
  int right = 0, total = 0, within = 0;
  std::array<double, 8> err2{};
  std::array<int, 8> count{};
  for (int i = 0; i < 40; ++i) {
    const int link = 4 + i % 4;
    const Touch t = makeTouch(model, rng, link, 1000, 20.0, 0.02);
    const ContactEstimate e = track(tracker, t);
    ASSERT_TRUE(e.valid);
    ++total;
    right += e.link == link;
    const double err = (e.point - t.push.point).norm();
    err2[static_cast<size_t>(link)] += err * err;
    ++count[static_cast<size_t>(link)];
    within += err < std::max(2.0 * e.point_sd_m, 0.005);
    // The link frame's point is the base frame's, moved.
    Dynamics dyn(model);
    dyn.updateKinematics(t.push.q);
    EXPECT_LT((dyn.linkPosition(e.link) + dyn.linkRotation(e.link) * e.point_link - e.point).norm(),
              1e-9);
  }
  EXPECT_GE(right, 38) << total;
  for (int k = 5; k <= 7; ++k)
    EXPECT_LT(std::sqrt(err2[static_cast<size_t>(k)] / count[static_cast<size_t>(k)]), 0.015)
        << "link " << k;
  EXPECT_LT(std::sqrt(err2[4] / count[4]), 0.04);
  EXPECT_GE(within, 34) << "of " << total << " within twice the point's spread";
}

// The same touch with a fixed direction: one sample's information, repeated. The tracker may
// not be confident then: its link probabilities spread, or its point spread grows.
TEST(ContactTracker, AFixedDirectionLeavesTheMiddleLinksVague) {
  const RobotModel model = RobotModel::load("iiwa14");
  ContactTracker tracker(model);
  tracker.setJointNoise(JointVector::Constant(7, 0.05));
  std::mt19937_64 rng(5);
  double sd_fixed = 0.0, sd_wander = 0.0;
  for (int i = 0; i < 10; ++i) {
    std::mt19937_64 same = rng;
    const Touch fixed = makeTouch(model, same, 4, 1000, 0.0, 0.02);
    const Touch wander = makeTouch(model, rng, 4, 1000, 20.0, 0.02);
    sd_fixed += track(tracker, fixed).point_sd_m;
    sd_wander += track(tracker, wander).point_sd_m;
  }
  EXPECT_GT(sd_fixed, 2.0 * sd_wander);
}

// A young contact is judged at a temperature its few samples warrant: 200 ms of a touch hold
// 8 independent samples, and at the long contact's T the posterior is so flat that Occam's
// rule names a proximal link (seeds 11-14: 16-21 of 24 right against 11-15). Once the contact
// is long the temperature is the fixed one.
TEST(ContactTracker, AYoungContactIsJudgedAtItsOwnTemperature) {
  const RobotModel model = RobotModel::load("iiwa14");
  ContactTrackerOptions fixed_t;
  fixed_t.temperature_rate = 0.0;
  ContactTracker growing(model), fixed(model, fixed_t);
  const JointVector noise = JointVector::Constant(7, 0.2);
  growing.setJointNoise(noise);
  fixed.setJointNoise(noise);
  std::mt19937_64 rng(11);
  int right_growing = 0, right_fixed = 0;
  for (int i = 0; i < 24; ++i) {
    const int link = 4 + i % 4;
    const Touch t = makeTouch(model, rng, link, 200, 20.0, 0.2);
    right_growing += track(growing, t).link == link;
    right_fixed += track(fixed, t).link == link;
  }
  EXPECT_GE(right_growing, right_fixed + 4) << right_fixed;
  EXPECT_GE(right_growing, 15);
  // 2 s: 80 independent samples, T = min(0.7 × 80, 32) = 32 for both.
  const Touch long_touch = makeTouch(model, rng, 5, 2000, 20.0, 0.1);
  const ContactEstimate a = track(growing, long_touch), b = track(fixed, long_touch);
  for (int k = 0; k < 7; ++k)
    EXPECT_EQ(a.link_probability[static_cast<size_t>(k)],
              b.link_probability[static_cast<size_t>(k)]);
  ContactTrackerOptions bad;
  bad.temperature_rate = -1.0;
  EXPECT_THROW(ContactTracker(model, bad), Error);
}

// An event's link set holds the tracker's calibrated mass of its probabilities (0.65: the mass
// that holds the touched link in 0.9 of the training contacts), the smallest such set.
TEST(ContactTracker, ItsLinkSetHoldsItsCalibratedMass) {
  const RobotModel model = RobotModel::load("iiwa14");
  ContactTracker tracker(model);
  tracker.setJointNoise(JointVector::Constant(7, 0.2));
  std::mt19937_64 rng(5);
  int smaller = 0;
  for (int i = 0; i < 8; ++i) {
    const ContactEstimate e = track(tracker, makeTouch(model, rng, 3 + i % 4, 200, 0.0, 0.2));
    ASSERT_TRUE(e.valid);
    EXPECT_EQ(e.link_set_mass, ContactTrackerOptions{}.link_set_mass);
    std::array<int, kMaxDof> set{}, at_09{};
    const int n = linkSet(e, 7, set);
    ASSERT_GE(n, 1);
    double held = 0.0, before_last = 0.0;
    for (int k = 0; k < n; ++k) {
      before_last = held;
      held += e.link_probability[static_cast<size_t>(set[static_cast<size_t>(k)] - 1)];
    }
    EXPECT_GE(held, e.link_set_mass - 1e-9);
    EXPECT_LT(before_last, e.link_set_mass);
    smaller += n < linkSet(e.link_probability, 7, kLinkSetCoverage, at_09);
  }
  EXPECT_GE(smaller, 1);  // vague touches: the 0.9 mass takes more links
}

TEST(ContactTracker, PerSampleWorkAllocatesNothing) {
  const RobotModel model = RobotModel::load("iiwa14");
  ContactTracker tracker(model);
  std::mt19937_64 rng(9);
  const Touch t = makeTouch(model, rng, 5, 300, 20.0, 0.02);
  JointVector bad = t.tau[0];
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(test::counterSeesAllocations());
  ContactEstimate e;
  size_t count = 0;
  {
    test::CountAllocations counting;
    tracker.start(1000.0);
    for (const JointVector& tau : t.tau) tracker.update(t.push.q, tau);
    EXPECT_FALSE(tracker.update(t.push.q, bad));
    e = tracker.estimate(t.push.q, t.tau.back());
    count = counting.count();
  }
  EXPECT_TRUE(e.valid);
  EXPECT_EQ(count, 0u);
}

TEST(ContactTracker, RefusesBadOptions) {
  const RobotModel model = RobotModel::load("iiwa14");
  ContactTrackerOptions o;
  o.block_s = 0.0;
  EXPECT_THROW(ContactTracker(model, o), Error);
  o = {};
  o.temperature = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ContactTracker(model, o), Error);
  o = {};
  o.link_set_mass = 0.0;
  EXPECT_THROW(ContactTracker(model, o), Error);
  o.link_set_mass = 1.5;
  EXPECT_THROW(ContactTracker(model, o), Error);
  ContactTracker tracker(model);
  EXPECT_FALSE(tracker.setJointNoise(JointVector::Constant(6, 0.1)));
  EXPECT_FALSE(tracker.estimate(JointVector::Zero(7), JointVector::Zero(7)).valid);
}

}  // namespace
}  // namespace proprio
