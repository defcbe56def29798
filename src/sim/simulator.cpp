#include "proprio/simulator.h"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <random>
#include <sstream>

#include "model/mujoco_xml.h"
#include "model/urdf.h"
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
// The most physics substeps a step may be divided into for the impedance law's stability.
constexpr int kMaxSubsteps = 64;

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
    // MuJoCo converts the URDF; save what it compiled as MJCF. mj_saveLastXML writes the last
    // model the parser loaded in this process, so the URDF is loaded again right before it,
    // under the lock every load holds (a scene loaded since, or another thread's, would be
    // saved instead).
    // The URDF as RobotModel compiled it: its geometry prepared (model/urdf.h).
    const detail::PreparedUrdf prepared = detail::prepareUrdf(path);
    std::array<char, 1000> err{};
    const fs::path tmp =
        fs::temp_directory_path() / ("proprio_urdf_" + std::to_string(::getpid()) + ".xml");
    {
      std::lock_guard<std::mutex> lock(detail::mujocoXmlMutex());
      mjModel* urdf =
          detail::loadModelFileLocked(path, prepared.xml, err.data(), static_cast<int>(err.size()));
      if (!urdf) throw Error("simulator: " + path.string() + " does not load: " + err.data());
      const int saved = mj_saveLastXML(tmp.c_str(), urdf, err.data(), static_cast<int>(err.size()));
      mj_deleteModel(urdf);
      if (!saved) throw Error("simulator: cannot write " + tmp.string() + ": " + err.data());
    }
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
  mjModel* m = detail::loadXml(name.c_str(), vfs.get(), err.data(), static_cast<int>(err.size()));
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

// The spectral radius of the joint impedance law as the physics step integrates it (v⁺ = v +
// dt M⁻¹(−K q − D v), q⁺ = q + dt v⁺), linearized at a pose of mass matrix M: above 1 the
// simulated arm diverges (a light wrist under a stiff law at too coarse a step).
double impedanceSpectralRadius(const JointMatrix& M, double stiffness, const JointVector& damping,
                               double dt) {
  const long n = M.rows();
  const Eigen::MatrixXd Minv = Eigen::MatrixXd(M).inverse();
  const Eigen::MatrixXd Avq = -dt * stiffness * Minv;
  const Eigen::MatrixXd Avv =
      Eigen::MatrixXd::Identity(n, n) - dt * Minv * Eigen::VectorXd(damping).asDiagonal();
  Eigen::MatrixXd A(2 * n, 2 * n);
  A << Eigen::MatrixXd::Identity(n, n) + dt * Avq, dt * Avv, Avq, Avv;
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

// Whether that spectral radius is at most 1. First a quick sufficient test, 4 M − dt² K − 2 dt D
// positive definite (exact for one joint, where it is Jury's criterion; on 20 000 random arms
// of 2–7 joints it never held where the spectral radius exceeded 1): a Cholesky factorization
// of n × n, which the simulator runs every output period; the eigenvalues of 2n × 2n only where
// it fails. `radius`: the spectral radius where they were computed, else 0. A non-finite
// radius (a singular M) is unstable.
bool lawIsStable(const JointMatrix& M, double stiffness, const JointVector& damping, double dt,
                 double& radius) {
  Eigen::MatrixXd margin = 4.0 * Eigen::MatrixXd(M);
  margin.diagonal() -= dt * dt * stiffness * Eigen::VectorXd::Ones(M.rows()) + 2.0 * dt * damping;
  radius = 0.0;
  if (Eigen::LLT<Eigen::MatrixXd>(margin).info() == Eigen::Success) return true;
  radius = impedanceSpectralRadius(M, stiffness, damping, dt);
  return radius <= 1.0;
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

// The options' checks; the number of physics steps per output sample.
int decimationOf(const SimulationOptions& o) {
  checkOptions(o);
  return static_cast<int>(std::lround(o.physics_rate_hz / o.output_rate_hz));
}

// The episode kinds a scenario draws from (none: free motion).
std::vector<Kind> kindsOf(const std::string& scenario) {
  if (scenario == "hard_static") return {Kind::kPost};
  if (scenario == "clamp") return {Kind::kClamp};
  if (scenario == "hard_dynamic") return {Kind::kHardObject};
  if (scenario == "soft_dynamic") return {Kind::kSoftPusher};
  if (scenario == "static_load") return {Kind::kSoftHold};
  if (scenario == "mixed") return {Kind::kHardObject, Kind::kSoftPusher};
  if (scenario == "guided") return {Kind::kGuided};
  if (scenario == "force_push") return {Kind::kForcePush};
  return {};
}

// The contacts of one physics step between robot links and obstacles (and a force push), per
// link: the resultant force and the force-weighted mean of the contact points.
struct StepContacts {
  std::array<Vec3, kMaxDof + 1> F_link, p_sum;
  std::array<double, kMaxDof + 1> w_sum{};
  std::array<bool, kMaxDof + 1> touched{};
  StepContacts() {
    for (auto& f : F_link) f.setZero();
    for (auto& v : p_sum) v.setZero();
  }
  void add(int k, const Vec3& F, const Vec3& p) {
    const size_t kk = static_cast<size_t>(k);
    F_link[kk] += F;
    touched[kk] = true;
    p_sum[kk] += (F.norm() + 1e-9) * p;  // a touch without force still has a point
    w_sum[kk] += F.norm() + 1e-9;
  }
  // The link with the largest resultant among those touched, 0 if none.
  int strongest(int n) const {
    int link = 0;
    for (int k = 1; k <= n; ++k)
      if (touched[static_cast<size_t>(k)] &&
          (link == 0 ||
           F_link[static_cast<size_t>(k)].norm() > F_link[static_cast<size_t>(link)].norm()))
        link = k;
    return link;
  }
};

// One simulation, in stages: the scene and the robot's imperfections once; per physics step the
// episodes, the obstacles, the controller, the physics and the ground truth; per output sample
// the sensors; at the end the events as the samples see them.
class Simulation {
 public:
  Simulation(const RobotModel& nominal, const std::string& robot_name, const SimulationOptions& o)
      : nominal_(nominal),
        robot_name_(robot_name),
        o_(o),
        n_(nominal.dof()),
        decimation_(decimationOf(o)),
        model_(loadScene(nominal), mj_deleteModel),
        m_(model_.get()),
        data_(nullptr, mj_deleteData),
        nom_(nominal),
        plan_dyn_(nominal),
        skeleton_(nominal),
        capsules_(sim::robotCapsules(nominal)),
        planner_(nominal, o.seed, o.speed_scale, o.first_traj_id),
        rng_(o.seed * 104729 + 3),
        qd_(n_),
        dqd_(n_),
        ddqd_(n_),
        q_(n_),
        dq_(n_),
        tau_(n_),
        tau_ext_(n_),
        robot_estimate_(o.robot_estimate_cutoff_hz) {
    m_->opt.timestep = 1.0 / o.physics_rate_hz;
    applyModelError(m_, nominal, o);
    // Contact stiffness of the obstacles: MuJoCo's time constant (stiffness ∝ 1 / timeconst²).
    for (const char* g : {"proprio_post_g", "proprio_object_g", "proprio_pusher_g"}) {
      const int id = mj_name2id(m_, mjOBJ_GEOM, g);
      if (id >= 0) m_->geom_solref[mjNREF * id] *= o.contact_timeconst_scale;
    }
    data_.reset(mj_makeData(m_));
    d_ = data_.get();
    full_mass_.resize(static_cast<size_t>(m_->nv * m_->nv));
    arm_mass_.resize(n_, n_);
    findRobot();
    findObstacles();
    setUpRobot();
  }

  Recording run() {
    startRecording();
    for (long step = 0; step < steps_; ++step) {
      const double t = static_cast<double>(step) * dt_;
      if (o_.progress && step % progress_every_ == 0)
        o_.progress(static_cast<double>(step) / steps_);
      const bool output_step = step % decimation_ == 0;
      if (output_step) chooseSubsteps(t);
      TruthSample ts;
      const double h = dt_ / substeps_;
      for (int k = 0; k < substeps_; ++k) ts = physicsStep(k == 0 ? t : t + k * h, h);
      if (substeps_ > 1) ++substepped_steps_;
      if (output_step) emitSample(t, ts);
    }
    if (o_.progress) o_.progress(1.0);
    numberEvents();
    noteSubsteps();
    return std::move(rec_);
  }

 private:
  // Robot joints, bodies and geoms in the scene (same names as in the nominal model).
  void findRobot() {
    qadr_.resize(static_cast<size_t>(n_));
    vadr_.resize(static_cast<size_t>(n_));
    body_link_.assign(static_cast<size_t>(m_->nbody), 0);
    link_body_.assign(static_cast<size_t>(n_ + 1), 0);
    for (int k = 1; k <= n_; ++k) {
      const std::string& jn = nominal_.jointNames()[static_cast<size_t>(k - 1)];
      const int j = mj_name2id(m_, mjOBJ_JOINT, jn.c_str());
      if (j < 0) throw Error("simulate: joint '" + jn + "' missing from the scene");
      qadr_[static_cast<size_t>(k - 1)] = m_->jnt_qposadr[j];
      vadr_[static_cast<size_t>(k - 1)] = m_->jnt_dofadr[j];
      body_link_[static_cast<size_t>(m_->jnt_bodyid[j])] = k;
      link_body_[static_cast<size_t>(k)] = m_->jnt_bodyid[j];
    }
    // Robot geoms touch obstacles but not each other (the planner keeps links apart).
    for (int g = 0; g < m_->ngeom; ++g) {
      const std::string gname = mj_id2name(m_, mjOBJ_GEOM, g) ? mj_id2name(m_, mjOBJ_GEOM, g) : "";
      if (gname.rfind("proprio_", 0) == 0) continue;
      m_->geom_contype[g] = 1;
      m_->geom_conaffinity[g] = 0;
    }
  }

  void findObstacles() {
    post_mocap_ = m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, "proprio_post_base")];
    object_mocap_ = m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, "proprio_object_base")];
    object_joint_ = mj_name2id(m_, mjOBJ_JOINT, "proprio_object_slide");
    pusher_mocap_ = m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, "proprio_pusher_base")];
    pusher_joint_ = mj_name2id(m_, mjOBJ_JOINT, "proprio_pusher_slide");
    obstacle_geoms_ = {mj_name2id(m_, mjOBJ_GEOM, "proprio_post_g"),
                       mj_name2id(m_, mjOBJ_GEOM, "proprio_object_g"),
                       mj_name2id(m_, mjOBJ_GEOM, "proprio_pusher_g")};
  }

  // One physics step of h at t: the episodes, the obstacles, the controller, the physics, and
  // the ground truth after it.
  TruthSample physicsStep(double t, double h) {
    Episode* ep = scheduleEpisodes(t);
    dropIfInsideArm(t, ep);
    driveObstacle(t, ep);
    control(t);
    applyPush(t, ep);
    mj_step(m_, d_);
    double force = 0.0;
    TruthSample ts = observeContacts(t, ep, force);
    robot_estimate_.step(tau_ext_, h);
    if (ts.contact) {
      period_impulse_ += force * h;
      if (force > period_best_force_) {
        period_best_force_ = force;
        period_best_ = ts;
      }
    }
    return ts;
  }

  // The physics substeps per step for the output period from t: the fewest (1, 2, 4, ...) at
  // which the impedance law, as the step integrates it, is stable on the arm's inertia at its
  // pose (MuJoCo's, with the model error). Where joint axes line up, the mode that turns them
  // against each other has only the links between them to move and needs a shorter step (the
  // Kinova Gen3 upright); a joint controller runs its loop far faster than 1 kHz. Refuses a law
  // that 64 substeps do not make stable (a diverging arm is not a robot).
  void chooseSubsteps(double t) {
    mj_fullM(m_, full_mass_.data(), d_->qM);
    for (int i = 0; i < n_; ++i)
      for (int j = 0; j < n_; ++j)
        arm_mass_(i, j) = full_mass_[static_cast<size_t>(vadr_[static_cast<size_t>(i)] * m_->nv +
                                                         vadr_[static_cast<size_t>(j)])];
    int k = 1;
    double radius = 0.0;
    while (!lawIsStable(arm_mass_, o_.stiffness, damping_, dt_ / k, radius)) {
      if (k < kMaxSubsteps) {
        k *= 2;
        continue;
      }
      std::ostringstream msg;
      msg << "simulate: " << nominal_.name() << ": the joint impedance (" << o_.stiffness
          << " N*m/rad, damping ratio " << o_.damping_ratio
          << ") diverges on this arm's inertia at t = " << t << " s even with " << kMaxSubsteps
          << " physics steps per " << 1e3 * dt_ << " ms (spectral radius " << radius
          << "); use a lower --stiffness";
      throw Error(msg.str());
    }
    substeps_ = k;
    max_substeps_ = std::max(max_substeps_, k);
    m_->opt.timestep = dt_ / k;
  }

  // Says in the recording's notes where the physics step was divided (nothing when it never was).
  void noteSubsteps() {
    if (substepped_steps_ == 0) return;
    std::ostringstream note;
    note << "; the impedance law needed up to " << max_substeps_ << " substeps on "
         << std::setprecision(3) << 100.0 * substepped_steps_ / steps_ << " % of the physics steps";
    rec_.meta.notes += note.str();
  }

  // The controller's damping, the sensors' imperfections (fixed for the robot), the start at
  // home at rest, and the first episode's time.
  void setUpRobot() {
    // Damping of the impedance law: ζ of each joint's own inertia at home.
    nom_.update(planner_.home(), JointVector::Zero(n_));
    damping_.resize(n_);
    for (int j = 0; j < n_; ++j)
      damping_[j] = 2.0 * o_.damping_ratio * std::sqrt(o_.stiffness * nom_.massMatrix()(j, j));
    std::mt19937_64 robot_rng(o_.robot_seed * 31 + 5);
    std::uniform_real_distribution<double> Ur(-1.0, 1.0);
    offset_.resize(n_);
    ripple_phase_.resize(n_);
    for (int j = 0; j < n_; ++j) {
      offset_[j] = o_.torque_offset * Ur(robot_rng);
      ripple_phase_[j] = M_PI * Ur(robot_rng);
    }
    encoder_step_ = 2.0 * M_PI / std::pow(2.0, o_.encoder_bits);
    for (int j = 0; j < n_; ++j) d_->qpos[qadr_[static_cast<size_t>(j)]] = planner_.home()[j];
    parkAll();
    mj_forward(m_, d_);
    kinds_ = kindsOf(o_.scenario);
    next_episode_ = 1.0 + o_.contact_gap_s * U_(rng_);
  }

  bool isObstacle(int g) const {
    return std::find(obstacle_geoms_.begin(), obstacle_geoms_.end(), g) != obstacle_geoms_.end();
  }
  void park(int mocap, double z) {
    d_->mocap_pos[3 * mocap] = 0.0;
    d_->mocap_pos[3 * mocap + 1] = 0.0;
    d_->mocap_pos[3 * mocap + 2] = z;
  }
  void parkAll() {
    park(post_mocap_, -10.0);
    park(object_mocap_, -11.0);
    park(pusher_mocap_, -12.0);
  }
  void place(int mocap, const Vec3& p, const Eigen::Vector4d& q) {
    for (int i = 0; i < 3; ++i) d_->mocap_pos[3 * mocap + i] = p[i];
    for (int i = 0; i < 4; ++i) d_->mocap_quat[4 * mocap + i] = q[i];
  }

  // Planned world pose of a link-fixed point and normal at time t.
  void plannedPoint(double t, int link, const Vec3& p_L, const Vec3& n_L, Vec3& p, Vec3& nrm,
                    Vec3* vel) {
    planner_.desired(t, qd_, dqd_, ddqd_);
    plan_dyn_.updateKinematics(qd_);
    const Eigen::Matrix3d R = plan_dyn_.linkRotation(link);
    p = plan_dyn_.linkPosition(link) + R * p_L;
    nrm = R * n_L;
    if (vel) {
      PointJacobian J;
      plan_dyn_.pointJacobianWorld(link, p, J);
      *vel = J * dqd_;
    }
  }

  // The episode's point on one of its link's capsules and its outward normal: a point on the
  // side of the capsule, or (one time in four) on its distal end cap, where short links such as
  // a wrist or a flange are mostly reachable; of 12 candidate normals, the best (a static post
  // needs the point moving into it). Returns that score.
  double choosePoint(Episode& e, const sim::Capsule& cap, const Vec3& axis) {
    const Vec3 e1 = sim::perpendicular(axis), e2 = axis.cross(e1);
    const bool on_cap = U_(rng_) < 0.25;
    const Vec3 base =
        on_cap ? cap.b_L : Vec3(cap.a_L + (0.15 + 0.7 * U_(rng_)) * (cap.b_L - cap.a_L));
    double best = -1e9;
    for (int k = 0; k < 12; ++k) {
      const double ang = 2.0 * M_PI * (k + U_(rng_)) / 12.0;
      const Vec3 radial = std::cos(ang) * e1 + std::sin(ang) * e2;
      const double tilt = on_cap ? 0.5 * M_PI * U_(rng_) : 0.0;  // from the axis, on the cap
      const Vec3 n_L = on_cap ? Vec3(std::cos(tilt) * axis + std::sin(tilt) * radial) : radial;
      const Vec3 p_L = base + cap.radius * n_L;
      Vec3 p, nrm, v;
      plannedPoint(e.t_contact, e.link, p_L, n_L, p, nrm, &v);
      const double score = isPost(e.kind) ? nrm.dot(v) : U_(rng_) + (p.z() > 0.1 ? 1.0 : 0.0);
      if (score > best) {
        best = score;
        e.p_L = p_L;
        e.n_L = n_L;
      }
    }
    return best;
  }

  // Whether the segment [a, b] of radius r is clear of every capsule of the planned arm but the
  // episode's own (capsules of one link overlap): the obstacle reaches the point without
  // touching any other part of the robot first.
  bool clearOfOthers(size_t cap_index, const Vec3& a, const Vec3& b, double radius) {
    for (size_t c = 0; c < capsules_.size(); ++c) {
      if (c == cap_index) continue;
      const sim::Capsule& oc = capsules_[c];
      Vec3 oa = oc.a_L, ob = oc.b_L;
      if (oc.link > 0) {
        const Eigen::Matrix3d R = plan_dyn_.linkRotation(oc.link);
        const Vec3 x = plan_dyn_.linkPosition(oc.link);
        oa = x + R * oc.a_L;
        ob = x + R * oc.b_L;
      }
      if (sim::segmentDistance(a, b, oa, ob) < radius + oc.radius + 0.01) return false;
    }
    return true;
  }

  // A post (or clamp) beside the planned point; false when it would touch another capsule.
  bool placePost(Episode& e, const Vec3& axis, const Vec3& p, const Vec3& nrm, size_t cap_index) {
    const Vec3 link_axis = (plan_dyn_.linkRotation(e.link) * axis).normalized();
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
    if (!clearOfOthers(cap_index, e.post_center - half, e.post_center + half, kPostRadius))
      return false;
    e.t_appear = e.t_contact - 0.3;
    e.t_press_end = e.t_contact;
    // The clamp stays 1-3 s whatever the force: the plan keeps driving the link into it.
    e.t_hold_end = e.kind == Kind::kClamp ? e.t_contact + 1.0 + 2.0 * U_(rng_)
                                          : e.t_contact + 0.2 + 2.3 * U_(rng_);
    e.t_end = e.t_hold_end;
    return true;
  }

  // A force push's profile and force (no obstacle).
  void shapeForcePush(Episode& e) {
    // A linear ramp of duration T rises 10-90 % in 0.8 T.
    e.rise_s = U_(rng_) < 0.5 ? 0.005 + 0.02 * U_(rng_) : 0.06 + 0.14 * U_(rng_);
    e.t_appear = e.t_contact;
    e.t_press_end = e.t_contact + e.rise_s / 0.8;
    e.t_hold_end = e.t_press_end + 0.1 + 1.4 * U_(rng_);
    e.t_end = e.t_hold_end + 0.05 + 0.25 * U_(rng_);
    const Vec3 tangent = sim::perpendicular(e.n_L);
    const double turn = 2.0 * M_PI * U_(rng_);
    const Vec3 t_dir = std::cos(turn) * tangent + std::sin(turn) * e.n_L.cross(tangent);
    e.push_force_L =
        (10.0 + 90.0 * U_(rng_)) * o_.force_scale * (-e.n_L + 0.3 * U_(rng_) * t_dir).normalized();
    e.force_cap = 1e9;  // the force is what it is
  }

  // The episode's times (and depth) by its kind; false when its obstacle cannot reach the point.
  bool timeEpisode(Episode& e, const Vec3& axis, const Vec3& p, const Vec3& nrm, size_t cap_index) {
    // The straight approach of a moving object of radius r from `gap` away.
    auto path_clear = [&](double r, double gap) {
      return clearOfOthers(cap_index, p + nrm * (r + 0.005), p + nrm * (r + gap), r);
    };
    switch (e.kind) {
      case Kind::kPost:
      case Kind::kClamp:
        return placePost(e, axis, p, nrm, cap_index);
      case Kind::kHardObject:
      case Kind::kSoftPusher: {
        e.approach_gap = 0.15 + 0.1 * U_(rng_);
        e.approach_speed = (0.2 + 0.4 * U_(rng_)) * o_.approach_speed_scale;
        e.t_appear = e.t_contact - e.approach_gap / e.approach_speed;
        if (!path_clear(e.kind == Kind::kHardObject ? kObjectRadius : kPusherRadius,
                        e.approach_gap))
          return false;
        e.t_press_end = e.t_contact;  // set below, from the depth and the speed
        e.t_hold_end =
            U_(rng_) < 0.6 ? 0.1 + 0.6 * U_(rng_) : 1.0 + 1.5 * U_(rng_);  // hold, for now
        e.depth = e.kind == Kind::kHardObject ? 0.003 + 0.02 * U_(rng_) : 0.02 + 0.1 * U_(rng_);
        return true;
      }
      case Kind::kSoftHold:
        e.approach_gap = 0.1;
        e.t_appear = e.t_contact - 0.4;
        if (!path_clear(kPusherRadius, e.approach_gap)) return false;
        e.t_press_end = e.t_contact + 0.3;
        e.t_hold_end = e.t_press_end + 2.0 + 6.0 * U_(rng_);
        e.t_end = e.t_hold_end + 0.4;
        e.depth = 0.04 + 0.06 * U_(rng_);
        return true;
      case Kind::kForcePush:
        shapeForcePush(e);
        return true;
      case Kind::kGuided:
        e.approach_gap = 0.08;
        e.t_appear = e.t_contact - 1.0;
        if (!path_clear(kPusherRadius, e.approach_gap)) return false;
        e.t_press_end = e.t_contact + 0.8 + 0.6 * U_(rng_);  // slow force build-up
        e.t_hold_end = e.t_press_end + 1.0 + 2.0 * U_(rng_);
        e.t_end = e.t_hold_end + 0.8;  // slow release
        e.depth = 0.04 + 0.06 * U_(rng_);
        return true;
    }
    return false;
  }

  // The force cap; a moving object's mount spring (the force stays near k · depth, 10-150 N)
  // and its timing from its speed. False when the episode would outlast the recording.
  bool finishEpisode(Episode& e) {
    if (e.kind != Kind::kForcePush)
      e.force_cap = (40.0 + (kForceCap - 40.0) * U_(rng_)) * o_.force_scale;
    if (e.kind == Kind::kClamp) e.force_cap = 1e9;  // it does not give way
    if (!isPost(e.kind) && e.kind != Kind::kForcePush) {
      const int jnt = e.kind == Kind::kHardObject ? object_joint_ : pusher_joint_;
      const double k = e.kind == Kind::kHardObject ? 3000 + 5000 * U_(rng_)
                       : e.kind == Kind::kGuided   ? 300 + 500 * U_(rng_)
                                                   : 400 + 1100 * U_(rng_);
      const double mass = e.kind == Kind::kHardObject ? 2.0 : 1.0;
      m_->jnt_stiffness[jnt] = k;
      m_->dof_damping[m_->jnt_dofadr[jnt]] = 2.0 * std::sqrt(k * mass);
      e.depth = std::clamp(e.depth, 10.0 * o_.force_scale / k, 150.0 * o_.force_scale / k);
    }
    if (e.approach_speed > 0.0) {
      // A moving object reaches the link at its approach speed (an impact) and its mount
      // decelerates uniformly over the commanded depth past the surface, then holds.
      e.t_press_end = e.t_contact + 2.0 * e.depth / e.approach_speed;
      e.t_hold_end += e.t_press_end;
      e.t_end = e.t_hold_end + 0.3;
      if (e.t_end > o_.duration_s - 0.2) return false;
    }
    return true;
  }

  // A new episode on a link drawn once (retries move the time and the point, so that links that
  // are hard to reach, short wrist links, are not drawn less often); false when none fits.
  bool planEpisode(double t_now) {
    const Kind kind = kinds_[static_cast<size_t>(rng_() % kinds_.size())];
    const int link = 1 + static_cast<int>(rng_() % static_cast<unsigned>(n_));
    for (int attempt = 0; attempt < 60; ++attempt) {
      Episode e{};
      e.kind = kind;
      const double lead = kind == Kind::kGuided ? 1.5 : 0.7;
      e.t_contact = t_now + lead + 0.1 * attempt;
      planner_.extendTo(e.t_contact + 12.0);
      e.link = link;
      std::vector<const sim::Capsule*> on_link;
      for (const auto& c : capsules_)
        if (c.link == e.link) on_link.push_back(&c);
      if (on_link.empty()) continue;
      const sim::Capsule& cap = *on_link[rng_() % on_link.size()];
      const size_t cap_index = static_cast<size_t>(&cap - capsules_.data());
      Vec3 axis = cap.b_L - cap.a_L;
      if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
      axis.normalize();
      const double best = choosePoint(e, cap, axis);
      if (isPost(kind) && (best < 0.01 || best > 0.12)) continue;  // run into it, gently
      Vec3 p, nrm, v;
      plannedPoint(e.t_contact, e.link, e.p_L, e.n_L, p, nrm, &v);
      if (p.z() < 0.05) continue;
      if (!timeEpisode(e, axis, p, nrm, cap_index)) continue;
      if (e.t_end > o_.duration_s - 0.2) return false;
      if (!finishEpisode(e)) return false;
      episodes_.push_back(e);
      return true;
    }
    return false;
  }

  // The episode in progress at t (planning the next one when it is due), or null.
  Episode* scheduleEpisodes(double t) {
    planner_.extendTo(t + 15.0);
    if (!kinds_.empty() && t >= next_episode_ && (current_ >= episodes_.size())) {
      if (!planEpisode(t))
        next_episode_ = t + 0.5;
      else
        next_episode_ = 1e300;
    }
    parkAll();
    Episode* ep = current_ < episodes_.size() ? &episodes_[current_] : nullptr;
    if (ep && t >= ep->t_end) {
      ++current_;
      next_episode_ = t + o_.contact_gap_s * (0.5 + U_(rng_));
      ep = nullptr;
    }
    return ep;
  }

  // Closed loop: a reaction moves the arm off its plan, and an obstacle planned against the
  // plan could appear inside the arm (a teleported obstacle, no physics); such an episode is
  // dropped. The open loop never checks, so its output is as before.
  void dropIfInsideArm(double t, Episode* ep) {
    if (!o_.react || !ep || !ep->active(t) || ep->kind == Kind::kForcePush || ep->spawn_checked)
      return;
    ep->spawn_checked = true;
    Vec3 a, b;
    double r;
    if (isPost(ep->kind)) {
      const Vec3 axis =
          Eigen::Quaterniond(ep->post_quat[0], ep->post_quat[1], ep->post_quat[2], ep->post_quat[3])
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
    if (!clearOfArm(d_, capsules_, link_body_, nominal_.baseBody(), a, b, r)) ep->t_end = t;
  }

  // A moving object's surface outside the link's planned surface at t, m (negative: pressed in).
  double objectGap(double t, Episode& e) {
    const bool backing = e.backed_off_at > 0;
    const double t_back = backing ? e.backed_off_at : e.t_hold_end;
    double gap;
    if (t >= t_back) {
      const double from = backing ? e.gap_at_back_off : -e.depth;
      gap = from + (e.approach_gap - from) * smoothStep((t - t_back) / (e.t_end - t_back));
    } else if (t < e.t_contact) {
      gap =
          e.approach_speed > 0.0
              ? e.approach_speed * (e.t_contact - t)
              : e.approach_gap * (1.0 - smoothStep((t - e.t_appear) / (e.t_contact - e.t_appear)));
    } else if (e.approach_speed > 0.0) {
      const double x = std::clamp((t - e.t_contact) / (e.t_press_end - e.t_contact), 0.0, 1.0);
      gap = -e.depth * (1.0 - (1.0 - x) * (1.0 - x));
    } else {
      gap = -e.depth * smoothStep((t - e.t_contact) / (e.t_press_end - e.t_contact));
    }
    if (!backing) e.gap_at_back_off = gap;
    return gap;
  }

  // The episode's obstacle where it is at t.
  void driveObstacle(double t, Episode* ep) {
    if (!ep || !ep->active(t) || ep->kind == Kind::kForcePush) return;
    if (isPost(ep->kind)) {
      place(post_mocap_, ep->post_center, ep->post_quat);
      return;
    }
    // An object strikes the link where the plan has it. In closed loop, from the strike on, it
    // presses toward that point fixed in the world (it does not chase a plan the reacting arm
    // no longer follows); open loop, it follows the planned point throughout.
    Vec3 p, nrm;
    plannedPoint(o_.react ? std::min(t, ep->t_contact) : t, ep->link, ep->p_L, ep->n_L, p, nrm,
                 nullptr);
    const double gap = objectGap(t, *ep);
    if (ep->kind == Kind::kHardObject)
      place(object_mocap_, p + nrm * (kObjectRadius + gap), sim::quatFromX(-nrm));
    else
      place(pusher_mocap_, p + nrm * (kPusherRadius + gap), sim::quatFromX(-nrm));
  }

  // Controller: joint impedance around the plan, gravity and feed-forward from the nominal
  // model (or, closed loop, the reaction's command).
  void control(double t) {
    for (int j = 0; j < n_; ++j) {
      q_[j] = d_->qpos[qadr_[static_cast<size_t>(j)]];
      dq_[j] = d_->qvel[vadr_[static_cast<size_t>(j)]];
    }
    planner_.desired(t, qd_, dqd_, ddqd_);
    nom_.update(q_, dq_);
    tau_ = o_.stiffness * (qd_ - q_) + damping_.cwiseProduct(dqd_ - dq_) + nom_.bias() +
           nom_.massMatrix() * ddqd_;
    if (command_) applyReaction(*command_, o_.stiffness, damping_, q_, dq_, nom_.bias(), tau_);
    for (int j = 0; j < n_; ++j) {
      tau_[j] = std::clamp(tau_[j], -nominal_.torqueLimit()[j], nominal_.torqueLimit()[j]);
      d_->qfrc_applied[vadr_[static_cast<size_t>(j)]] = tau_[j];
    }
  }

  // A force push: its force at the link's point, as MuJoCo's body force (at the body's centre
  // of mass: the force and its moment about it).
  void applyPush(double t, Episode* ep) {
    push_F_.setZero();
    push_p_.setZero();
    push_link_ = 0;
    for (int k = 1; k <= n_; ++k) {
      double* xf = d_->xfrc_applied + 6 * link_body_[static_cast<size_t>(k)];
      std::fill(xf, xf + 6, 0.0);
    }
    if (!ep || ep->kind != Kind::kForcePush || t < ep->t_contact || t >= ep->t_end) return;
    const double a = t < ep->t_press_end  ? (t - ep->t_contact) / (ep->t_press_end - ep->t_contact)
                     : t < ep->t_hold_end ? 1.0
                                          : (ep->t_end - t) / (ep->t_end - ep->t_hold_end);
    const int b = link_body_[static_cast<size_t>(ep->link)];
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * b);
    push_link_ = ep->link;
    push_p_ = Vec3(d_->xpos + 3 * b) + R * ep->p_L;
    push_F_ = std::clamp(a, 0.0, 1.0) * (R * ep->push_force_L);
    const Vec3 moment = (push_p_ - Vec3(d_->xipos + 3 * b)).cross(push_F_);
    double* xf = d_->xfrc_applied + 6 * b;
    for (int i = 0; i < 3; ++i) {
      xf[i] = push_F_[i];
      xf[3 + i] = moment[i];
    }
  }

  // MuJoCo's contact c as a force on the robot at a point of its surface (MuJoCo's point is
  // mid-penetration); false when it is not between a robot link and an obstacle within touch.
  bool robotContact(int c, int& k, Vec3& F, Vec3& p) const {
    const mjContact& con = d_->contact[c];
    int robot_geom = -1;
    double sign = 0.0;
    if (isObstacle(con.geom1) && body_link_[static_cast<size_t>(m_->geom_bodyid[con.geom2])] > 0) {
      robot_geom = con.geom2;
      sign = 1.0;  // the force of geom1 on geom2 acts along the contact frame
    } else if (isObstacle(con.geom2) &&
               body_link_[static_cast<size_t>(m_->geom_bodyid[con.geom1])] > 0) {
      robot_geom = con.geom1;
      sign = -1.0;
    } else {
      return false;
    }
    if (con.dist > kTouchDistance) return false;
    F.setZero();
    if (con.efc_address >= 0) {
      mjtNum f6[6];
      mj_contactForce(m_, d_, c, f6);
      const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);
      F = sign * (frame.transpose() * Vec3(f6[0], f6[1], f6[2]));
    }
    k = body_link_[static_cast<size_t>(m_->geom_bodyid[robot_geom])];
    p = Vec3(con.pos);
    const int g = robot_geom;
    const Vec3 gpos(d_->geom_xpos + 3 * g);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> gmat(d_->geom_xmat +
                                                                              9 * g);
    const double half = m_->geom_type[g] == mjGEOM_CAPSULE ? m_->geom_size[3 * g + 1] : 0.0;
    if (m_->geom_type[g] == mjGEOM_CAPSULE || m_->geom_type[g] == mjGEOM_SPHERE) {
      const Vec3 axis = gmat.col(2);
      const Vec3 on = sim::closestOnSegment(gpos - half * axis, gpos + half * axis, p);
      const Vec3 dir = p - on;
      if (dir.norm() > 1e-9) p = on + m_->geom_size[3 * g] * dir.normalized();
    }
    return true;
  }

  // Ground truth of this step's state: the contacts between robot links and obstacles (and the
  // push), the true external torque Σ J(p)ᵀ F in tau_ext_, and the episode's labels. `force`:
  // the total contact force's magnitude.
  TruthSample observeContacts(double t, Episode* ep, double& force) {
    StepContacts sc;
    tau_ext_.setZero();
    for (int c = 0; c < d_->ncon; ++c) {
      int k = 0;
      Vec3 F, p;
      if (!robotContact(c, k, F, p)) continue;
      sc.add(k, F, p);
      // The true external torque (nominal kinematics are at this step's q).
      nom_.pointJacobianWorld(k, p, J_);
      tau_ext_.noalias() += J_.transpose() * F;
    }
    if (push_link_ > 0 && push_F_.norm() > 0.0) {
      // The push's force and point (at the step's q, where it was applied).
      sc.add(push_link_, push_F_, push_p_);
      nom_.pointJacobianWorld(push_link_, push_p_, J_);
      tau_ext_.noalias() += J_.transpose() * push_F_;
    }
    const int link = sc.strongest(n_);
    Vec3 F_total = Vec3::Zero();
    for (const Vec3& f : sc.F_link) F_total += f;
    force = F_total.norm();
    TruthSample ts;
    if (link == 0) return ts;
    ts.contact = true;
    for (bool b : sc.touched) ts.n_contacts += b ? 1 : 0;
    // With several links touched, the contract's point and force are the strongest link's.
    ts.link = link;
    ts.point = surfacePoint(
        link, sc.p_sum[static_cast<size_t>(link)] / sc.w_sum[static_cast<size_t>(link)]);
    ts.force = sc.F_link[static_cast<size_t>(link)];
    ts.has_point = ts.has_force = ts.has_s = true;
    ts.s = skeleton_.sOfPoint(nom_, link, ts.point);
    label(t, ts);
    if (ep && force > ep->force_cap && ep->backed_off_at < 0) {
      // Too hard: the post gives way, a moving object withdraws at once.
      if (isPost(ep->kind)) {
        ep->t_end = t;
      } else {
        ep->backed_off_at = t;
        ep->t_end = t + 0.3;
      }
    }
    return ts;
  }

  // A contact's labels (its episode's) and its physics event number.
  void label(double t, TruthSample& ts) {
    const int episode_index = static_cast<int>(std::min(current_, episodes_.size() - 1));
    const Episode& labelled = episodes_[static_cast<size_t>(episode_index)];
    const Labels lab = labelsOf(labelled.kind);
    ts.hardness = labelled.kind == Kind::kForcePush
                      ? (labelled.rise_s < kHardRiseS ? "hard" : "soft")
                      : lab.hardness;
    ts.motion = lab.motion;
    ts.intent = lab.intent;
    if (episode_index != last_contact_episode_ || t - last_contact_t_ > 0.02) ++event_id_;
    ts.event = event_id_;
    last_contact_t_ = t;
    last_contact_episode_ = episode_index;
  }

  // The nearest point of link k's surface (its capsules, at the nominal kinematics' q) to p:
  // where several contact points of one link are averaged, back onto the surface.
  Vec3 surfacePoint(int k, const Vec3& p) {
    Vec3 best = p;
    double best_d = 1e300;
    const Eigen::Matrix3d R = nom_.linkRotation(k);
    const Vec3 x = nom_.linkPosition(k);
    for (const auto& c : capsules_) {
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
  }

  void startRecording() {
    rec_.meta.robot = robot_name_;
    rec_.meta.joints = n_;
    rec_.meta.rate_hz = o_.output_rate_hz;
    rec_.meta.source = "simulation";
    rec_.meta.scenario = o_.scenario;
    rec_.meta.seed = static_cast<long long>(o_.seed);
    rec_.meta.labelled = true;
    rec_.meta.notes =
        "proprio simulate: MuJoCo " + std::string(mj_versionString()) + ", physics " +
        std::to_string(static_cast<int>(o_.physics_rate_hz)) + " Hz, joint impedance " +
        std::to_string(static_cast<int>(o_.stiffness)) + " N*m/rad, model error (mass " +
        std::to_string(o_.mass_error) + ", CoM " + std::to_string(o_.com_error_m) + " m, payload " +
        std::to_string(o_.payload_kg) + " kg, robot seed " + std::to_string(o_.robot_seed) + ")";
    rec_.has_q_cmd = true;
    dt_ = m_->opt.timestep;
    steps_ = static_cast<long>(std::floor(o_.duration_s * o_.physics_rate_hz));
    const size_t expected = static_cast<size_t>(steps_ / decimation_ + 1);
    rec_.samples.reserve(expected);
    rec_.truth.reserve(expected);
    rec_.traj.reserve(expected);
    rec_.q_cmd.reserve(expected);
    strike_.reserve(expected);
    period_peak_.reserve(expected);
    progress_every_ = std::max(1L, steps_ / 100);
  }

  // An output sample: the sensors (quantised encoders, noisy velocity, torque with offset,
  // ripple and noise, the emulated robot estimate) and its truth.
  void emitSample(double t, TruthSample ts) {
    // No contact at this instant nor at the previous one, but a strike in between: the sample
    // carries the strike's strongest step (kept below if its impulse is enough to be felt).
    const bool felt = period_impulse_ >= kStrikeImpulse;
    const bool between = felt && !ts.contact && !instant_contact_before_;
    instant_contact_before_ = ts.contact;
    if (between) ts = period_best_;
    // A strike felt in this period (with contact at the instant or not): a stretch of one
    // sample is kept for it.
    strike_.push_back(felt ? 1 : 0);
    period_peak_.push_back(std::max(0.0, period_best_force_));
    period_best_force_ = -1.0;
    period_impulse_ = 0.0;
    Sample s = Sample::zeros(n_);
    s.t = t;
    for (int j = 0; j < n_; ++j) {
      s.q[j] = std::round(q_[j] / encoder_step_) * encoder_step_;
      s.dq[j] = dq_[j] + o_.velocity_noise * N_(rng_);
      s.tau[j] = tau_[j] + offset_[j] +
                 o_.ripple_amplitude * std::sin(o_.ripple_periods * q_[j] + ripple_phase_[j]) +
                 o_.torque_noise * N_(rng_);
      s.tau_ext_robot[j] = robot_estimate_.value()[j] + o_.robot_estimate_noise * N_(rng_);
    }
    s.has_dq = o_.with_velocity;
    s.has_tau_ext_robot = true;
    if (o_.on_sample) o_.on_sample(s, ts);
    if (o_.react) command_ = o_.react(s, qd_);  // held until the next output sample
    rec_.samples.push_back(s);
    rec_.truth.push_back(ts);
    rec_.traj.push_back(planner_.trajectoryAt(t));
    rec_.q_cmd.push_back(qd_);
  }

  // Events as the output samples see them: contiguous stretches of one physics event, numbered
  // 1, 2, ... in order. Dropped from the labels: a stretch that shows in a single sample
  // (shorter than one output period, it has no duration to speak of) unless its period holds a
  // strike (above), and one whose force, over every physics step of its periods, never exceeds
  // 1 N (a graze within the touch distance, no collision).
  void numberEvents() {
    std::vector<TruthSample>& truth = rec_.truth;
    std::vector<int> stretch(truth.size(), 0);  // output-level stretches of one physics event
    std::vector<double> peak(1, 0.0);
    std::vector<int> length(1, 0);
    for (size_t i = 0; i < truth.size(); ++i) {
      const int raw = truth[i].event;
      if (raw == 0) continue;
      if (i == 0 || truth[i - 1].event != raw) {
        peak.push_back(0.0);
        length.push_back(0);
      }
      stretch[i] = static_cast<int>(peak.size()) - 1;
      peak.back() = std::max(peak.back(), period_peak_[i]);  // the steps between instants too
      ++length.back();
    }
    std::vector<int> id(peak.size(), 0);
    int next_id = 0;
    std::vector<char> stretch_strike(peak.size(), 0);
    for (size_t i = 0; i < truth.size(); ++i)
      if (strike_[i]) stretch_strike[static_cast<size_t>(stretch[i])] = 1;
    for (size_t k = 1; k < peak.size(); ++k)
      if ((length[k] > 1 || stretch_strike[k]) && peak[k] >= 1.0) id[k] = ++next_id;
    for (size_t i = 0; i < truth.size(); ++i) {
      if (stretch[i] == 0) continue;
      if (id[static_cast<size_t>(stretch[i])] == 0)
        truth[i] = TruthSample{};
      else
        truth[i].event = id[static_cast<size_t>(stretch[i])];
    }
  }

  const RobotModel& nominal_;
  const std::string& robot_name_;
  const SimulationOptions& o_;
  const int n_;
  const int decimation_;
  std::unique_ptr<mjModel, void (*)(mjModel*)> model_;
  mjModel* m_;
  std::unique_ptr<mjData, void (*)(mjData*)> data_;
  mjData* d_ = nullptr;
  // The robot's joints and bodies in the scene, and the obstacles.
  std::vector<int> qadr_, vadr_, body_link_, link_body_;  // link_body_[k]: link k's body
  int post_mocap_ = -1, object_mocap_ = -1, object_joint_ = -1, pusher_mocap_ = -1,
      pusher_joint_ = -1;
  std::array<int, 3> obstacle_geoms_{};
  // Nominal model for the controller, the planner and the skeleton.
  Dynamics nom_, plan_dyn_;
  const Skeleton skeleton_;
  const std::vector<sim::Capsule> capsules_;
  sim::Planner planner_;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> U_{0.0, 1.0};
  std::normal_distribution<double> N_{0.0, 1.0};
  // The controller's damping and the sensors' imperfections.
  JointVector damping_, offset_, ripple_phase_;
  double encoder_step_ = 0.0;
  std::vector<Kind> kinds_;
  std::vector<Episode> episodes_;
  double next_episode_ = 0.0;
  size_t current_ = 0;  // index of the episode in progress or next
  JointVector qd_, dqd_, ddqd_, q_, dq_, tau_, tau_ext_;
  Vec3 push_F_ = Vec3::Zero(), push_p_ = Vec3::Zero();
  int push_link_ = 0;
  const ReactionCommand* command_ = nullptr;  // closed loop: the reaction to the last sample
  LowPass robot_estimate_;
  PointJacobian J_;
  double dt_ = 0.0;
  long steps_ = 0, progress_every_ = 1;
  // Physics substeps where the impedance law needs them (chooseSubsteps).
  std::vector<mjtNum> full_mass_;
  JointMatrix arm_mass_;
  int substeps_ = 1, max_substeps_ = 1;
  long substepped_steps_ = 0;
  int event_id_ = 0;
  double last_contact_t_ = -1e9;
  int last_contact_episode_ = -1;
  // A strike that comes and goes between two output instants (a bounce of a few milliseconds
  // at 100 Hz): the strongest step of such an output period, and the impulse of its contact.
  TruthSample period_best_;
  double period_best_force_ = -1.0, period_impulse_ = 0.0;
  bool instant_contact_before_ = false;  // at the previous output instant
  std::vector<char> strike_;             // per output sample: its period holds a strike's impulse
  std::vector<double> period_peak_;      // per output sample: the largest force of its period
  Recording rec_;
};

}  // namespace

Recording simulate(const RobotModel& nominal, const std::string& robot_name,
                   const SimulationOptions& o) {
  return Simulation(nominal, robot_name, o).run();
}

}  // namespace proprio
