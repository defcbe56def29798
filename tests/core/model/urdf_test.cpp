// A user's URDF as robot makers' packages write it: collision meshes behind package:// URIs,
// visuals of other formats, boxes, meshes that are not there (src/core/model/urdf.cpp).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <regex>
#include <vector>

#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/core/robot_model.h"
#include "proprio/sim/simulator.h"
#include "support/helpers.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;
using Eigen::Vector3d;

// A closed cylinder along z (radius r, z in [-h, h]) as a binary STL, in the file's units.
void writeCylinderStl(const fs::path& file, double r, double h, int segments = 24) {
  std::vector<std::array<Vector3d, 3>> tris;
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * M_PI * i / segments, a1 = 2 * M_PI * (i + 1) / segments;
    const Vector3d p0(r * std::cos(a0), r * std::sin(a0), 0),
        p1(r * std::cos(a1), r * std::sin(a1), 0);
    const Vector3d lo(0, 0, -h), hi(0, 0, h);
    tris.push_back({p0 + lo, p1 + lo, p1 + hi});
    tris.push_back({p0 + lo, p1 + hi, p0 + hi});
    tris.push_back({lo, p1 + lo, p0 + lo});
    tris.push_back({hi, p0 + hi, p1 + hi});
  }
  std::ofstream out(file, std::ios::binary);
  const std::string header(80, ' ');
  out.write(header.data(), 80);
  const auto count = static_cast<std::uint32_t>(tris.size());
  out.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : tris) {
    float f[12] = {0, 0, 0};
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) f[3 + 3 * v + k] = static_cast<float>(t[v][k]);
    out.write(reinterpret_cast<const char*>(f), sizeof f);
    const std::uint16_t attr = 0;
    out.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

constexpr const char* kInertial =
    R"(<inertial><origin xyz="0 0 0.05"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>)";

// Three links: a mesh of a ROS package (in millimetres, turned by its origin) and a visual of
// another format, a mesh that is not there, a box.
std::string meshyUrdf() {
  const std::string in = kInertial;
  return R"(<?xml version="1.0"?>
<robot name="meshy">
  <link name="base">)" +
         in + R"(</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 0 1"/><limit effort="50" velocity="2" lower="-3" upper="3"/></joint>
  <link name="l1">)" +
         in + R"(
    <visual><geometry><mesh filename="package://meshy_description/meshes/visual/l1.dae"/></geometry></visual>
    <collision><origin xyz="0 0 0.15" rpy="0 1.5707963267948966 0"/>
      <geometry><mesh filename="package://meshy_description/meshes/l1.stl" scale="0.001 0.001 0.001"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit effort="40" velocity="2" lower="-2" upper="2"/></joint>
  <link name="l2">)" +
         in + R"(
    <collision><geometry><mesh filename="../meshes/missing.stl"/></geometry></collision>
  </link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.25 0 0"/><axis xyz="0 1 0"/><limit effort="30" velocity="3" lower="-2" upper="2"/></joint>
  <link name="l3">)" +
         in + R"(
    <collision><origin xyz="0 0 0.1"/><geometry><box size="0.04 0.06 0.2"/></geometry></collision>
  </link>
</robot>
)";
}

class Urdf : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("proprio_urdf_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "meshy_description" / "urdf");
    fs::create_directories(root_ / "meshy_description" / "meshes");
    writeCylinderStl(root_ / "meshy_description" / "meshes" / "l1.stl", 40.0, 100.0);
    urdf_ = root_ / "meshy_description" / "urdf" / "meshy.urdf";
    write(meshyUrdf());
  }
  void TearDown() override { fs::remove_all(root_); }
  void write(const std::string& text) const { std::ofstream(urdf_) << text; }

  fs::path root_, urdf_;
};

// Each capsule of a link as MuJoCo holds it: sphere centres and radius, in the link's frame.
struct Spheres {
  std::vector<Vector3d> centres;
  double radius = 0.0;
  int cylinders = 0;
  Vector3d cylinder_axis = Vector3d::Zero();
};
Spheres spheresOf(const RobotModel& m, int link) {
  const mjModel* mj = m.mj();
  Spheres s;
  for (int g = 0; g < mj->ngeom; ++g) {
    if (mj->geom_bodyid[g] != m.linkBody(link)) continue;
    if (mj->geom_type[g] == mjGEOM_CYLINDER) {
      ++s.cylinders;
      const double* q = mj->geom_quat + 4 * g;
      s.cylinder_axis = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix().col(2);
    }
    if (mj->geom_type[g] != mjGEOM_SPHERE) continue;
    s.centres.emplace_back(mj->geom_pos[3 * g], mj->geom_pos[3 * g + 1], mj->geom_pos[3 * g + 2]);
    s.radius = mj->geom_size[3 * g];
  }
  return s;
}

bool near(const Vector3d& a, const Vector3d& b, double tol) { return (a - b).norm() < tol; }

// The two models' M(q) and C q̇ + g at random states, bit for bit.
void expectSameDynamics(const RobotModel& x, const RobotModel& y) {
  ASSERT_EQ(x.dof(), y.dof());
  Dynamics a(x), b(y);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 20; ++i) {
    JointVector q(x.dof()), dq(x.dof());
    for (int j = 0; j < x.dof(); ++j) {
      q[j] = u(rng);
      dq[j] = u(rng);
    }
    a.update(q, dq);
    b.update(q, dq);
    EXPECT_EQ(a.massMatrix(), b.massMatrix());
    EXPECT_EQ(a.bias(), b.bias());
  }
}

TEST_F(Urdf, MeshesAndBoxesBecomeCapsulesAndMissingMeshesTheLinksSegment) {
  const RobotModel m = RobotModel::load(urdf_.string());
  ASSERT_EQ(m.dof(), 3);
  EXPECT_DOUBLE_EQ(m.torqueLimit()[0], 50.0);
  EXPECT_DOUBLE_EQ(m.velocityLimit()[2], 3.0);
  // l1: the package's mesh, found from the URDF's ancestors, fitted: radius 4 cm, its axis the
  // link's x (the origin's pitch), 20 cm long with the caps.
  const Spheres l1 = spheresOf(m, 1);
  ASSERT_EQ(l1.centres.size(), 2u);
  EXPECT_EQ(l1.cylinders, 1);
  EXPECT_NEAR(std::abs(l1.cylinder_axis.x()), 1.0, 1e-6) << l1.cylinder_axis;
  EXPECT_NEAR(l1.radius, 0.04, 1e-4);
  const bool forward = l1.centres[0].x() < l1.centres[1].x();
  EXPECT_TRUE(near(l1.centres[forward ? 0 : 1], Vector3d(-0.06, 0, 0.15), 1e-4)) << l1.centres[0];
  EXPECT_TRUE(near(l1.centres[forward ? 1 : 0], Vector3d(0.06, 0, 0.15), 1e-4)) << l1.centres[1];
  // l2: no mesh there: the segment to the next joint, radius 5 cm.
  const Spheres l2 = spheresOf(m, 2);
  ASSERT_EQ(l2.centres.size(), 2u);
  EXPECT_NEAR(l2.radius, 0.05, 1e-12);
  EXPECT_TRUE(near(l2.centres[0], Vector3d::Zero(), 1e-9) ||
              near(l2.centres[1], Vector3d::Zero(), 1e-9));
  EXPECT_TRUE(near(l2.centres[0], Vector3d(0.25, 0, 0), 1e-9) ||
              near(l2.centres[1], Vector3d(0.25, 0, 0), 1e-9));
  // l3: the box along its longest side, the mean half-width of the others as radius.
  const Spheres l3 = spheresOf(m, 3);
  ASSERT_EQ(l3.centres.size(), 2u);
  EXPECT_NEAR(l3.radius, 0.025, 1e-12);
  EXPECT_NEAR(std::min(l3.centres[0].z(), l3.centres[1].z()), 0.025, 1e-9);
  EXPECT_NEAR(std::max(l3.centres[0].z(), l3.centres[1].z()), 0.175, 1e-9);
  // Each replacement said, naming the link and the file.
  ASSERT_EQ(m.notes().size(), 3u);
  EXPECT_NE(m.notes()[0].find("'l1': a capsule fitted to collision mesh"), std::string::npos)
      << m.notes()[0];
  EXPECT_NE(m.notes()[1].find("'../meshes/missing.stl' not found"), std::string::npos)
      << m.notes()[1];
  EXPECT_NE(m.notes()[2].find("'l3': its collision box"), std::string::npos) << m.notes()[2];
  // The simulator builds its scene from the same prepared model.
  SimulationOptions o;
  o.scenario = "free";
  o.duration_s = 0.2;
  EXPECT_NO_THROW(simulate(m, urdf_.string(), o));
}

// Geometry is not dynamics: the model with capsules in place of meshes moves as the one with no
// geometry at all, at random states, to the last bit MuJoCo computes.
TEST_F(Urdf, PreparedGeometryLeavesTheDynamicsAlone) {
  const RobotModel meshy = RobotModel::load(urdf_.string());
  const std::string bare_text = std::regex_replace(
      std::regex_replace(meshyUrdf(), std::regex("<visual>[\\s\\S]*?</visual>"), ""),
      std::regex("<collision>[\\s\\S]*?</collision>"), "");
  const fs::path bare = root_ / "bare.urdf";
  std::ofstream(bare) << bare_text;
  const RobotModel plain = RobotModel::load(bare.string());
  EXPECT_EQ(plain.notes().size(), 3u);  // each moving link: no geometry, the segment's capsule
  expectSameDynamics(meshy, plain);
}

// A hand's prismatic finger is held at 0 and moves with the last link, its mass with it: the arm
// loads as the same arm with the finger's joint written fixed.
TEST_F(Urdf, APrismaticFingerIsHeldFixedWithItsMass) {
  auto withFinger = [](const std::string& type) {
    std::string text = meshyUrdf();
    const std::string finger =
        "<joint name=\"finger\" type=\"" + type +
        "\"><parent link=\"l3\"/><child link=\"f\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"0 1 0\"/>"
        "<limit effort=\"20\" velocity=\"0.2\" lower=\"0\" upper=\"0.04\"/></joint><link "
        "name=\"f\">" +
        std::string(kInertial) + "</link>";
    return text.insert(text.find("</robot>"), finger);
  };
  write(withFinger("prismatic"));
  const RobotModel hand = RobotModel::load(urdf_.string());
  const fs::path fixed = root_ / "meshy_description" / "urdf" / "fixed.urdf";
  std::ofstream(fixed) << withFinger("fixed");
  const RobotModel welded = RobotModel::load(fixed.string());
  ASSERT_EQ(hand.dof(), 3);
  ASSERT_EQ(hand.notes().size(), 4u);
  EXPECT_NE(hand.notes()[0].find("joint 'finger': prismatic, held fixed at 0"), std::string::npos)
      << hand.notes()[0];
  expectSameDynamics(hand, welded);
}

// Revolute joints off the arm's chain (a gripper's two fingers on the last link, a camera's pan
// joint beside the arm on link 1, which mimics joint 1) are held at 0: the arm is the chain of
// most moving joints, ending where two ways are as long.
TEST_F(Urdf, RevoluteJointsOffTheChainAreHeldFixed) {
  auto branched = [](const std::string& type) {
    std::string text = meshyUrdf();
    std::string extra;
    for (const auto& [joint, parent] :
         {std::pair<std::string, std::string>{"pan", "l1"}, {"finger_a", "l3"}, {"finger_b", "l3"}})
      extra += "<joint name=\"" + joint + "\" type=\"" + type + "\"><parent link=\"" + parent +
               "\"/><child link=\"" + joint +
               "_link\"/><origin xyz=\"0.05 0 0.1\"/>"
               "<axis xyz=\"1 0 0\"/><limit effort=\"5\" velocity=\"1\" lower=\"-1\" "
               "upper=\"1\"/>" +
               (joint == "pan" ? "<mimic joint=\"j1\"/>" : "") + "</joint><link name=\"" + joint +
               "_link\">" + kInertial + "</link>";
    return text.insert(text.find("</robot>"), extra);
  };
  write(branched("revolute"));
  const RobotModel arm = RobotModel::load(urdf_.string());
  const fs::path fixed = root_ / "meshy_description" / "urdf" / "fixed.urdf";
  std::ofstream(fixed) << branched("fixed");
  const RobotModel welded = RobotModel::load(fixed.string());
  ASSERT_EQ(arm.dof(), 3);
  EXPECT_EQ(arm.jointNames(), welded.jointNames());
  int off = 0;
  for (const auto& note : arm.notes()) off += note.find("off the arm's chain") != std::string::npos;
  EXPECT_EQ(off, 2);
  EXPECT_NE(arm.notes()[0].find("joint 'pan': mimics another, held fixed at 0"), std::string::npos)
      << arm.notes()[0];
  expectSameDynamics(arm, welded);
}

TEST_F(Urdf, BadNumbersAndBadXmlAreNamedWithTheirLine) {
  std::string text = meshyUrdf();
  text.replace(text.find("velocity=\"2\""), 12, "velocity=\"fast\"");
  write(text);
  const std::string limit = test::errorOf([&] { RobotModel::load(urdf_.string()); });
  EXPECT_NE(limit.find("meshy.urdf:5: <limit velocity=\"fast\">: expected 1 finite number"),
            std::string::npos)
      << limit;
  text = meshyUrdf();
  const std::string sized = "<box size=\"0.04 0.06 0.2\"/>";
  text.replace(text.find(sized), sized.size(), "<box/>");
  write(text);
  const std::string box = test::errorOf([&] { RobotModel::load(urdf_.string()); });
  EXPECT_NE(box.find("meshy.urdf:19: <box> has no size (3 numbers)"), std::string::npos) << box;
  write(meshyUrdf().substr(0, 300));
  const std::string xml = test::errorOf([&] { RobotModel::load(urdf_.string()); });
  EXPECT_NE(xml.find("meshy.urdf:"), std::string::npos) << xml;
  EXPECT_NE(xml.find("malformed XML"), std::string::npos) << xml;
}

// A file proprio rewrites (here the Gen3's with one visual mesh added) keeps every number of the
// file it came from: the same dynamics and geometry, bit for bit, as the file loaded as it is.
TEST(UrdfRewritten, KeepsTheFilesNumbersExactly) {
  const std::string gen3 = test::dataFile("gen3/gen3.urdf");
  std::ifstream in(gen3);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t link3 = text.find("<link name=\"link3\">");
  ASSERT_NE(link3, std::string::npos);
  text.insert(text.find('>', link3) + 1,
              "<visual><geometry><mesh filename=\"package://kortex_description/l3.dae\"/>"
              "</geometry></visual>");
  const fs::path copy =
      fs::temp_directory_path() / ("proprio_gen3_visual_" + std::to_string(::getpid()) + ".urdf");
  std::ofstream(copy) << text;
  const RobotModel rewritten = RobotModel::load(copy.string());
  const RobotModel original = RobotModel::load(gen3);
  fs::remove(copy);
  EXPECT_TRUE(rewritten.notes().empty());  // a visual dropped is no change to what proprio uses
  const mjModel* a = rewritten.mj();
  const mjModel* b = original.mj();
  ASSERT_EQ(a->ngeom, b->ngeom);
  for (int i = 0; i < 3 * a->ngeom; ++i) {
    EXPECT_EQ(a->geom_pos[i], b->geom_pos[i]);
    EXPECT_EQ(a->geom_size[i], b->geom_size[i]);
  }
  expectSameDynamics(rewritten, original);
  EXPECT_EQ(rewritten.velocityLimit(), original.velocityLimit());
  EXPECT_EQ(rewritten.torqueLimit(), original.torqueLimit());
}

// The built-in robots' URDFs hold capsules already: proprio loads them as they are.
TEST(UrdfBuiltin, OwnUrdfsNeedNoNotes) {
  for (const char* robot : {"iiwa14", "panda"})
    EXPECT_TRUE(RobotModel::load(test::modelFile(robot, ".urdf")).notes().empty()) << robot;
  EXPECT_TRUE(RobotModel::load(test::dataFile("gen3/gen3.urdf")).notes().empty());
}

}  // namespace
}  // namespace proprio
