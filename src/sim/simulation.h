// The simulator's parts (private to src/sim): the scene's objects and constants, the contact
// kinds and their labels, the episode, the impedance law's stability, and the Simulation class,
// whose methods are defined by concept: the loop, the controller and the sensors
// (sim_loop.cpp), episode planning and obstacles (sim_episodes.cpp), the ground truth
// (sim_truth.cpp); the scene (sim_scene.cpp) and the entry points (simulator.cpp).
#pragma once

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
#include "core/model/geometry.h"
#include "core/model/mujoco_xml.h"
#include "core/model/urdf.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/core/filters.h"
#include "proprio/core/skeleton.h"
#include "proprio/sim/simulator.h"
#include "sim/planner.h"

namespace proprio {
namespace simulation {
namespace fs = std::filesystem;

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

inline const char* kObstacleXml = R"(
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
// kTouch: a person's touch on the arm holding its pose: a force at a body-fixed point whose
// direction wanders around the inward normal while the hand presses (no obstacle).
// kTwoPush: two force pushes on two links, the second beginning while the first holds, both held
// together a while (no obstacle; ../shared/DATASET.md §4 labels both).
// kPostPush: a link runs into a post that does not give way and, while it is held there, a force
// push on another link (the post's contact is MuJoCo's, the push's is known exactly; both
// labelled as in kTwoPush).
enum class Kind {
  kPost,
  kHardObject,
  kSoftPusher,
  kSoftHold,
  kGuided,
  kForcePush,
  kClamp,
  kTouch,
  kTwoPush,
  kPostPush
};

// Kinds that are a force at a link point without an obstacle.
inline bool isForceOnly(Kind k) {
  return k == Kind::kForcePush || k == Kind::kTouch || k == Kind::kTwoPush;
}

// The fixed posts: the hard static one, and the clamp (a post that does not give way).
inline bool isPost(Kind k) { return k == Kind::kPost || k == Kind::kClamp || k == Kind::kPostPush; }

// Kinds whose episode holds two contacts at once, the second a force push.
inline bool isSeveral(Kind k) { return k == Kind::kTwoPush || k == Kind::kPostPush; }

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

inline Labels labelsOf(Kind k) {
  switch (k) {
    case Kind::kPost:
    case Kind::kClamp:
    case Kind::kPostPush:  // the post's contact; the push's hardness is not labelled apart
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
    case Kind::kTwoPush:
      return {"soft", "dynamic", "accidental"};  // hardness: the episode's rise (kHardRiseS)
    case Kind::kTouch:
      return {"soft", "static", "intended"};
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
  // Touch: the direction's tilt from the inward normal swings in [0, wander] at wander_hz[0]
  // while it turns around the normal at wander_hz[1] (rad, Hz, rad).
  double wander = 0.0;
  double room_s = 0.0;  // touch: how long the arm holds its pose from t_contact, s
  double wander_hz[2] = {0.0, 0.0};
  double wander_phase[2] = {0.0, 0.0};
  double gap_at_back_off = 0.0;  // the object's gap when it started to withdraw, m
  // Two pushes: the first push ends at t_first_end (t_end is the episode's, the later of the
  // two); the second push's link (0: none), surface point and outward normal, peak force (link
  // frame) and profile (contact, end of its ramp, end of its hold, end), s.
  double t_first_end = 0.0;
  int link2 = 0;
  Vec3 p2_L = Vec3::Zero(), n2_L = Vec3::Zero(), push2_force_L = Vec3::Zero();
  double t2_contact = 0.0, t2_press_end = 0.0, t2_hold_end = 0.0, t2_end = 0.0;
  bool active(double t) const { return t >= t_appear && t < t_end; }
  bool spawn_checked = false;  // closed loop: the arm's actual pose checked when it appears
};

inline double smoothStep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

/// The MuJoCo scene: the robot's model with the obstacles (posts, objects, pushers) added.
mjModel* loadScene(const RobotModel& nominal);
/// The simulated robot differs from the nominal one: link masses, centres of mass, a payload.
void applyModelError(mjModel* m, const RobotModel& nominal, const SimulationOptions& o);

// Whether the segment [a, b] of radius r is clear of (does not cut into) every capsule of the
// arm at its actual pose (MuJoCo's current body poses).
inline bool clearOfArm(const mjData* d, const std::vector<sim::Capsule>& capsules,
                       const std::vector<int>& link_body, int base_body, const Vec3& a,
                       const Vec3& b, double r) {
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
inline double impedanceSpectralRadius(const JointMatrix& M, double stiffness,
                                      const JointVector& damping, double dt) {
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
inline bool lawIsStable(const JointMatrix& M, double stiffness, const JointVector& damping,
                        double dt, double& radius) {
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
inline void applyReaction(const ReactionCommand& c, double stiffness, const JointVector& damping,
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
inline int decimationOf(const SimulationOptions& o) {
  checkOptions(o);
  return static_cast<int>(std::lround(o.physics_rate_hz / o.output_rate_hz));
}

// The episode kinds a scenario draws from (none: free motion).
inline std::vector<Kind> kindsOf(const std::string& scenario) {
  if (scenario == "hard_static") return {Kind::kPost};
  if (scenario == "clamp") return {Kind::kClamp};
  if (scenario == "hard_dynamic") return {Kind::kHardObject};
  if (scenario == "soft_dynamic") return {Kind::kSoftPusher};
  if (scenario == "static_load") return {Kind::kSoftHold};
  if (scenario == "mixed") return {Kind::kHardObject, Kind::kSoftPusher};
  if (scenario == "guided") return {Kind::kGuided};
  if (scenario == "force_push") return {Kind::kForcePush};
  if (scenario == "touch") return {Kind::kTouch};
  if (scenario == "two_push") return {Kind::kTwoPush};
  if (scenario == "post_push") return {Kind::kPostPush};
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
  // The link with the largest resultant among those touched (other than `except`), 0 if none.
  int strongest(int n, int except = 0) const {
    int link = 0;
    for (int k = 1; k <= n; ++k)
      if (touched[static_cast<size_t>(k)] && k != except &&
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

  Recording run();

 private:
  // Robot joints, bodies and geoms in the scene (same names as in the nominal model).
  void findRobot();

  void findObstacles();

  // One physics step of h at t: the episodes, the obstacles, the controller, the physics, and
  // the ground truth after it.
  TruthSample physicsStep(double t, double h);

  // The physics substeps per step for the output period from t: the fewest (1, 2, 4, ...) at
  // which the impedance law, as the step integrates it, is stable on the arm's inertia at its
  // pose (MuJoCo's, with the model error). Where joint axes line up, the mode that turns them
  // against each other has only the links between them to move and needs a shorter step (the
  // Kinova Gen3 upright); a joint controller runs its loop far faster than 1 kHz. Refuses a law
  // that 64 substeps do not make stable (a diverging arm is not a robot).
  void chooseSubsteps(double t);

  // Says in the recording's notes where the physics step was divided (nothing when it never was).
  void noteSubsteps();

  // The controller's damping, the sensors' imperfections (fixed for the robot), the start at
  // home at rest, and the first episode's time.
  void setUpRobot();

  bool isObstacle(int g) const {
    return std::find(obstacle_geoms_.begin(), obstacle_geoms_.end(), g) != obstacle_geoms_.end();
  }
  void park(int mocap, double z);
  void parkAll();
  void place(int mocap, const Vec3& p, const Eigen::Vector4d& q);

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
  double choosePoint(Episode& e, const sim::Capsule& cap, const Vec3& axis);

  // Whether the segment [a, b] of radius r is clear of every capsule of the planned arm but the
  // episode's own (capsules of one link overlap): the obstacle reaches the point without
  // touching any other part of the robot first.
  bool clearOfOthers(size_t cap_index, const Vec3& a, const Vec3& b, double radius);

  // A post (or clamp) beside the planned point; false when it would touch another capsule.
  bool placePost(Episode& e, const Vec3& axis, const Vec3& p, const Vec3& nrm, size_t cap_index);

  // A force push's profile and force (no obstacle).
  void shapeForcePush(Episode& e);
  // A force F_L (link frame) at p_L of `link`, scaled by level, added to the link's applied
  // wrench; its world force and point out.
  void applyForce(int link, const Vec3& p_L, const Vec3& F_L, double level, Vec3& F_W, Vec3& p_W);
  // Two pushes: the first shaped as a force push, the second on another link, 0.1-0.5 s later,
  // both held together 0.6-1.8 s, 20-80 N each; false when no second point is found.
  // A force push's 10-90 % rise: 5-25 ms or 60-200 ms, even odds, s.
  double drawPushRise();
  // A force push's force in the link frame: least_n + U · span_n newtons (× force_scale) along the
  // inward normal plus up to 30 % tangential in a random direction.
  Vec3 drawPushForce(const Vec3& n_L, double least_n, double span_n);
  bool shapeTwoPush(Episode& e);
  bool shapePostPush(Episode& e);
  bool placeSecondPush(Episode& e);
  // A touch's profile, force and wander, inside the rest planEpisode found (room_s); false
  // when the rest is too short.
  bool shapeTouch(Episode& e);

  // The episode's times (and depth) by its kind; false when its obstacle cannot reach the point.
  bool timeEpisode(Episode& e, const Vec3& axis, const Vec3& p, const Vec3& nrm, size_t cap_index);

  // The force cap; a moving object's mount spring (the force stays near k · depth, 10-150 N)
  // and its timing from its speed. False when the episode would outlast the recording.
  bool finishEpisode(Episode& e);

  // A new episode on a link drawn once (retries move the time and the point, so that links that
  // are hard to reach, short wrist links, are not drawn less often); false when none fits.
  bool planEpisode(double t_now);

  // The episode in progress at t (planning the next one when it is due), or null.
  Episode* scheduleEpisodes(double t);

  // Closed loop: a reaction moves the arm off its plan, and an obstacle planned against the
  // plan could appear inside the arm (a teleported obstacle, no physics); such an episode is
  // dropped. The open loop never checks, so its output is as before.
  void dropIfInsideArm(double t, Episode* ep);

  // A moving object's surface outside the link's planned surface at t, m (negative: pressed in).
  double objectGap(double t, Episode& e);

  // The episode's obstacle where it is at t.
  void driveObstacle(double t, Episode* ep);

  // Controller: joint impedance around the plan, gravity and feed-forward from the nominal
  // model (or, closed loop, the reaction's command).
  void control(double t);

  // A force push: its force at the link's point, as MuJoCo's body force (at the body's centre
  // of mass: the force and its moment about it).
  void applyPush(double t, Episode* ep);
  // A two-push episode's labels (../shared/DATASET.md §4): each push's id (1 the first, 2 the
  // second) and the weaker one's link, point and force as contact 2.
  void labelTwoPushes(int link, const StepContacts& sc, TruthSample& ts);

  // MuJoCo's contact c as a force on the robot at a point of its surface (MuJoCo's point is
  // mid-penetration); false when it is not between a robot link and an obstacle within touch.
  bool robotContact(int c, int& k, Vec3& F, Vec3& p) const;

  // Ground truth of this step's state: the contacts between robot links and obstacles (and the
  // push), the true external torque Σ J(p)ᵀ F in tau_ext_, and the episode's labels. `force`:
  // the total contact force's magnitude.
  TruthSample observeContacts(double t, Episode* ep, double& force);

  // A contact's labels (its episode's) and its physics event number.
  void label(double t, TruthSample& ts);

  // The nearest point of link k's surface (its capsules, at the nominal kinematics' q) to p:
  // where several contact points of one link are averaged, back onto the surface.
  Vec3 surfacePoint(int k, const Vec3& p);

  void startRecording();

  // An output sample: the sensors (quantised encoders, noisy velocity, torque with offset,
  // ripple and noise, the emulated robot estimate) and its truth.
  void emitSample(double t, TruthSample ts);

  // Events as the output samples see them: contiguous stretches of one physics event, numbered
  // 1, 2, ... in order. Dropped from the labels: a stretch that shows in a single sample
  // (shorter than one output period, it has no duration to speak of) unless its period holds a
  // strike (above), and one whose force, over every physics step of its periods, never exceeds
  // 1 N (a graze within the touch distance, no collision).
  void numberEvents();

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
  Vec3 push2_F_ = Vec3::Zero(), push2_p_ = Vec3::Zero();  // a two-push episode's second push
  int push2_link_ = 0;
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

}  // namespace simulation
}  // namespace proprio
