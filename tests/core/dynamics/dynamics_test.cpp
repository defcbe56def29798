// Our recursive dynamics against two independent implementations on random states: Orocos KDL
// reading the URDF of the same robot (M, C q̇, g, link poses, point Jacobians) and MuJoCo on the
// same compiled model (M, C q̇ + g, poses, Jacobians); Cᵀq̇ against a central difference of M.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <random>

#include "proprio/core/dynamics.h"
#include "support/helpers.h"

namespace proprio {
namespace {

using test::nearRel;

constexpr int kStates = 1000;
// Both sides are exact rigid-body algorithms in double precision.
constexpr double kRelTol = 1e-9;

struct KdlRobot {
  KDL::Tree tree;
  std::vector<KDL::Chain> chains;  // chains[k-1]: base to link k
  explicit KdlRobot(const std::string& urdf, int n) {
    if (!kdl_parser::treeFromFile(urdf, tree))
      throw std::runtime_error("kdl_parser failed on " + urdf);
    for (int k = 1; k <= n; ++k) {
      KDL::Chain c;
      if (!tree.getChain("link0", "link" + std::to_string(k), c))
        throw std::runtime_error("no chain");
      chains.push_back(c);
    }
  }
};

KDL::JntArray toKdl(const JointVector& v, int n) {
  KDL::JntArray a(static_cast<unsigned>(n));
  for (int j = 0; j < n; ++j) a(static_cast<unsigned>(j)) = v[j];
  return a;
}

class DynamicsVsKdl : public ::testing::TestWithParam<std::string> {};

// M, C q̇, g, link poses and point Jacobians of `model` against KDL's from `urdf`, on kStates
// random states.
void expectAgreesWithKdl(const RobotModel& model, const std::string& urdf, double tolerance) {
  const int n = model.dof();
  KdlRobot kdl(urdf, n);
  const KDL::Chain& full = kdl.chains.back();
  ASSERT_EQ(static_cast<int>(full.getNrOfJoints()), n);
  KDL::ChainDynParam dyn_kdl(full, KDL::Vector(0, 0, -9.81));
  Dynamics dyn(model);

  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  JointVector q, dq, g;
  PointJacobian J;
  for (int i = 0; i < kStates; ++i) {
    test::randomState(model, rng, q, dq);
    dyn.update(q, dq);
    const KDL::JntArray kq = toKdl(q, n), kdq = toKdl(dq, n);
    KDL::JntSpaceInertiaMatrix H(static_cast<unsigned>(n));
    KDL::JntArray C(static_cast<unsigned>(n)), G(static_cast<unsigned>(n));
    ASSERT_GE(dyn_kdl.JntToMass(kq, H), 0);
    ASSERT_GE(dyn_kdl.JntToCoriolis(kq, kdq, C), 0);
    ASSERT_GE(dyn_kdl.JntToGravity(kq, G), 0);
    JointMatrix Hk(n, n);
    JointVector Ck(n), Gk(n);
    for (int r = 0; r < n; ++r) {
      Ck[r] = C(static_cast<unsigned>(r));
      Gk[r] = G(static_cast<unsigned>(r));
      for (int c = 0; c < n; ++c) Hk(r, c) = H(static_cast<unsigned>(r), static_cast<unsigned>(c));
    }
    ASSERT_TRUE(nearRel(dyn.massMatrix().reshaped(), Hk.reshaped(), tolerance)) << "M, state " << i;
    dyn.gravity(g);
    ASSERT_TRUE(nearRel(g, Gk, tolerance)) << "g, state " << i;
    ASSERT_TRUE(nearRel(JointVector(dyn.bias() - g), Ck, tolerance)) << "C dq, state " << i;

    // Link poses and the Jacobian of a random point fixed to a random link.
    const int k = 1 + static_cast<int>(rng() % static_cast<unsigned>(n));
    const KDL::Chain& chain = kdl.chains[static_cast<size_t>(k - 1)];
    KDL::JntArray kq_k(chain.getNrOfJoints());
    for (unsigned j = 0; j < chain.getNrOfJoints(); ++j) kq_k(j) = q[static_cast<int>(j)];
    KDL::Frame tip;
    KDL::ChainFkSolverPos_recursive(chain).JntToCart(kq_k, tip);
    const Eigen::Vector3d x_kdl(tip.p.x(), tip.p.y(), tip.p.z());
    ASSERT_TRUE(nearRel(dyn.linkPosition(k), x_kdl, tolerance)) << "link " << k << " position";
    Eigen::Matrix3d R_kdl;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        R_kdl(r, c) = tip.M(static_cast<unsigned>(r), static_cast<unsigned>(c));
    ASSERT_TRUE(nearRel(dyn.linkRotation(k).reshaped(), R_kdl.reshaped(), tolerance));

    const Eigen::Vector3d p_L(u(rng), u(rng), u(rng));
    dyn.pointJacobian(k, p_L, J);
    KDL::Jacobian jk(chain.getNrOfJoints());
    KDL::ChainJntToJacSolver(chain).JntToJac(kq_k, jk);
    const Eigen::Vector3d p_W = x_kdl + R_kdl * p_L;
    jk.changeRefPoint(KDL::Vector(p_W.x() - tip.p.x(), p_W.y() - tip.p.y(), p_W.z() - tip.p.z()));
    PointJacobian Jk = PointJacobian::Zero(3, n);
    for (unsigned c = 0; c < chain.getNrOfJoints(); ++c)
      for (unsigned r = 0; r < 3; ++r) Jk(static_cast<int>(r), static_cast<int>(c)) = jk(r, c);
    ASSERT_TRUE(nearRel(J.reshaped(), Jk.reshaped(), tolerance))
        << "Jacobian, link " << k << ", state " << i;
  }
}

TEST_P(DynamicsVsKdl, MassCoriolisGravityAndJacobiansAgree) {
  const std::string robot = GetParam();
  expectAgreesWithKdl(RobotModel::load(robot), test::modelFile(robot, ".urdf"), kRelTol);
}

// An arm no part of proprio was written for, from its URDF alone (MuJoCo's import, the
// generic defaults): Kinova's Gen3 (tests/data/gen3). Its inertia tensors are full, which
// MuJoCo's compiler diagonalises iteratively to about 1e-8 of the largest moment (below), so
// 1e-7 here.
TEST(DynamicsVsKdlUrdf, AnArmNeverSeenTheKinovaGen3) {
  const std::string urdf = test::dataFile("gen3/gen3.urdf");
  const RobotModel model = RobotModel::load(urdf);
  ASSERT_EQ(model.dof(), 7);
  EXPECT_DOUBLE_EQ(model.torqueLimit()[0], 39.0);
  EXPECT_DOUBLE_EQ(model.torqueLimit()[6], 9.0);
  EXPECT_DOUBLE_EQ(model.velocityLimit()[4], 1.2218);
  expectAgreesWithKdl(model, urdf, 1e-7);
}

// MuJoCo's own URDF import of our URDF gives the same dynamics as our MJCF: the two files
// describe one robot. MuJoCo's compiler diagonalises a full (non-diagonal) URDF inertia tensor
// iteratively, to about 1e-8 of the largest moment (the Panda's link 1 has 0.70 kg·m²); our
// MJCF states the principal axes exactly. So a full-inertia robot agrees to 1e-7 here; the
// exact comparison against KDL above holds to 1e-8.
TEST_P(DynamicsVsKdl, UrdfAndMjcfDescribeTheSameRobot) {
  const double tol = GetParam() == "panda" ? 1e-7 : kRelTol;
  const std::string robot = GetParam();
  const RobotModel mjcf = RobotModel::load(robot);
  const RobotModel urdf = RobotModel::load(test::modelFile(robot, ".urdf"));
  ASSERT_EQ(mjcf.dof(), urdf.dof());
  EXPECT_TRUE(nearRel(mjcf.positionLower(), urdf.positionLower(), 1e-9));
  EXPECT_TRUE(nearRel(mjcf.velocityLimit(), urdf.velocityLimit(), 1e-9));
  EXPECT_TRUE(nearRel(mjcf.torqueLimit(), urdf.torqueLimit(), 1e-9));
  Dynamics a(mjcf), b(urdf);
  std::mt19937_64 rng(11);
  JointVector q, dq;
  for (int i = 0; i < 200; ++i) {
    test::randomState(mjcf, rng, q, dq);
    a.update(q, dq);
    b.update(q, dq);
    ASSERT_TRUE(nearRel(a.massMatrix().reshaped(), b.massMatrix().reshaped(), tol));
    ASSERT_TRUE(nearRel(a.bias(), b.bias(), tol));
  }
}

// Cᵀq̇ (one recursive pass) against a central difference of M along q̇ with the identity
// Ṁq̇ = Cq̇ + Cᵀq̇, and against the skew symmetry q̇ᵀṀq̇ = 2 q̇ᵀCq̇. With h·‖q̇‖ = 1e-5 rad the
// difference is good to about 1e-9 relative (truncation h², rounding 1e-16/h), hence 1e-7.
TEST_P(DynamicsVsKdl, CoriolisTransposeTimesVelocity) {
  const RobotModel model = RobotModel::load(GetParam());
  Dynamics dyn(model), other(model);
  std::mt19937_64 rng(3);
  JointVector q, dq, mdq, g;
  for (int i = 0; i < 200; ++i) {
    test::randomState(model, rng, q, dq);
    dyn.update(q, dq);
    dyn.massMatrixDerivativeTimesVelocity(mdq);
    dyn.gravity(g);
    const JointVector cdq = dyn.bias() - g;
    ASSERT_TRUE(nearRel(JointVector(cdq + dyn.coriolisTransposeVelocity()), mdq, 1e-12));
    EXPECT_NEAR(dq.dot(mdq), 2.0 * dq.dot(cdq), 1e-9 * std::max(1.0, std::abs(dq.dot(mdq))));
    const double h = 1e-5 / dq.cwiseAbs().maxCoeff();
    other.update(JointVector(q + h * dq), dq);
    const JointMatrix mp = other.massMatrix();
    other.update(JointVector(q - h * dq), dq);
    const JointVector fd = ((mp - other.massMatrix()) / (2 * h)) * dq;
    ASSERT_TRUE(nearRel(mdq, fd, 1e-7)) << "state " << i;
  }
}

// Against MuJoCo's own algorithms on the same compiled model (the oracle the simulator runs):
// M with armature (mj_crb), C q̇ + g (mj_rne), link poses and point Jacobians (mj_jac). MuJoCo
// works in each subtree's centre-of-mass frame, we at the world origin: both exact, 1e-9.
void expectAgreesWithMujoco(const RobotModel& model) {
  const mjModel* m = model.mj();
  mjData* d = mj_makeData(m);
  const int n = model.dof();
  std::vector<mjtNum> dense(static_cast<size_t>(n * n)), rne(static_cast<size_t>(n)),
      jac(static_cast<size_t>(3 * n));
  Dynamics dyn(model);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  JointVector q, dq;
  PointJacobian J;
  for (int i = 0; i < 300; ++i) {
    test::randomState(model, rng, q, dq);
    for (int j = 0; j < n; ++j) {
      d->qpos[m->jnt_qposadr[j]] = q[j];
      d->qvel[j] = dq[j];
    }
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_fullM(m, dense.data(), d->qM);
    mj_comVel(m, d);
    mj_rne(m, d, 0, rne.data());
    dyn.update(q, dq);
    JointMatrix Mm(n, n);
    JointVector bm(n);
    for (int r = 0; r < n; ++r) {
      bm[r] = rne[static_cast<size_t>(r)];
      for (int c = 0; c < n; ++c) Mm(r, c) = dense[static_cast<size_t>(r * n + c)];
    }
    ASSERT_TRUE(nearRel(dyn.massMatrix().reshaped(), Mm.reshaped(), 1e-9)) << "M, state " << i;
    ASSERT_TRUE(nearRel(dyn.bias(), bm, 1e-9)) << "C dq + g, state " << i;
    const int k = 1 + static_cast<int>(rng() % static_cast<unsigned>(n));
    const int b = model.linkBody(k);
    ASSERT_TRUE(nearRel(dyn.linkPosition(k),
                        Eigen::Vector3d(d->xpos[3 * b], d->xpos[3 * b + 1], d->xpos[3 * b + 2]),
                        1e-9));
    ASSERT_TRUE(nearRel(dyn.jointOrigin(k),
                        Eigen::Vector3d(d->xanchor[3 * (k - 1)], d->xanchor[3 * (k - 1) + 1],
                                        d->xanchor[3 * (k - 1) + 2]),
                        1e-9));
    const Eigen::Vector3d p_W = dyn.linkPosition(k) + Eigen::Vector3d(u(rng), u(rng), u(rng));
    dyn.pointJacobianWorld(k, p_W, J);
    mj_jac(m, d, jac.data(), nullptr, p_W.data(), b);
    PointJacobian Jm(3, n);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < n; ++c) Jm(r, c) = jac[static_cast<size_t>(r * n + c)];
    ASSERT_TRUE(nearRel(J.reshaped(), Jm.reshaped(), 1e-9)) << "Jacobian, state " << i;
  }
  mj_deleteData(d);
}

TEST_P(DynamicsVsKdl, AgreesWithMujoco) { expectAgreesWithMujoco(RobotModel::load(GetParam())); }

TEST(DynamicsVsMujocoUrdf, TheKinovaGen3) {
  expectAgreesWithMujoco(RobotModel::load(test::dataFile("gen3/gen3.urdf")));
}

INSTANTIATE_TEST_SUITE_P(BuiltinRobots, DynamicsVsKdl, ::testing::Values("iiwa14", "panda"));

}  // namespace
}  // namespace proprio
