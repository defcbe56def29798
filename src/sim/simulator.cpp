#include "proprio/simulator.h"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "proprio/dynamics.h"
#include "proprio/error.h"
#include "proprio/filters.h"
#include "proprio/skeleton.h"
#include "sim/geometry.h"
#include "sim/planner.h"

namespace proprio {
namespace fs = std::filesystem;

namespace {

using Vec3 = Eigen::Vector3d;

// --- The obstacles every scene carries, parked far below the robot until an episode uses them.
constexpr double kPostRadius = 0.03, kPostHalfLength = 0.12;      // hard static post
constexpr double kObjectRadius = 0.04, kObjectHalfLength = 0.06;  // hard moving object
constexpr double kPusherRadius = 0.05;                            // soft pusher (hand, forearm)
constexpr double kForceCap = 150.0;  // N: an episode backs off beyond this
// Ground truth "touching": an obstacle within this distance of a link's surface. Contacts are
// detected from 2 mm (geom margin) but push only when the surfaces overlap (geom gap), so a
// rattle of sub-millimetre separations during an impact stays one contact.
constexpr double kTouchDistance = 0.001;
// A strike within one output period, when the period's contact impulse reaches this (N·s: 10 N
// for 2 ms, what the momentum observer can feel): a stretch of one sample is kept for it, and a
// contact that begins and ends between two output instants is labelled on the second.
constexpr double kStrikeImpulse = 0.02;

const char* kObstacleXml = R"(
    <body name="proprio_post_base" mocap="true" pos="0 0 -10">
      <body name="proprio_post">
        <joint name="proprio_post_slide" type="slide" axis="1 0 0" limited="false"
               stiffness="20000" damping="490" springref="0"/>
        <geom name="proprio_post_g" margin="0.002" gap="0.002" friction="0.3 0.005 0.0001" priority="1" type="capsule" size="0.03 0.12"
              mass="3" contype="0" conaffinity="1" solref="0.01 1.5" rgba="0.6 0.3 0.2 1"
              group="1"/>
      </body>
    </body>
    <body name="proprio_object_base" mocap="true" pos="0 0 -11">
      <body name="proprio_object">
        <joint name="proprio_object_slide" type="slide" axis="1 0 0" limited="false"
               stiffness="5000" damping="90" springref="0"/>
        <geom name="proprio_object_g" margin="0.002" gap="0.002" friction="0.3 0.005 0.0001" priority="1" type="capsule" size="0.04 0.06" mass="2" contype="0"
              conaffinity="1" solref="0.01 1.5" rgba="0.3 0.3 0.7 1" group="1"/>
      </body>
    </body>
    <body name="proprio_pusher_base" mocap="true" pos="0 0 -12">
      <body name="proprio_pusher">
        <joint name="proprio_pusher_slide" type="slide" axis="1 0 0" limited="false"
               stiffness="800" damping="40" springref="0"/>
        <geom name="proprio_pusher_g" margin="0.002" gap="0.002" friction="0.5 0.005 0.0001" priority="1" type="sphere" size="0.05" mass="1" contype="0"
              conaffinity="1" solref="0.03 1.5" solimp="0.8 0.95 0.01" rgba="0.9 0.7 0.6 1"
              group="1"/>
      </body>
    </body>
)";

// kForcePush: no obstacle, a force applied at a body-fixed point of the link (a force-controlled
// pusher), its profile a ramp up, a hold and a ramp down; hard or soft by its rise time.
enum class Kind { kPost, kHardObject, kSoftPusher, kSoftHold, kGuided, kForcePush, kClamp };

// The fixed posts: the hard static one, and the clamp (a post that does not give way).
bool isPost(Kind k) { return k == Kind::kPost || k == Kind::kClamp; }

// A force push is "hard" when its force's 10-90 % rise is shorter than this, s (its pushes
// rise in 5-25 ms or in 60-200 ms, as the independent generator of issue #14 does).
constexpr double kHardRiseS = 0.04;

struct Labels {
  const char* hardness;
  const char* motion;
  const char* intent;
};

Labels labelsOf(Kind k) {
  switch (k) {
    case Kind::kPost:
    case Kind::kClamp:
      return {"hard", "static", "accidental"};
    case Kind::kHardObject:
      return {"hard", "dynamic", "accidental"};
    case Kind::kSoftPusher:
      return {"soft", "dynamic", "accidental"};
    case Kind::kSoftHold:
      return {"soft", "static", "accidental"};
    case Kind::kGuided:
      return {"soft", "dynamic", "intended"};
    case Kind::kForcePush:
      return {"soft", "dynamic", "accidental"};  // hardness: the episode's rise (kHardRiseS)
  }
  return {"", "", ""};
}

// One contact episode: an obstacle brought to a point of a link, pressed, held and withdrawn.
struct Episode {
  Kind kind;
  double t_appear, t_contact, t_press_end, t_hold_end, t_end;
  int link;
  Vec3 p_L, n_L;     // surface point and outward normal in the link frame
  Vec3 post_center;  // static post: fixed pose
  Eigen::Vector4d post_quat;
  double approach_gap;           // m, start distance of moving objects
  double approach_speed = 0.0;   // m/s: a moving object's speed when it reaches the link (0: eased)
  double depth;                  // m, commanded depth past the surface
  double force_cap = kForceCap;  // N: beyond this it backs off (the robot's or the person's limit)
  double backed_off_at = -1.0;   // time the force cap made it withdraw
  Vec3 push_force_L = Vec3::Zero();  // force push: its peak force, link frame, N
  double rise_s = 0.0;               // force push: the 10-90 % rise of its force, s
  double gap_at_back_off = 0.0;      // the object's gap when it started to withdraw, m
  bool active(double t) const { return t >= t_appear && t < t_end; }
  bool spawn_checked = false;  // closed loop: the arm's actual pose checked when it appears
};

// Scene: the robot model's MJCF plus the obstacles, loaded through MuJoCo's virtual file system.
mjModel* loadScene(const RobotModel& nominal) {
  std::string xml;
  const fs::path path(nominal.path());
  if (path.extension() == ".urdf") {
    // MuJoCo converts the URDF; save what it compiled as MJCF.
    std::array<char, 1000> err{};
    const fs::path tmp =
        fs::temp_directory_path() / ("proprio_urdf_" + std::to_string(::getpid()) + ".xml");
    mj_saveLastXML(tmp.c_str(), nominal.mj(), err.data(), static_cast<int>(err.size()));
    std::ifstream in(tmp);
    std::stringstream ss;
    ss << in.rdbuf();
    xml = ss.str();
    fs::remove(tmp);
  } else {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    xml = ss.str();
  }
  const size_t end = xml.rfind("</worldbody>");
  if (end == std::string::npos) throw Error("simulator: " + path.string() + " has no <worldbody>");
  xml.insert(end, kObstacleXml);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const std::string name = "proprio_scene.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0)
    throw Error("simulator: cannot create the scene in MuJoCo's virtual file system");
  const int id = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[id], xml.data(), xml.size());
  std::array<char, 1000> err{};
  mjModel* m = mj_loadXML(name.c_str(), vfs.get(), err.data(), static_cast<int>(err.size()));
  mj_deleteVFS(vfs.get());
  if (!m) throw Error("simulator: scene for '" + nominal.name() + "' does not load: " + err.data());
  return m;
}

// The simulated robot differs from the nominal one: link masses, centres of mass, a payload.
void applyModelError(mjModel* m, const RobotModel& nominal, const SimulationOptions& o) {
  std::mt19937_64 rng(o.robot_seed * 7919 + 17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 1; k <= nominal.dof(); ++k) {
    const int b = nominal.linkBody(k);
    const double scale = 1.0 + o.mass_error * u(rng);
    m->body_mass[b] *= scale;
    for (int i = 0; i < 3; ++i) m->body_inertia[3 * b + i] *= scale;
    for (int i = 0; i < 3; ++i) m->body_ipos[3 * b + i] += o.com_error_m * u(rng);
  }
  if (o.payload_kg > 0.0) {
    // A point mass at the flange, merged into the last link's inertia exactly.
    const int b = nominal.linkBody(nominal.dof());
    const double m0 = m->body_mass[b], mp = o.payload_kg, mt = m0 + mp;
    const Vec3 c0(m->body_ipos + 3 * b), cp = nominal.flangeInLastLink();
    const Vec3 c = (m0 * c0 + mp * cp) / mt;
    const Eigen::Quaterniond q0(m->body_iquat[4 * b], m->body_iquat[4 * b + 1],
                                m->body_iquat[4 * b + 2], m->body_iquat[4 * b + 3]);
    const Eigen::Matrix3d R0 = q0.toRotationMatrix();
    const Eigen::Matrix3d I0 = R0 * Vec3(m->body_inertia + 3 * b).asDiagonal() * R0.transpose();
    auto shift = [](double mass, const Vec3& d) {
      return mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    };
    const Eigen::Matrix3d I = I0 + shift(m0, c0 - c) + shift(mp, cp - c);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    Eigen::Matrix3d V = eig.eigenvectors();
    if (V.determinant() < 0) V.col(0) *= -1.0;
    const Eigen::Quaterniond q(V);
    m->body_mass[b] = mt;
    for (int i = 0; i < 3; ++i) {
      m->body_ipos[3 * b + i] = c[i];
      m->body_inertia[3 * b + i] = eig.eigenvalues()[i];
    }
    m->body_iquat[4 * b] = q.w();
    m->body_iquat[4 * b + 1] = q.x();
    m->body_iquat[4 * b + 2] = q.y();
    m->body_iquat[4 * b + 3] = q.z();
  }
}

double smoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

}  // namespace

std::vector<std::string> scenarioNames() {
  return {"free",        "hard_static", "hard_dynamic", "soft_dynamic", "clamp",
          "static_load", "mixed",       "guided",       "force_push"};
}

namespace {

// Whether the segment [a, b] of radius r is clear of (does not cut into) every capsule of the
// arm at its actual pose (MuJoCo's current body poses).
bool clearOfArm(const mjData* d, const std::vector<sim::Capsule>& capsules,
                const std::vector<int>& link_body, int base_body, const Vec3& a, const Vec3& b,
                double r) {
  for (const sim::Capsule& c : capsules) {
    const int body = c.link > 0 ? link_body[static_cast<size_t>(c.link)] : base_body;
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * body);
    const Eigen::Map<const Vec3> x(d->xpos + 3 * body);
    if (sim::segmentDistance(a, b, x + R * c.a_L, x + R * c.b_L) < r + c.radius) return false;
  }
  return true;
}

// The controller's torque under a reaction command (closed loop): blend × the command's torque
// + (1 − blend) × the normal one in `tau`. The command holds a position with the controller's
// own impedance, or adds a torque to gravity compensation, both with the nominal model's bias.
void applyReaction(const ReactionCommand& c, double stiffness, const JointVector& damping,
                   const JointVector& q, const JointVector& dq, const JointVector& bias,
                   JointVector& tau) {
  if (c.mode == ReactionCommand::Mode::kNominal || !(c.blend > 0.0)) return;
  JointVector reaction;
  if (c.mode == ReactionCommand::Mode::kHold)
    reaction = stiffness * (c.q_ref - q) + damping.cwiseProduct(c.dq_ref - dq) + bias;
  else
    reaction = bias + c.tau - c.damping.cwiseProduct(dq);
  tau = c.blend * reaction + (1.0 - c.blend) * tau;
}

}  // namespace

Recording simulate(const RobotModel& nominal, const std::string& robot_name,
                   const SimulationOptions& o) {
  const auto names = scenarioNames();
  if (std::find(names.begin(), names.end(), o.scenario) == names.end()) {
    std::string list;
    for (const auto& s : names) list += (list.empty() ? "" : ", ") + s;
    throw Error("simulate: unknown scenario '" + o.scenario + "' (" + list + ")");
  }
  if (!(o.duration_s > 0.0)) throw Error("simulate: duration must be positive");
  if (!(o.physics_rate_hz >= 100.0)) throw Error("simulate: physics rate must be at least 100 Hz");
  const double ratio = o.physics_rate_hz / o.output_rate_hz;
  const int decimation = static_cast<int>(std::lround(ratio));
  if (!(o.output_rate_hz > 0.0) || decimation < 1 || std::abs(ratio - decimation) > 1e-9)
    throw Error("simulate: output rate " + std::to_string(o.output_rate_hz) +
                " Hz must divide the physics rate " + std::to_string(o.physics_rate_hz) + " Hz");
  if (!(o.stiffness > 0.0)) throw Error("simulate: stiffness must be positive");

  const int n = nominal.dof();
  std::unique_ptr<mjModel, void (*)(mjModel*)> model(loadScene(nominal), mj_deleteModel);
  mjModel* m = model.get();
  m->opt.timestep = 1.0 / o.physics_rate_hz;
  applyModelError(m, nominal, o);
  // Contact stiffness of the obstacles: MuJoCo's time constant (stiffness ∝ 1 / timeconst²).
  for (const char* g : {"proprio_post_g", "proprio_object_g", "proprio_pusher_g"}) {
    const int id = mj_name2id(m, mjOBJ_GEOM, g);
    if (id >= 0) m->geom_solref[mjNREF * id] *= o.contact_timeconst_scale;
  }
  std::unique_ptr<mjData, void (*)(mjData*)> data(mj_makeData(m), mj_deleteData);
  mjData* d = data.get();

  // Robot joints, bodies and geoms in the scene (same names as in the nominal model).
  std::vector<int> qadr(static_cast<size_t>(n)), vadr(static_cast<size_t>(n));
  std::vector<int> body_link(static_cast<size_t>(m->nbody), 0);
  std::vector<int> link_body(static_cast<size_t>(n + 1), 0);  // link k's body (k = 1..n)
  for (int k = 1; k <= n; ++k) {
    const std::string& jn = nominal.jointNames()[static_cast<size_t>(k - 1)];
    const int j = mj_name2id(m, mjOBJ_JOINT, jn.c_str());
    if (j < 0) throw Error("simulate: joint '" + jn + "' missing from the scene");
    qadr[static_cast<size_t>(k - 1)] = m->jnt_qposadr[j];
    vadr[static_cast<size_t>(k - 1)] = m->jnt_dofadr[j];
    body_link[static_cast<size_t>(m->jnt_bodyid[j])] = k;
    link_body[static_cast<size_t>(k)] = m->jnt_bodyid[j];
  }
  // Robot geoms touch obstacles but not each other (the planner keeps links apart).
  for (int g = 0; g < m->ngeom; ++g) {
    const std::string gname = mj_id2name(m, mjOBJ_GEOM, g) ? mj_id2name(m, mjOBJ_GEOM, g) : "";
    if (gname.rfind("proprio_", 0) == 0) continue;
    m->geom_contype[g] = 1;
    m->geom_conaffinity[g] = 0;
  }
  const int post_mocap = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "proprio_post_base")];
  const int object_mocap = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "proprio_object_base")];
  const int object_joint = mj_name2id(m, mjOBJ_JOINT, "proprio_object_slide");
  const int pusher_mocap = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "proprio_pusher_base")];
  const int pusher_joint = mj_name2id(m, mjOBJ_JOINT, "proprio_pusher_slide");
  const std::array<int, 3> obstacle_geoms = {mj_name2id(m, mjOBJ_GEOM, "proprio_post_g"),
                                             mj_name2id(m, mjOBJ_GEOM, "proprio_object_g"),
                                             mj_name2id(m, mjOBJ_GEOM, "proprio_pusher_g")};
  auto isObstacle = [&](int g) {
    return std::find(obstacle_geoms.begin(), obstacle_geoms.end(), g) != obstacle_geoms.end();
  };
  auto park = [&](int mocap, double z) {
    d->mocap_pos[3 * mocap] = 0.0;
    d->mocap_pos[3 * mocap + 1] = 0.0;
    d->mocap_pos[3 * mocap + 2] = z;
  };
  auto place = [&](int mocap, const Vec3& p, const Eigen::Vector4d& q) {
    for (int i = 0; i < 3; ++i) d->mocap_pos[3 * mocap + i] = p[i];
    for (int i = 0; i < 4; ++i) d->mocap_quat[4 * mocap + i] = q[i];
  };

  // Nominal model for the controller, the planner and the skeleton.
  Dynamics nom(nominal), plan_dyn(nominal);
  const Skeleton skeleton(nominal);
  const std::vector<sim::Capsule> capsules = sim::robotCapsules(nominal);
  sim::Planner planner(nominal, o.seed, o.speed_scale, o.first_traj_id);
  std::mt19937_64 rng(o.seed * 104729 + 3);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);

  // Damping of the impedance law: ζ of each joint's own inertia at home.
  nom.update(planner.home(), JointVector::Zero(n));
  JointVector damping(n);
  for (int j = 0; j < n; ++j)
    damping[j] = 2.0 * o.damping_ratio * std::sqrt(o.stiffness * nom.massMatrix()(j, j));

  // Sensor imperfections, fixed for the robot.
  std::mt19937_64 robot_rng(o.robot_seed * 31 + 5);
  std::uniform_real_distribution<double> Ur(-1.0, 1.0);
  JointVector offset(n), ripple_phase(n);
  for (int j = 0; j < n; ++j) {
    offset[j] = o.torque_offset * Ur(robot_rng);
    ripple_phase[j] = M_PI * Ur(robot_rng);
  }
  const double encoder_step = 2.0 * M_PI / std::pow(2.0, o.encoder_bits);

  // Start at home, at rest.
  for (int j = 0; j < n; ++j) d->qpos[qadr[static_cast<size_t>(j)]] = planner.home()[j];
  park(post_mocap, -10.0);
  park(object_mocap, -11.0);
  park(pusher_mocap, -12.0);
  mj_forward(m, d);

  // Episodes.
  std::vector<Kind> kinds;
  if (o.scenario == "hard_static") kinds = {Kind::kPost};
  if (o.scenario == "clamp") kinds = {Kind::kClamp};
  if (o.scenario == "hard_dynamic") kinds = {Kind::kHardObject};
  if (o.scenario == "soft_dynamic") kinds = {Kind::kSoftPusher};
  if (o.scenario == "static_load") kinds = {Kind::kSoftHold};
  if (o.scenario == "mixed") kinds = {Kind::kHardObject, Kind::kSoftPusher};
  if (o.scenario == "guided") kinds = {Kind::kGuided};
  if (o.scenario == "force_push") kinds = {Kind::kForcePush};
  std::vector<Episode> episodes;
  double next_episode = 1.0 + o.contact_gap_s * U(rng);

  // Planned world pose of a link-fixed point and normal at time t.
  JointVector qd(n), dqd(n), ddqd(n);
  auto plannedPoint = [&](double t, int link, const Vec3& p_L, const Vec3& n_L, Vec3& p, Vec3& nrm,
                          Vec3* vel) {
    planner.desired(t, qd, dqd, ddqd);
    plan_dyn.updateKinematics(qd);
    const Eigen::Matrix3d R = plan_dyn.linkRotation(link);
    p = plan_dyn.linkPosition(link) + R * p_L;
    nrm = R * n_L;
    if (vel) {
      PointJacobian J;
      plan_dyn.pointJacobianWorld(link, p, J);
      *vel = J * dqd;
    }
  };
  auto planEpisode = [&](double t_now) -> bool {
    const Kind kind = kinds[static_cast<size_t>(rng() % kinds.size())];
    // The link is drawn once: retries move the time and the point, so that links that are hard
    // to reach (short wrist links) are not drawn less often.
    const int link = 1 + static_cast<int>(rng() % static_cast<unsigned>(n));
    for (int attempt = 0; attempt < 60; ++attempt) {
      Episode e{};
      e.kind = kind;
      const double lead = kind == Kind::kGuided ? 1.5 : 0.7;
      e.t_contact = t_now + lead + 0.1 * attempt;
      planner.extendTo(e.t_contact + 12.0);
      e.link = link;
      std::vector<const sim::Capsule*> on_link;
      for (const auto& c : capsules)
        if (c.link == e.link) on_link.push_back(&c);
      if (on_link.empty()) continue;
      const sim::Capsule& cap = *on_link[rng() % on_link.size()];
      const size_t cap_index = static_cast<size_t>(&cap - capsules.data());
      Vec3 axis = cap.b_L - cap.a_L;
      if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
      axis.normalize();
      const Vec3 e1 = sim::perpendicular(axis), e2 = axis.cross(e1);
      // A point on the side of the capsule, or (one time in four) on its distal end cap, where
      // short links such as a wrist or a flange are mostly reachable.
      const bool on_cap = U(rng) < 0.25;
      const Vec3 base =
          on_cap ? cap.b_L : Vec3(cap.a_L + (0.15 + 0.7 * U(rng)) * (cap.b_L - cap.a_L));
      // Candidate normals; a static post needs the point moving into it.
      double best = -1e9;
      for (int k = 0; k < 12; ++k) {
        const double ang = 2.0 * M_PI * (k + U(rng)) / 12.0;
        const Vec3 radial = std::cos(ang) * e1 + std::sin(ang) * e2;
        const double tilt = on_cap ? 0.5 * M_PI * U(rng) : 0.0;  // from the axis, on the cap
        const Vec3 n_L = on_cap ? Vec3(std::cos(tilt) * axis + std::sin(tilt) * radial) : radial;
        const Vec3 p_L = base + cap.radius * n_L;
        Vec3 p, nrm, v;
        plannedPoint(e.t_contact, e.link, p_L, n_L, p, nrm, &v);
        const double score = isPost(kind) ? nrm.dot(v) : U(rng) + (p.z() > 0.1 ? 1.0 : 0.0);
        if (score > best) {
          best = score;
          e.p_L = p_L;
          e.n_L = n_L;
        }
      }
      if (isPost(kind) && (best < 0.01 || best > 0.12)) continue;  // run into it, gently
      Vec3 p, nrm, v;
      plannedPoint(e.t_contact, e.link, e.p_L, e.n_L, p, nrm, &v);
      if (p.z() < 0.05) continue;
      // The obstacle must reach the point without touching any other part of the robot first
      // (capsules of one link overlap): its path, or the post, clear of every other capsule.
      auto clear = [&](const Vec3& a, const Vec3& b, double radius) {
        for (size_t c = 0; c < capsules.size(); ++c) {
          if (c == cap_index) continue;
          const sim::Capsule& o = capsules[c];
          Vec3 oa = o.a_L, ob = o.b_L;
          if (o.link > 0) {
            const Eigen::Matrix3d R = plan_dyn.linkRotation(o.link);
            const Vec3 x = plan_dyn.linkPosition(o.link);
            oa = x + R * o.a_L;
            ob = x + R * o.b_L;
          }
          if (sim::segmentDistance(a, b, oa, ob) < radius + o.radius + 0.01) return false;
        }
        return true;
      };
      // The straight approach of a moving object of radius r from `gap` away.
      auto pathClear = [&](double r, double gap) {
        return clear(p + nrm * (r + 0.005), p + nrm * (r + gap), r);
      };
      switch (kind) {
        case Kind::kPost:
        case Kind::kClamp: {
          const Vec3 link_axis = (plan_dyn.linkRotation(e.link) * axis).normalized();
          Vec3 post_axis = nrm.cross(link_axis);
          if (post_axis.norm() < 1e-6) post_axis = sim::perpendicular(nrm);
          e.post_center = p + nrm * kPostRadius;
          {
            // Carrier frame: x toward the robot (the mount's spring axis), z along the post.
            Eigen::Matrix3d R;
            R.col(0) = -nrm.normalized();
            R.col(2) = (post_axis - post_axis.dot(R.col(0)) * R.col(0)).normalized();
            R.col(1) = R.col(2).cross(R.col(0));
            const Eigen::Quaterniond qq(R);
            e.post_quat = {qq.w(), qq.x(), qq.y(), qq.z()};
          }
          const Vec3 half = kPostHalfLength * post_axis.normalized();
          if (!clear(e.post_center - half, e.post_center + half, kPostRadius)) continue;
          e.t_appear = e.t_contact - 0.3;
          e.t_press_end = e.t_contact;
          // The clamp stays 1-3 s whatever the force: the plan keeps driving the link into it.
          e.t_hold_end = kind == Kind::kClamp ? e.t_contact + 1.0 + 2.0 * U(rng)
                                              : e.t_contact + 0.2 + 2.3 * U(rng);
          e.t_end = e.t_hold_end;
          break;
        }
        case Kind::kHardObject:
        case Kind::kSoftPusher: {
          e.approach_gap = 0.15 + 0.1 * U(rng);
          e.approach_speed = (0.2 + 0.4 * U(rng)) * o.approach_speed_scale;
          e.t_appear = e.t_contact - e.approach_gap / e.approach_speed;
          if (!pathClear(kind == Kind::kHardObject ? kObjectRadius : kPusherRadius, e.approach_gap))
            continue;
          e.t_press_end = e.t_contact;  // set below, from the depth and the speed
          e.t_hold_end = U(rng) < 0.6 ? 0.1 + 0.6 * U(rng) : 1.0 + 1.5 * U(rng);  // hold, for now
          e.depth = kind == Kind::kHardObject ? 0.003 + 0.02 * U(rng) : 0.02 + 0.1 * U(rng);
          break;
        }
        case Kind::kSoftHold: {
          e.approach_gap = 0.1;
          e.t_appear = e.t_contact - 0.4;
          if (!pathClear(kPusherRadius, e.approach_gap)) continue;
          e.t_press_end = e.t_contact + 0.3;
          e.t_hold_end = e.t_press_end + 2.0 + 6.0 * U(rng);
          e.t_end = e.t_hold_end + 0.4;
          e.depth = 0.04 + 0.06 * U(rng);
          break;
        }
        case Kind::kForcePush: {
          // A linear ramp of duration T rises 10-90 % in 0.8 T.
          e.rise_s = U(rng) < 0.5 ? 0.005 + 0.02 * U(rng) : 0.06 + 0.14 * U(rng);
          e.t_appear = e.t_contact;
          e.t_press_end = e.t_contact + e.rise_s / 0.8;
          e.t_hold_end = e.t_press_end + 0.1 + 1.4 * U(rng);
          e.t_end = e.t_hold_end + 0.05 + 0.25 * U(rng);
          const Vec3 tangent = sim::perpendicular(e.n_L);
          const double turn = 2.0 * M_PI * U(rng);
          const Vec3 t_dir = std::cos(turn) * tangent + std::sin(turn) * e.n_L.cross(tangent);
          e.push_force_L =
              (10.0 + 90.0 * U(rng)) * o.force_scale * (-e.n_L + 0.3 * U(rng) * t_dir).normalized();
          e.force_cap = 1e9;  // the force is what it is
          break;
        }
        case Kind::kGuided: {
          e.approach_gap = 0.08;
          e.t_appear = e.t_contact - 1.0;
          if (!pathClear(kPusherRadius, e.approach_gap)) continue;
          e.t_press_end = e.t_contact + 0.8 + 0.6 * U(rng);  // slow force build-up
          e.t_hold_end = e.t_press_end + 1.0 + 2.0 * U(rng);
          e.t_end = e.t_hold_end + 0.8;  // slow release
          e.depth = 0.04 + 0.06 * U(rng);
          break;
        }
      }
      if (e.t_end > o.duration_s - 0.2) return false;
      if (kind != Kind::kForcePush)
        e.force_cap = (40.0 + (kForceCap - 40.0) * U(rng)) * o.force_scale;
      if (kind == Kind::kClamp) e.force_cap = 1e9;  // it does not give way
      // The driver of a moving object is a spring: the force stays near k · depth.
      if (!isPost(kind) && kind != Kind::kForcePush) {
        const int jnt = kind == Kind::kHardObject ? object_joint : pusher_joint;
        const double k = kind == Kind::kHardObject ? 3000 + 5000 * U(rng)
                         : kind == Kind::kGuided   ? 300 + 500 * U(rng)
                                                   : 400 + 1100 * U(rng);
        const double mass = kind == Kind::kHardObject ? 2.0 : 1.0;
        m->jnt_stiffness[jnt] = k;
        m->dof_damping[m->jnt_dofadr[jnt]] = 2.0 * std::sqrt(k * mass);
        // Peak force k · depth between 10 and 150 N.
        e.depth = std::clamp(e.depth, 10.0 * o.force_scale / k, 150.0 * o.force_scale / k);
      }
      if (e.approach_speed > 0.0) {
        // A moving object reaches the link at its approach speed (an impact) and its mount
        // decelerates uniformly over the commanded depth past the surface, then holds.
        e.t_press_end = e.t_contact + 2.0 * e.depth / e.approach_speed;
        e.t_hold_end += e.t_press_end;
        e.t_end = e.t_hold_end + 0.3;
        if (e.t_end > o.duration_s - 0.2) return false;
      }
      episodes.push_back(e);
      return true;
    }
    return false;
  };

  // The nearest point of link k's surface (its capsules, at the nominal kinematics' q) to p:
  // where several contact points of one link are averaged, back onto the surface.
  auto surfacePoint = [&](int k, const Vec3& p) {
    Vec3 best = p;
    double best_d = 1e300;
    const Eigen::Matrix3d R = nom.linkRotation(k);
    const Vec3 x = nom.linkPosition(k);
    for (const auto& c : capsules) {
      if (c.link != k) continue;
      const Vec3 on = sim::closestOnSegment(x + R * c.a_L, x + R * c.b_L, p);
      const Vec3 dir = p - on;
      const Vec3 surf = dir.norm() > 1e-12 ? Vec3(on + c.radius * dir.normalized()) : p;
      const double dist = std::abs(dir.norm() - c.radius);
      if (dist < best_d) {
        best_d = dist;
        best = surf;
      }
    }
    return best;
  };

  // Recording.
  Recording rec;
  rec.meta.robot = robot_name;
  rec.meta.joints = n;
  rec.meta.rate_hz = o.output_rate_hz;
  rec.meta.source = "simulation";
  rec.meta.scenario = o.scenario;
  rec.meta.seed = static_cast<long long>(o.seed);
  rec.meta.labelled = true;
  rec.meta.notes = "proprio simulate: MuJoCo " + std::string(mj_versionString()) + ", physics " +
                   std::to_string(static_cast<int>(o.physics_rate_hz)) + " Hz, joint impedance " +
                   std::to_string(static_cast<int>(o.stiffness)) + " N*m/rad, model error (mass " +
                   std::to_string(o.mass_error) + ", CoM " + std::to_string(o.com_error_m) +
                   " m, payload " + std::to_string(o.payload_kg) + " kg, robot seed " +
                   std::to_string(o.robot_seed) + ")";
  rec.has_q_cmd = true;
  const long steps = static_cast<long>(std::floor(o.duration_s * o.physics_rate_hz));
  const size_t expected = static_cast<size_t>(steps / decimation + 1);
  rec.samples.reserve(expected);
  rec.truth.reserve(expected);
  rec.traj.reserve(expected);
  rec.q_cmd.reserve(expected);

  JointVector q(n), dq(n), tau(n), tau_ext(n);
  const ReactionCommand* command = nullptr;  // closed loop: the reaction to the last sample
  LowPass robot_estimate(o.robot_estimate_cutoff_hz);
  PointJacobian J;
  const double dt = m->opt.timestep;
  size_t current = 0;  // index of the episode in progress or next
  int event_id = 0;
  double last_contact_t = -1e9;
  int last_contact_episode = -1;
  // A strike that comes and goes between two output instants (a bounce of a few milliseconds at
  // 100 Hz): the strongest step of such an output period, and the impulse of its contact.
  TruthSample period_best;
  double period_best_force = -1.0, period_impulse = 0.0;
  bool instant_contact_before = false;  // at the previous output instant
  std::vector<char> strike;             // per output sample: its period holds a strike's impulse
  strike.reserve(expected);
  std::vector<double> period_peak;  // per output sample: the largest contact force of its period
  period_peak.reserve(expected);
  const long progress_every = std::max(1L, steps / 100);

  for (long step = 0; step < steps; ++step) {
    const double t = static_cast<double>(step) * dt;
    if (o.progress && step % progress_every == 0) o.progress(static_cast<double>(step) / steps);
    planner.extendTo(t + 15.0);
    if (!kinds.empty() && t >= next_episode && (current >= episodes.size())) {
      if (!planEpisode(t))
        next_episode = t + 0.5;
      else
        next_episode = 1e300;
    }
    // Obstacles.
    park(post_mocap, -10.0);
    park(object_mocap, -11.0);
    park(pusher_mocap, -12.0);
    Episode* ep = current < episodes.size() ? &episodes[current] : nullptr;
    if (ep && t >= ep->t_end) {
      ++current;
      next_episode = t + o.contact_gap_s * (0.5 + U(rng));
      ep = nullptr;
    }
    // Closed loop: a reaction moves the arm off its plan, and an obstacle planned against the
    // plan could appear inside the arm (a teleported obstacle, no physics); such an episode is
    // dropped. The open loop never checks, so its output is as before.
    if (o.react && ep && ep->active(t) && ep->kind != Kind::kForcePush && !ep->spawn_checked) {
      ep->spawn_checked = true;
      Vec3 a, b;
      double r;
      if (isPost(ep->kind)) {
        const Vec3 axis = Eigen::Quaterniond(ep->post_quat[0], ep->post_quat[1], ep->post_quat[2],
                                             ep->post_quat[3])
                              .toRotationMatrix()
                              .col(2);
        a = ep->post_center - kPostHalfLength * axis;
        b = ep->post_center + kPostHalfLength * axis;
        r = kPostRadius;
      } else {  // a moving object where it appears, as a sphere around all of it
        Vec3 p, nrm;
        plannedPoint(t, ep->link, ep->p_L, ep->n_L, p, nrm, nullptr);
        r = ep->kind == Kind::kHardObject ? kObjectRadius + kObjectHalfLength : kPusherRadius;
        a = b = p + nrm * (r + ep->approach_gap);
      }
      if (!clearOfArm(d, capsules, link_body, nominal.baseBody(), a, b, r)) ep->t_end = t;
    }
    if (ep && ep->active(t) && ep->kind != Kind::kForcePush) {
      if (isPost(ep->kind)) {
        place(post_mocap, ep->post_center, ep->post_quat);
      } else {
        // An object strikes the link where the plan has it. In closed loop, from the strike
        // on, it presses toward that point fixed in the world (it does not chase a plan the
        // reacting arm no longer follows); open loop, it follows the planned point throughout.
        Vec3 p, nrm;
        plannedPoint(o.react ? std::min(t, ep->t_contact) : t, ep->link, ep->p_L, ep->n_L, p, nrm,
                     nullptr);
        double gap;  // distance of the object's surface outside the link's planned surface
        const bool backing = ep->backed_off_at > 0;
        const double t_back = backing ? ep->backed_off_at : ep->t_hold_end;
        if (t >= t_back) {
          const double from = backing ? ep->gap_at_back_off : -ep->depth;
          gap = from + (ep->approach_gap - from) * smoothStep((t - t_back) / (ep->t_end - t_back));
        } else if (t < ep->t_contact) {
          gap = ep->approach_speed > 0.0
                    ? ep->approach_speed * (ep->t_contact - t)
                    : ep->approach_gap *
                          (1.0 - smoothStep((t - ep->t_appear) / (ep->t_contact - ep->t_appear)));
        } else if (ep->approach_speed > 0.0) {
          const double x =
              std::clamp((t - ep->t_contact) / (ep->t_press_end - ep->t_contact), 0.0, 1.0);
          gap = -ep->depth * (1.0 - (1.0 - x) * (1.0 - x));
        } else {
          gap = -ep->depth * smoothStep((t - ep->t_contact) / (ep->t_press_end - ep->t_contact));
        }
        if (!backing) ep->gap_at_back_off = gap;
        if (ep->kind == Kind::kHardObject) {
          place(object_mocap, p + nrm * (kObjectRadius + gap), sim::quatFromX(-nrm));
        } else {
          place(pusher_mocap, p + nrm * (kPusherRadius + gap), sim::quatFromX(-nrm));
        }
      }
    }

    // Controller: joint impedance around the plan, gravity and feed-forward from the nominal model.
    for (int j = 0; j < n; ++j) {
      q[j] = d->qpos[qadr[static_cast<size_t>(j)]];
      dq[j] = d->qvel[vadr[static_cast<size_t>(j)]];
    }
    planner.desired(t, qd, dqd, ddqd);
    nom.update(q, dq);
    tau = o.stiffness * (qd - q) + damping.cwiseProduct(dqd - dq) + nom.bias() +
          nom.massMatrix() * ddqd;
    if (command) applyReaction(*command, o.stiffness, damping, q, dq, nom.bias(), tau);
    for (int j = 0; j < n; ++j) {
      tau[j] = std::clamp(tau[j], -nominal.torqueLimit()[j], nominal.torqueLimit()[j]);
      d->qfrc_applied[vadr[static_cast<size_t>(j)]] = tau[j];
    }
    // A force push: its force at the link's point, as MuJoCo's body force (at the body's centre
    // of mass: the force and its moment about it).
    Vec3 push_F = Vec3::Zero(), push_p = Vec3::Zero();
    int push_link = 0;
    for (int k = 1; k <= n; ++k) {
      double* xf = d->xfrc_applied + 6 * link_body[static_cast<size_t>(k)];
      std::fill(xf, xf + 6, 0.0);
    }
    if (ep && ep->kind == Kind::kForcePush && t >= ep->t_contact && t < ep->t_end) {
      const double a = t < ep->t_press_end ? (t - ep->t_contact) / (ep->t_press_end - ep->t_contact)
                       : t < ep->t_hold_end ? 1.0
                                            : (ep->t_end - t) / (ep->t_end - ep->t_hold_end);
      const int b = link_body[static_cast<size_t>(ep->link)];
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->xmat + 9 * b);
      push_link = ep->link;
      push_p = Vec3(d->xpos + 3 * b) + R * ep->p_L;
      push_F = std::clamp(a, 0.0, 1.0) * (R * ep->push_force_L);
      const Vec3 moment = (push_p - Vec3(d->xipos + 3 * b)).cross(push_F);
      double* xf = d->xfrc_applied + 6 * b;
      for (int i = 0; i < 3; ++i) {
        xf[i] = push_F[i];
        xf[3 + i] = moment[i];
      }
    }
    mj_step(m, d);

    // Ground truth of this step's state: contacts between robot links and obstacles.
    // Per link: the resultant force and the force-weighted mean of its contact points.
    std::array<Vec3, kMaxDof + 1> F_link, p_sum;
    std::array<double, kMaxDof + 1> w_sum{};
    std::array<bool, kMaxDof + 1> touched{};
    for (auto& f : F_link) f.setZero();
    for (auto& v : p_sum) v.setZero();
    tau_ext.setZero();
    for (int c = 0; c < d->ncon; ++c) {
      const mjContact& con = d->contact[c];
      int robot_geom = -1;
      double sign = 0.0;
      if (isObstacle(con.geom1) && body_link[static_cast<size_t>(m->geom_bodyid[con.geom2])] > 0) {
        robot_geom = con.geom2;
        sign = 1.0;  // the force of geom1 on geom2 acts along the contact frame
      } else if (isObstacle(con.geom2) &&
                 body_link[static_cast<size_t>(m->geom_bodyid[con.geom1])] > 0) {
        robot_geom = con.geom1;
        sign = -1.0;
      } else {
        continue;
      }
      if (con.dist > kTouchDistance) continue;
      Vec3 F = Vec3::Zero();
      if (con.efc_address >= 0) {
        mjtNum f6[6];
        mj_contactForce(m, d, c, f6);
        const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);
        F = sign * (frame.transpose() * Vec3(f6[0], f6[1], f6[2]));
      }
      const double fn = F.norm();
      const int k = body_link[static_cast<size_t>(m->geom_bodyid[robot_geom])];
      // The contact point on the robot's surface: MuJoCo's point is mid-penetration.
      Vec3 p(con.pos);
      const int g = robot_geom;
      const Vec3 gpos(d->geom_xpos + 3 * g);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> gmat(d->geom_xmat +
                                                                                9 * g);
      const double half = m->geom_type[g] == mjGEOM_CAPSULE ? m->geom_size[3 * g + 1] : 0.0;
      if (m->geom_type[g] == mjGEOM_CAPSULE || m->geom_type[g] == mjGEOM_SPHERE) {
        const Vec3 axis = gmat.col(2);
        const Vec3 on = sim::closestOnSegment(gpos - half * axis, gpos + half * axis, p);
        const Vec3 dir = p - on;
        if (dir.norm() > 1e-9) p = on + m->geom_size[3 * g] * dir.normalized();
      }
      const size_t kk = static_cast<size_t>(k);
      F_link[kk] += F;
      touched[kk] = true;
      p_sum[kk] += (fn + 1e-9) * p;  // a touch without force still has a point
      w_sum[kk] += fn + 1e-9;
      // The true external torque Σ J(p)ᵀ F (nominal kinematics are at this step's q).
      nom.pointJacobianWorld(k, p, J);
      tau_ext.noalias() += J.transpose() * F;
    }
    if (push_link > 0 && push_F.norm() > 0.0) {
      // The push's force and point (at the step's q, where it was applied).
      const size_t kk = static_cast<size_t>(push_link);
      F_link[kk] += push_F;
      touched[kk] = true;
      p_sum[kk] += (push_F.norm() + 1e-9) * push_p;
      w_sum[kk] += push_F.norm() + 1e-9;
      nom.pointJacobianWorld(push_link, push_p, J);
      tau_ext.noalias() += J.transpose() * push_F;
    }
    int link = 0;
    for (int k = 1; k <= n; ++k)
      if (touched[static_cast<size_t>(k)] &&
          (link == 0 ||
           F_link[static_cast<size_t>(k)].norm() > F_link[static_cast<size_t>(link)].norm()))
        link = k;
    const bool contact = link > 0;
    Vec3 F_total = Vec3::Zero();
    for (const Vec3& f : F_link) F_total += f;
    TruthSample ts;
    if (contact) {
      ts.contact = true;
      for (bool b : touched) ts.n_contacts += b ? 1 : 0;
      // With several links touched, the contract's point and force are the strongest link's.
      ts.link = link;
      ts.point =
          surfacePoint(link, p_sum[static_cast<size_t>(link)] / w_sum[static_cast<size_t>(link)]);
      ts.force = F_link[static_cast<size_t>(link)];
      ts.has_point = ts.has_force = ts.has_s = true;
      ts.s = skeleton.sOfPoint(nom, link, ts.point);
      const int episode_index = static_cast<int>(std::min(current, episodes.size() - 1));
      const Episode& labelled = episodes[static_cast<size_t>(episode_index)];
      const Labels lab = labelsOf(labelled.kind);
      ts.hardness = labelled.kind == Kind::kForcePush
                        ? (labelled.rise_s < kHardRiseS ? "hard" : "soft")
                        : lab.hardness;
      ts.motion = lab.motion;
      ts.intent = lab.intent;
      if (episode_index != last_contact_episode || t - last_contact_t > 0.02) ++event_id;
      ts.event = event_id;
      last_contact_t = t;
      last_contact_episode = episode_index;
      if (ep && F_total.norm() > ep->force_cap && ep->backed_off_at < 0) {
        // Too hard: the post gives way, a moving object withdraws at once.
        if (isPost(ep->kind)) {
          ep->t_end = t;
        } else {
          ep->backed_off_at = t;
          ep->t_end = t + 0.3;
        }
      }
    }
    robot_estimate.step(tau_ext, dt);
    if (contact) {
      period_impulse += F_total.norm() * dt;
      if (F_total.norm() > period_best_force) {
        period_best_force = F_total.norm();
        period_best = ts;
      }
    }

    if (step % decimation != 0) continue;
    // No contact at this instant nor at the previous one, but a strike in between: the sample
    // carries the strike's strongest step (kept below if its impulse is enough to be felt).
    const bool felt = period_impulse >= kStrikeImpulse;
    const bool between = felt && !ts.contact && !instant_contact_before;
    instant_contact_before = ts.contact;
    if (between) ts = period_best;
    // A strike felt in this period (with contact at the instant or not): a stretch of one sample
    // is kept for it.
    strike.push_back(felt ? 1 : 0);
    period_peak.push_back(std::max(0.0, period_best_force));
    period_best_force = -1.0;
    period_impulse = 0.0;
    Sample s = Sample::zeros(n);
    s.t = t;
    for (int j = 0; j < n; ++j) {
      s.q[j] = std::round(q[j] / encoder_step) * encoder_step;
      s.dq[j] = dq[j] + o.velocity_noise * N(rng);
      s.tau[j] = tau[j] + offset[j] +
                 o.ripple_amplitude * std::sin(o.ripple_periods * q[j] + ripple_phase[j]) +
                 o.torque_noise * N(rng);
      s.tau_ext_robot[j] = robot_estimate.value()[j] + o.robot_estimate_noise * N(rng);
    }
    s.has_dq = o.with_velocity;
    s.has_tau_ext_robot = true;
    if (o.on_sample) o.on_sample(s, ts);
    if (o.react) command = o.react(s, qd);  // held until the next output sample
    rec.samples.push_back(s);
    rec.truth.push_back(ts);
    rec.traj.push_back(planner.trajectoryAt(t));
    rec.q_cmd.push_back(qd);
  }
  if (o.progress) o.progress(1.0);

  // Events as the output samples see them: contiguous stretches of one physics event, numbered
  // 1, 2, ... in order. Dropped from the labels: a stretch that shows in a single sample (shorter
  // than one output period, it has no duration to speak of) unless its period holds a strike
  // (above), and one whose force, over every physics step of its periods, never exceeds 1 N (a
  // graze within the touch distance, no collision).
  std::vector<int> stretch(rec.truth.size(), 0);  // output-level stretches of one physics event
  std::vector<double> peak(1, 0.0);
  std::vector<int> length(1, 0);
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    const int raw = rec.truth[i].event;
    if (raw == 0) continue;
    if (i == 0 || rec.truth[i - 1].event != raw) {
      peak.push_back(0.0);
      length.push_back(0);
    }
    stretch[i] = static_cast<int>(peak.size()) - 1;
    peak.back() = std::max(peak.back(), period_peak[i]);  // the steps between instants too
    ++length.back();
  }
  std::vector<int> id(peak.size(), 0);
  int next_id = 0;
  std::vector<char> stretch_strike(peak.size(), 0);
  for (size_t i = 0; i < rec.truth.size(); ++i)
    if (strike[i]) stretch_strike[static_cast<size_t>(stretch[i])] = 1;
  for (size_t k = 1; k < peak.size(); ++k)
    if ((length[k] > 1 || stretch_strike[k]) && peak[k] >= 1.0) id[k] = ++next_id;
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    if (stretch[i] == 0) continue;
    if (id[static_cast<size_t>(stretch[i])] == 0)
      rec.truth[i] = TruthSample{};
    else
      rec.truth[i].event = id[static_cast<size_t>(stretch[i])];
  }
  return rec;
}

}  // namespace proprio
