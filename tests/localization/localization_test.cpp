// The localizers against pushes of known force at known points of the collision surface.
#include "proprio/localization/localization.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <functional>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "localization/pushes.h"
#include "support/alloc_counter.h"
#include "support/helpers.h"

namespace proprio {
using test::Push;
using test::randomPush;
}  // namespace proprio

namespace proprio {
namespace {

// Pushes as the paper's model has them: on the skeleton line, normal to it. The method must
// recover s, the link and the force (noise-free, links 4-7, where four or more joints feel it).
TEST(PaperLocalizer, RecoversPushesThatFollowItsModel) {
  const RobotModel model = RobotModel::load("iiwa14");
  PaperLocalizer loc(model);
  Skeleton skel(model);
  Dynamics dyn(model);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int good = 0, total = 0;
  PointJacobian J;
  JointVector q, dq;
  for (int i = 0; i < 40; ++i) {
    const int link = 4 + i % 4;
    test::randomState(model, rng, q, dq);
    dyn.updateKinematics(q);
    const double s =
        (skel.segmentStart(link) + (0.1 + 0.8 * u(rng)) * skel.segmentLength(link)) / skel.length();
    int on = 0;
    const Eigen::Vector3d p = skel.pointOfS(dyn, s, &on);
    ASSERT_EQ(on, link);
    const Eigen::Vector3d a =
        (link < 7 ? dyn.jointOrigin(link + 1) : dyn.flange()) - dyn.jointOrigin(link);
    Eigen::Vector3d n =
        a.cross(Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)).normalized();
    const Eigen::Vector3d F = (20.0 + 60.0 * u(rng)) * n;
    dyn.pointJacobianWorld(link, p, J);
    const ContactEstimate e = loc.estimate(q, J.transpose() * F);
    ASSERT_TRUE(e.valid);
    ++total;
    good += e.link == link && std::abs(e.s - s) * skel.length() < 0.01 &&
                    (e.force - F).norm() < 0.05 * F.norm()
                ? 1
                : 0;
  }
  EXPECT_GE(good, total * 85 / 100);
}

TEST(Localizers, BelowTheNoiseFloorMakeNoEstimate) {
  const RobotModel model = RobotModel::load("iiwa14");
  PaperLocalizer paper(model);
  SurfaceLocalizer surface(model);
  const JointVector q = JointVector::Zero(7), tiny = JointVector::Constant(7, 0.1);
  EXPECT_FALSE(paper.estimate(q, tiny).valid);
  EXPECT_FALSE(surface.estimate(q, tiny).valid);
}

// A torque or pose that is not finite, or of the wrong size, makes no estimate (an infinite
// torque would reach the fits as NaN): the push itself is found.
TEST(Localizers, NonFiniteOrMisSizedInputsMakeNoEstimate) {
  const RobotModel model = RobotModel::load("iiwa14");
  PaperLocalizer paper(model);
  SurfaceLocalizer surface(model);
  std::mt19937_64 rng(21);
  const Push p = randomPush(model, rng, 5);
  ASSERT_TRUE(surface.estimate(p.q, p.tau).valid);
  ASSERT_TRUE(paper.estimate(p.q, p.tau).valid);
  JointVector inf_tau = p.tau, nan_q = p.q;
  inf_tau[2] = std::numeric_limits<double>::infinity();
  nan_q[4] = std::numeric_limits<double>::quiet_NaN();
  const JointVector short_q = p.q.head(6);
  for (const auto& [q, tau] :
       {std::pair{p.q, inf_tau}, std::pair{nan_q, p.tau}, std::pair{short_q, p.tau}}) {
    EXPECT_FALSE(surface.estimate(q, tau).valid);
    EXPECT_FALSE(paper.estimate(q, tau).valid);
    EXPECT_FALSE(surface.estimateEvent({q}, {tau}, 0).valid);
    std::array<double, 7> residual{}, s{};
    surface.linkFits(q, tau, residual.data(), s.data(), 0.3);
    for (double r : residual) EXPECT_EQ(r, 1.0);
  }
  // A bad frame of an event is left out, the others are fitted.
  EXPECT_TRUE(surface.estimateEvent({p.q, nan_q}, {p.tau, p.tau}, 0).valid);
}

// The normal-force model (friction 0) on pushes that follow it.
TEST(SurfaceLocalizer, RecoversPointAndForceOfSurfacePushes) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions o;
  o.surface.friction = 0.0;
  o.noise.joint_nm = JointVector::Constant(7, 0.01);  // noise-free torques
  o.noise.min_joint_nm = 0.0;
  SurfaceLocalizer loc(model, o);
  EXPECT_GT(loc.candidateCount(), 500u);
  std::mt19937_64 rng(2);
  int good = 0, flagged = 0, total = 0;
  for (int i = 0; i < 60; ++i) {
    const Push p = randomPush(model, rng, 4 + i % 4);
    const ContactEstimate e = loc.estimate(p.q, p.tau);
    ASSERT_TRUE(e.valid);
    ++total;
    if (e.link == p.link && (e.point - p.point).norm() < 0.01 &&
        (e.force - p.force).norm() < 0.02 * p.force.norm())
      ++good;
    else if (e.ambiguous)
      ++flagged;  // wrong, but it says so: another point fits about as well
    if (std::getenv("PROPRIO_TEST_DEBUG"))
      std::printf("%s link %d/%d dist %.3f F %.1f/%.1f res %.4f amb %d alt %zu\n",
                  e.link == p.link && (e.point - p.point).norm() < 0.01 ? "ok  " : "MISS", e.link,
                  p.link, (e.point - p.point).norm(), e.force.norm(), p.force.norm(), e.residual,
                  e.ambiguous, e.alternatives.size());
  }
  // Noise-free: most pushes found to a centimetre and 2 % of the force; nearly every miss is one
  // the localizer itself calls ambiguous.
  EXPECT_GE(good, total * 8 / 10);
  EXPECT_GE(good + flagged, total * 95 / 100);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// A push on link 2 moves two joints: three unknowns, two equations. The surface method must say
// it cannot tell.
TEST(SurfaceLocalizer, CallsAnUnderdeterminedPushAmbiguous) {
  const RobotModel model = RobotModel::load("iiwa14");
  SurfaceLocalizer loc(model);
  std::mt19937_64 rng(4);
  int flagged = 0, evaluated = 0;
  for (int i = 0; i < 20; ++i) {
    const Push p = randomPush(model, rng, 2);
    if (p.tau.norm() < 2.0) continue;
    ++evaluated;
    const ContactEstimate e = loc.estimate(p.q, p.tau);
    flagged += e.ambiguous ? 1 : 0;
    if (std::getenv("PROPRIO_TEST_DEBUG")) {
      std::printf(
          "link %d res %.4f amb %d tau %s\n", e.link, e.residual, e.ambiguous,
          ::testing::PrintToString(std::vector<double>(p.tau.data(), p.tau.data() + 7)).c_str());
      for (const auto& a : e.alternatives)
        std::printf("   alt link %d res %.4f\n", a.link, a.residual);
    }
  }
  EXPECT_GE(evaluated, 8);
  EXPECT_EQ(flagged, evaluated);
}

// With a warm start from the previous estimate of the same contact, the answer stays.
TEST(SurfaceLocalizer, WarmStartKeepsTheAnswer) {
  const RobotModel model = RobotModel::load("iiwa14");
  SurfaceLocalizer loc(model);
  std::mt19937_64 rng(6);
  int same = 0, total = 0;
  for (int i = 0; i < 20; ++i) {
    const Push p = randomPush(model, rng, 5 + i % 3);
    const ContactEstimate cold = loc.estimate(p.q, p.tau);
    const ContactEstimate warm = loc.estimate(p.q, p.tau, &cold);
    ++total;
    same += warm.link == cold.link && (warm.point - cold.point).norm() < 0.005 ? 1 : 0;
  }
  EXPECT_GE(same, total - 1);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// A static obstacle: the point and the force direction fixed in the world while the arm moves
// a little. One sample of a push on link 3 leaves the point undetermined (three unknowns, three
// joints); several samples at different configurations pin it down.
TEST(SurfaceLocalizer, EventFitPinsDownAWorldFixedContact) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions o;
  o.surface.friction = 0.0;  // the event fit's model: a normal force
  SurfaceLocalizer loc(model, o);
  Dynamics dyn(model);
  std::mt19937_64 rng(9);
  std::normal_distribution<double> dq(0.0, 0.05);
  int event_good = 0, single_good = 0, total = 0;
  for (int i = 0; i < 30; ++i) {
    const Push p = randomPush(model, rng, 3 + i % 5);
    std::vector<JointVector> qs{p.q}, taus{p.tau};
    for (int k = 0; k < 6; ++k) {
      JointVector q = p.q;
      for (int j = 0; j < model.dof(); ++j) q[j] += dq(rng);
      dyn.updateKinematics(q);
      PointJacobian J;
      dyn.pointJacobianWorld(p.link, p.point, J);
      qs.push_back(q);
      taus.push_back(J.transpose() * p.force * (0.6 + 0.1 * k));  // the force builds up
    }
    const ContactEstimate ev = loc.estimateEvent(qs, taus, 0);
    const ContactEstimate one = loc.estimate(p.q, p.tau);
    ASSERT_TRUE(ev.valid);
    ++total;
    event_good += ev.link == p.link && (ev.point - p.point).norm() < 0.01;
    single_good += one.link == p.link && (one.point - p.point).norm() < 0.01;
    if (ev.link == p.link && (ev.point - p.point).norm() < 0.01)
      EXPECT_LT((ev.force - p.force).norm(), 0.05 * p.force.norm());
  }
  EXPECT_GE(event_good, total * 8 / 10) << "single-sample: " << single_good << "/" << total;
  EXPECT_GT(event_good, single_good);
  // Bad input: no estimate rather than a crash.
  EXPECT_FALSE(loc.estimateEvent({}, {}, 0).valid);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// A push as randomPush makes it, with a tangential force of up to `mu` times the normal one.
// A τ_ext estimate's noise per joint about as the simulated iiwa's momentum observer shows it on
// quiet samples, N·m: what the noisy-push tests add and state.
JointVector observerNoise() {
  JointVector sigma(7);
  sigma << 0.2, 0.4, 0.1, 0.15, 0.05, 0.05, 0.04;
  return sigma;
}

Push withFriction(const RobotModel& model, Push p, double mu, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d d = p.force.normalized();
  Eigen::Vector3d t = d.cross(Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
  p.force += mu * 0.5 * (1.0 + u(rng)) * p.force.norm() * t;
  Dynamics dyn(model);
  dyn.updateKinematics(p.q);
  PointJacobian J;
  dyn.pointJacobianWorld(p.link, p.point, J);
  p.tau = J.transpose() * p.force;
  return p;
}

// A push with up to 25 % tangential force (withFriction) as an estimate in contact reads it: each
// joint's torque off by a gain error of relative size `gain` and by additive noise `sigma`. False,
// and no noise drawn, for a push nearly through the joint axes (‖τ‖ < 2 N·m).
bool noisyPush(const RobotModel& model, std::mt19937_64& rng, int link, double gain,
               const JointVector& sigma, std::normal_distribution<double>& noise, Push& p) {
  p = withFriction(model, randomPush(model, rng, link), 0.25, rng);
  if (p.tau.norm() < 2.0) return false;
  for (int j = 0; j < p.tau.size(); ++j) p.tau[j] *= 1.0 + gain * noise(rng);
  for (int j = 0; j < p.tau.size(); ++j) p.tau[j] += sigma[j] * noise(rng);
  return true;
}

// Two localizers told the noise `sigma` that differ in one option only: its default, and 0.
struct LocalizerPair {
  SurfaceLocalizer with, without;
};
LocalizerPair withAndWithout(const RobotModel& model, const JointVector& sigma,
                             const std::function<double&(LocalizerOptions&)>& option) {
  LocalizerOptions with_o;
  with_o.noise.joint_nm = sigma;
  LocalizerOptions without_o = with_o;
  option(without_o) = 0.0;
  return {SurfaceLocalizer(model, with_o), SurfaceLocalizer(model, without_o)};
}

// The fit works in link-frame 3 × 3 products; its residual must be that of the force it reports
// at the point it reports, through MuJoCo's own point Jacobian.
TEST(SurfaceLocalizer, ReportedFitMatchesThePointJacobian) {
  const RobotModel model = RobotModel::load("iiwa14");
  Dynamics dyn(model);
  PointJacobian J;
  std::mt19937_64 rng(11);
  for (const double friction : {0.0, 0.3}) {
    LocalizerOptions o;
    o.surface.friction = friction;
    SurfaceLocalizer loc(model, o);
    for (int i = 0; i < 12; ++i) {
      const Push p = withFriction(model, randomPush(model, rng, 3 + i % 5), 0.3, rng);
      if (p.tau.norm() < 2.0) continue;  // a push nearly through the joint axes
      const ContactEstimate e = loc.estimate(p.q, p.tau);
      ASSERT_TRUE(e.valid) << "friction " << friction << " push " << i;
      dyn.updateKinematics(p.q);
      dyn.pointJacobianWorld(e.link, e.point, J);
      const double residual = (p.tau - J.transpose() * e.force).norm() / p.tau.norm();
      EXPECT_NEAR(e.residual, residual, 1e-6) << "friction " << friction << " push " << i;
    }
  }
}

// Contacts with friction: the cone finds pushes with a tangential force on the wrist links
// (six or seven joints for five unknowns), where a normal-force model misfits them.
TEST(SurfaceLocalizer, FrictionConeFindsPushesWithTangentialForce) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions cone;
  cone.noise.joint_nm = JointVector::Constant(7, 0.01);  // noise-free torques
  LocalizerOptions normal = cone;
  normal.surface.friction = 0.0;
  ASSERT_GT(cone.surface.friction, 0.2);  // the default model has a cone
  SurfaceLocalizer with_cone(model, cone), without(model, normal);
  std::mt19937_64 rng(12);
  int cone_good = 0, normal_good = 0, total = 0;
  for (int i = 0; i < 30; ++i) {
    const Push p = withFriction(model, randomPush(model, rng, 6 + i % 2), 0.25, rng);
    auto good = [&](const ContactEstimate& e) {
      return e.valid && e.link == p.link && (e.point - p.point).norm() < 0.01 &&
             (e.force - p.force).norm() < 0.05 * p.force.norm();
    };
    ++total;
    cone_good += good(with_cone.estimate(p.q, p.tau)) ? 1 : 0;
    normal_good += good(without.estimate(p.q, p.tau)) ? 1 : 0;
  }
  EXPECT_GE(cone_good, total * 7 / 10);
  EXPECT_GT(cone_good, normal_good + total / 5) << "normal force: " << normal_good << "/" << total;
}

// Noise on the joints distal to a contact lets a more distal link fit "better" (it can explain
// one more joint with the same unknowns): pushes on link 3 come out on link 4. Occam's rule, in
// units of the stated noise, keeps them on link 3, at the price of some pushes on more distal
// links whose own torque on their joint is within the noise: still more right overall.
TEST(SurfaceLocalizer, OccamRuleKeepsNoiseFromMovingTheContactOutward) {
  const RobotModel model = RobotModel::load("iiwa14");
  const JointVector sigma = observerNoise();
  LocalizerOptions occam;
  occam.noise.joint_nm = sigma;
  occam.noise.relative = 0.0;  // the noise here is additive only
  // The rule against the best fit, both without the force prior: the prior alone also holds
  // back part of the drift (with it the best fit keeps 5 of the 15 link-3 pushes here, and
  // 46 of 60 right against the rule's 45).
  occam.surface.force_scale_n = 0.0;
  LocalizerOptions best_fit = occam;
  best_fit.link_choice.tolerance = 0.0;
  ASSERT_GT(occam.link_choice.tolerance, 0.0);  // on by default
  SurfaceLocalizer with_rule(model, occam), without(model, best_fit);
  std::mt19937_64 rng(13);
  std::normal_distribution<double> noise(0.0, 1.0);
  int rule_right = 0, fit_right = 0, total = 0, rule_3 = 0, fit_3 = 0, total_3 = 0;
  for (int i = 0; i < 60; ++i) {
    Push p = withFriction(model, randomPush(model, rng, 3 + i % 4), 0.25, rng);
    for (int j = 0; j < 7; ++j) p.tau[j] += sigma[j] * noise(rng);
    const int a = with_rule.estimate(p.q, p.tau).link, b = without.estimate(p.q, p.tau).link;
    ++total;
    rule_right += a == p.link ? 1 : 0;
    fit_right += b == p.link ? 1 : 0;
    if (p.link != 3) continue;
    ++total_3;
    rule_3 += a == 3 ? 1 : 0;
    fit_3 += b == 3 ? 1 : 0;
  }
  EXPECT_GE(rule_3, total_3 * 7 / 10);
  EXPECT_LE(fit_3, total_3 * 3 / 10);
  EXPECT_GT(rule_right, fit_right) << "best fit: " << fit_right << "/" << total;
}

// The link probabilities: a distribution over the links (zero where no push fits or below the
// distal bound), and on noise-free pushes on the wrist links most of it on the pushed link.
TEST(SurfaceLocalizer, LinkProbabilitiesArePeakedOnThePushedLink) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions o;
  o.noise.joint_nm = JointVector::Constant(7, 0.02);
  SurfaceLocalizer loc(model, o);
  std::mt19937_64 rng(29);
  int peaked = 0, total = 0;
  for (int i = 0; i < 30; ++i) {
    const Push p = randomPush(model, rng, 6 + i % 2);
    const ContactEstimate e = loc.estimate(p.q, p.tau);
    ASSERT_TRUE(e.valid);
    double sum = 0.0;
    for (double x : e.link_probability) {
      EXPECT_GE(x, 0.0);
      sum += x;
    }
    EXPECT_NEAR(sum, 1.0, 1e-9);
    for (int k = 8; k <= kMaxDof; ++k)
      EXPECT_EQ(e.link_probability[static_cast<size_t>(k - 1)], 0.0);
    ++total;
    peaked += e.link_probability[static_cast<size_t>(p.link - 1)] >= 0.5 ? 1 : 0;
  }
  EXPECT_GE(peaked, total * 8 / 10) << peaked << "/" << total;
}

// A torque estimate whose error grows with the torque (a gain error of each joint's sensor or
// model, here 10 %) makes a large joint torque misfit by more than the quiet noise: with the
// relative error in the noise model, the link choice holds up better than without it.
TEST(SurfaceLocalizer, RelativeNoiseHoldsTheLinkChoiceUnderGainErrors) {
  const RobotModel model = RobotModel::load("iiwa14");
  const JointVector sigma = JointVector::Constant(7, 0.05);
  ASSERT_GT(LocalizerOptions{}.noise.relative, 0.0);  // on by default
  auto [with_rel, without] =
      withAndWithout(model, sigma, [](LocalizerOptions& o) -> double& { return o.noise.relative; });
  std::mt19937_64 rng(23);
  std::normal_distribution<double> noise(0.0, 1.0);
  int with_right = 0, without_right = 0, total = 0;
  for (int i = 0; i < 80; ++i) {
    Push p;
    if (!noisyPush(model, rng, 2 + i % 6, 0.1, sigma, noise, p)) continue;
    ++total;
    with_right += with_rel.estimate(p.q, p.tau).link == p.link ? 1 : 0;
    without_right += without.estimate(p.q, p.tau).link == p.link ? 1 : 0;
  }
  ASSERT_GE(total, 40);
  if (std::getenv("PROPRIO_TEST_DEBUG"))
    std::printf("%d pushes: with %d without %d\n", total, with_right, without_right);
  EXPECT_GT(with_right, without_right);
}

// Noisy torques can be fitted by a point whose line of force passes close to the joint axes, at
// several times the true force (kilonewtons on the simulated Gen3). Pushes on links 3-5, where
// such points are; rare still, so figures that a few estimates' chaos (another compiler's
// rounding moves the grid search: 5 or 7 of them over 3 x without the prior) cannot turn. With
// the force prior (on by default) a third as many or fewer stray over 3 x the true force, the
// largest is under 0.7 x the largest without (measured 0.43-0.49 with g++ and clang), the typical
// force error stays where it was, and the links within 2 % (measured 1 % fewer).
TEST(SurfaceLocalizer, ForcePriorKeepsTheForcePlausible) {
  const RobotModel model = RobotModel::load("iiwa14");
  const JointVector sigma = observerNoise();
  ASSERT_GT(LocalizerOptions{}.surface.force_scale_n, 0.0);  // on by default
  auto [with_prior, without] = withAndWithout(
      model, sigma, [](LocalizerOptions& o) -> double& { return o.surface.force_scale_n; });
  std::mt19937_64 rng(31);
  std::normal_distribution<double> noise(0.0, 1.0);
  int total = 0;
  int wild[2] = {0, 0}, right[2] = {0, 0};  // wild: over 3 x the true force
  double worst[2] = {0.0, 0.0};
  std::vector<double> ratio_err[2];  // | |F| / |F_true| - 1 |
  for (int i = 0; i < 500; ++i) {
    Push p;
    if (!noisyPush(model, rng, 3 + i % 3, 0.05, sigma, noise, p)) continue;
    ++total;
    SurfaceLocalizer* locs[2] = {&with_prior, &without};
    for (int k = 0; k < 2; ++k) {
      const ContactEstimate e = locs[k]->estimate(p.q, p.tau);
      ASSERT_TRUE(e.valid);
      const double ratio = e.force.norm() / p.force.norm();
      wild[k] += ratio > 3.0 ? 1 : 0;
      worst[k] = std::max(worst[k], e.force.norm());
      right[k] += e.link == p.link ? 1 : 0;
      ratio_err[k].push_back(std::abs(ratio - 1.0));
    }
  }
  ASSERT_GE(total, 400);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  if (std::getenv("PROPRIO_TEST_DEBUG"))
    std::printf(
        "%d pushes: wild %d/%d, largest %.0f/%.0f N, median |ratio-1| %.3f/%.3f, right "
        "%d/%d\n",
        total, wild[0], wild[1], worst[0], worst[1], median(ratio_err[0]), median(ratio_err[1]),
        right[0], right[1]);
  EXPECT_GE(wild[1], 3);  // without the prior: 0.4-1 kN for pushes of 20-80 N
  EXPECT_LE(3 * wild[0], wild[1]);
  EXPECT_LT(worst[0], 0.7 * worst[1]);
  EXPECT_LT(median(ratio_err[0]), 1.5 * median(ratio_err[1]) + 0.01);
  EXPECT_GE(right[0], right[1] - total / 50);
}

// A joint whose estimate carries more than distal_floor_nm of noise (an offset, say) must not
// pin every contact to its link: with the noise stated, the floor rises to three times it.
TEST(SurfaceLocalizer, DistalFloorFollowsTheStatedNoise) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions stated;
  stated.noise.joint_nm = JointVector::Constant(7, 0.02);
  stated.noise.joint_nm[6] = 0.3;
  LocalizerOptions unstated;
  SurfaceLocalizer knows(model, stated), does_not(model, unstated);
  std::mt19937_64 rng(14);
  int right = 0, total = 0, on_seven = 0;
  for (int i = 0; i < 20; ++i) {
    Push p = randomPush(model, rng, 5 + i % 2);
    p.tau[6] += 0.4;  // over the 0.3 N·m floor
    ++total;
    right += knows.estimate(p.q, p.tau).link == p.link ? 1 : 0;
    on_seven += does_not.estimate(p.q, p.tau).link == 7 ? 1 : 0;
  }
  EXPECT_EQ(on_seven, total);  // the fixed floor: joint 7 "feels" every push
  EXPECT_GE(right, total * 7 / 10);
}

// A robot standing still shows its estimate's quiet noise as a hundredth of a N·m, while in
// contact the estimate errs by several hundredths (on the real Panda about a tenth on the joints
// distal to a touch): with the noise taken at face value
// Occam's tolerance shrinks to nothing and the contact drifts outward to the link that fits
// the errors best. The floor on the noise (min_joint_noise_nm, on by default) keeps it.
TEST(SurfaceLocalizer, NoiseFloorKeepsAStillRobotsSmallErrorsFromMovingTheContact) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions floored;
  floored.noise.joint_nm = JointVector::Constant(7, 0.01);  // measured on a still robot
  ASSERT_GE(floored.noise.min_joint_nm, 0.05);              // on by default
  LocalizerOptions face_value = floored;
  face_value.noise.min_joint_nm = 0.0;
  SurfaceLocalizer with_floor(model, floored), without(model, face_value);
  std::mt19937_64 rng(18);
  std::normal_distribution<double> in_contact(0.0, 0.05);
  int right = 0, right_without = 0, total = 0;
  for (int i = 0; i < 40; ++i) {
    Push p = withFriction(model, randomPush(model, rng, 3 + i % 3), 0.25, rng);
    if (p.tau.norm() < 2.0) continue;
    for (int j = 0; j < 7; ++j) p.tau[j] += in_contact(rng);
    ++total;
    right += with_floor.estimate(p.q, p.tau).link == p.link ? 1 : 0;
    right_without += without.estimate(p.q, p.tau).link == p.link ? 1 : 0;
  }
  ASSERT_GE(total, 20);
  if (std::getenv("PROPRIO_TEST_DEBUG"))
    std::printf("right %d, without the floor %d, of %d\n", right, right_without, total);
  EXPECT_GE(right, right_without + total / 10);  // measured: 35 against 29 of 40
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// The surface method's estimate allocates nothing once constructed: cold, warm-started, below
// the noise floor, and the per-link fits of the learned models.
TEST(SurfaceLocalizer, EstimateAllocatesNothing) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions o;
  o.noise.joint_nm = JointVector::Constant(7, 0.1);
  SurfaceLocalizer loc(model, o);
  std::mt19937_64 rng(15);
  std::vector<Push> pushes;
  for (int i = 0; i < 12; ++i)
    pushes.push_back(withFriction(model, randomPush(model, rng, 2 + i % 6), 0.2, rng));
  std::array<double, 7> residual, s;
  loc.estimate(pushes[0].q, pushes[0].tau);  // nothing is sized lazily, but be fair
  // The counter itself must see allocations, or a zero below would prove nothing.
  ASSERT_TRUE(test::counterSeesAllocations());
  size_t allocations = 0;
  int valid = 0;
  {
    test::CountAllocations guard;
    for (const Push& p : pushes) {
      const ContactEstimate cold = loc.estimate(p.q, p.tau);
      const ContactEstimate warm = loc.estimate(p.q, p.tau, &cold);
      loc.estimate(p.q, JointVector::Constant(7, 0.01));
      loc.linkFits(p.q, p.tau, residual.data(), s.data());
      valid += cold.valid && warm.valid ? 1 : 0;
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GE(valid, 10);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// linkFits with a friction cone (the event features): on pushes with tangential force the
// pushed link's residual is well below the normal push's.
TEST(SurfaceLocalizer, LinkFitsWithAConeExplainTangentialPushes) {
  const RobotModel model = RobotModel::load("iiwa14");
  LocalizerOptions o;
  o.surface.grid_spacing_m = 0.03;
  SurfaceLocalizer loc(model, o);
  std::mt19937_64 rng(16);
  double normal_sum = 0.0, cone_sum = 0.0;
  for (int i = 0; i < 20; ++i) {
    const Push p = withFriction(model, randomPush(model, rng, 4 + i % 4), 0.3, rng);
    std::array<double, 7> normal{}, cone{}, s{};
    loc.linkFits(p.q, p.tau, normal.data(), s.data());
    loc.linkFits(p.q, p.tau, cone.data(), s.data(), 0.3);
    normal_sum += normal[static_cast<size_t>(p.link - 1)];
    cone_sum += cone[static_cast<size_t>(p.link - 1)];
    for (int k = 0; k < 7; ++k) {
      EXPECT_GE(cone[static_cast<size_t>(k)], 0.0);
      EXPECT_LE(cone[static_cast<size_t>(k)], 1.0);
    }
  }
  EXPECT_LT(cone_sum, 0.5 * normal_sum) << "normal " << normal_sum << ", cone " << cone_sum;
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// The posterior's spread (point_sd_m): wide where a family of points fits (links 2–3: two or
// three joints, five unknowns), narrow where one point does (links 6–7), and in each group about
// the size of the point's error; none without the posterior mean.
TEST(SurfaceLocalizer, PointSpreadIsWideWhereSeveralPointsFitAndNarrowWhereOneDoes) {
  const RobotModel model = RobotModel::load("iiwa14");
  const JointVector sigma = observerNoise();
  LocalizerOptions o;
  o.noise.joint_nm = sigma;
  LocalizerOptions no_mean = o;
  no_mean.surface.posterior_temperature = 0.0;
  SurfaceLocalizer loc(model, o), best_fit(model, no_mean);
  std::mt19937_64 rng(41);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> sd[2], err[2];  // [0]: links 2-3, [1]: links 6-7
  for (int i = 0; i < 80; ++i) {
    const int link = std::array<int, 4>{2, 3, 6, 7}[static_cast<size_t>(i % 4)];
    Push p;
    if (!noisyPush(model, rng, link, 0.0, sigma, noise, p)) continue;
    const ContactEstimate e = loc.estimate(p.q, p.tau);
    ASSERT_TRUE(e.valid);
    EXPECT_TRUE(std::isnan(best_fit.estimate(p.q, p.tau).point_sd_m));
    if (e.link != p.link) continue;
    ASSERT_TRUE(std::isfinite(e.point_sd_m));
    EXPECT_GE(e.point_sd_m, 0.0);
    sd[link >= 6].push_back(e.point_sd_m);
    err[link >= 6].push_back((e.point - p.point).norm());
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  ASSERT_GE(sd[0].size(), 15u);
  ASSERT_GE(sd[1].size(), 15u);
  if (std::getenv("PROPRIO_TEST_DEBUG"))
    std::printf("links 2-3: sd %.4f err %.4f; links 6-7: sd %.4f err %.4f (medians, m)\n",
                median(sd[0]), median(err[0]), median(sd[1]), median(err[1]));
  EXPECT_GT(median(sd[0]), 3.0 * median(sd[1]));
  for (int g = 0; g < 2; ++g) {
    EXPECT_LT(median(sd[g]), 3.0 * median(err[g]) + 0.002) << "group " << g;
    EXPECT_GT(median(sd[g]), median(err[g]) / 3.0 - 0.002) << "group " << g;
  }
}

// Where the torques leave the link in doubt (noisy pushes with gain errors on links 3–6) a
// wrong link's point lies tens of centimetres off: point_sd spans the posterior over every link
// (the other links' best points weighted by their probabilities), so it is as wide as that
// error where the link is wrong, and twice it holds most points.
TEST(SurfaceLocalizer, PointSpreadReachesTheOtherLinksWhereTheLinkIsInDoubt) {
  const RobotModel model = RobotModel::load("iiwa14");
  const JointVector sigma = observerNoise();
  LocalizerOptions o;
  o.noise.joint_nm = sigma;
  SurfaceLocalizer loc(model, o);
  std::mt19937_64 rng(43);
  std::normal_distribution<double> noise(0.0, 1.0);
  int n = 0, within = 0, wrong = 0, wrong_within = 0;
  for (int i = 0; i < 200; ++i) {
    Push p;
    if (!noisyPush(model, rng, 3 + i % 4, 0.1, sigma, noise, p)) continue;
    const ContactEstimate e = loc.estimate(p.q, p.tau);
    ASSERT_TRUE(e.valid);
    ASSERT_TRUE(std::isfinite(e.point_sd_m));
    const bool held = (e.point - p.point).norm() <= 2.0 * e.point_sd_m;
    ++n;
    within += held;
    if (e.link == p.link) continue;
    ++wrong;
    wrong_within += held;
  }
  if (std::getenv("PROPRIO_TEST_DEBUG"))
    std::printf("within 2 point_sd: %d of %d; of the %d on a wrong link %d\n", within, n, wrong,
                wrong_within);
  ASSERT_GE(wrong, 10);
  EXPECT_GE(wrong_within, wrong / 3);
  EXPECT_GE(within, 3 * n / 4);
}

// Pushes on links 2–3 with friction: two or three joints, five unknowns, so a family of points
// fits the noisy torques about equally. The family's weighted middle (posterior_temperature) is
// nearer the contact on average than its best-fitting member; on the surface, with the force
// refitted.
TEST(SurfaceLocalizer, PosteriorMeanIsNearerThanTheBestFitWhereSeveralPointsFit) {
  const RobotModel model = RobotModel::load("iiwa14");
  const JointVector sigma = observerNoise();
  LocalizerOptions mean_o;
  mean_o.noise.joint_nm = sigma;
  mean_o.noise.relative = 0.0;  // the noise here is additive only
  LocalizerOptions best_o = mean_o;
  best_o.surface.posterior_temperature = 0.0;
  ASSERT_GT(mean_o.surface.posterior_temperature, 0.0);  // on by default
  SurfaceLocalizer with_mean(model, mean_o), best_fit(model, best_o);
  Dynamics dyn(model);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 1.0);
  double mean_sq = 0.0, best_sq = 0.0;
  int total = 0;
  for (int i = 0; i < 40; ++i) {
    Push p = withFriction(model, randomPush(model, rng, 2 + i % 2), 0.25, rng);
    if (p.tau.norm() < 2.0) continue;
    for (int j = 0; j < 7; ++j) p.tau[j] += sigma[j] * noise(rng);
    const ContactEstimate a = with_mean.estimate(p.q, p.tau), b = best_fit.estimate(p.q, p.tau);
    ASSERT_TRUE(a.valid && b.valid);
    ASSERT_EQ(a.link, b.link);  // the link is chosen before the point
    if (a.link != p.link) continue;
    ++total;
    mean_sq += (a.point - p.point).squaredNorm();
    best_sq += (b.point - p.point).squaredNorm();
    // On the link's surface, and the residual is that of the refitted force there.
    dyn.updateKinematics(p.q);
    const Eigen::Vector3d p_L =
        dyn.linkRotation(a.link).transpose() * (a.point - dyn.linkPosition(a.link));
    double gap = 1e9;  // to the nearest of the link's capsules (MuJoCo's geoms, body frame)
    const mjModel* m = model.mj();
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != model.linkBody(a.link) || m->geom_type[g] != mjGEOM_CAPSULE)
        continue;
      const Eigen::Quaterniond qg(m->geom_quat[4 * g], m->geom_quat[4 * g + 1],
                                  m->geom_quat[4 * g + 2], m->geom_quat[4 * g + 3]);
      const Eigen::Vector3d c(m->geom_pos + 3 * g), axis = qg.toRotationMatrix().col(2);
      const double h = m->geom_size[3 * g + 1];
      const double t = std::clamp((p_L - c).dot(axis), -h, h);
      gap = std::min(gap, std::abs((p_L - (c + t * axis)).norm() - m->geom_size[3 * g]));
    }
    EXPECT_LT(gap, 1e-6);
    PointJacobian J;
    dyn.pointJacobianWorld(a.link, a.point, J);
    EXPECT_NEAR(a.residual, (p.tau - J.transpose() * a.force).norm() / p.tau.norm(), 1e-6);
  }
  ASSERT_GE(total, 15);
  const double rms_mean = std::sqrt(mean_sq / total), rms_best = std::sqrt(best_sq / total);
  if (std::getenv("PROPRIO_TEST_DEBUG"))
    std::printf("%d pushes: rms mean %.3f best %.3f\n", total, rms_mean, rms_best);
  EXPECT_LT(rms_mean, 0.8 * rms_best) << "best fit " << rms_best << " m, mean " << rms_mean;
}

}  // namespace
}  // namespace proprio
