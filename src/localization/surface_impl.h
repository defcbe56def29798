// The surface localizer's state and its small, hot fits (private to src/localization): the
// capsule surfaces and their grid, the per-link regressors, the fit of a push at a point, its
// χ². The search (surface_search.cpp), the link choice and posterior (surface_fit.cpp) and the
// public API (surface_localizer.cpp) are defined beside it.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "core/model/geometry.h"
#include "localization/surface_kernels.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/skeleton.h"
#include "proprio/localization/localization.h"

namespace proprio {
namespace localization {

using Vec3 = Eigen::Vector3d;
using Clock = std::chrono::steady_clock;

inline double microsSince(Clock::time_point t0) {
  return static_cast<double>(
             std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count()) /
         1000.0;
}

// Below the noise floor the torque says nothing reliable: no estimate (NaN counts as below).
inline bool belowNoiseFloor(double tau_norm, const LocalizerOptions& o) {
  return !(tau_norm >= o.min_torque_nm);
}

// No estimate from a pose or torque of the wrong size or not finite (an infinite torque would
// reach the fits as NaN), nor from a torque below the noise floor.
inline bool unusable(const JointVector& q, const JointVector& tau, int dof,
                     const LocalizerOptions& o) {
  return q.size() != dof || tau.size() != dof || !q.allFinite() || !tau.allFinite() ||
         belowNoiseFloor(tau.norm(), o);
}

// Two unit vectors perpendicular to a and to each other: the force frame about a line.
inline void lineFrame(const Vec3& a, Vec3& e1, Vec3& e2) {
  e1 = sim::perpendicular(a);
  e2 = a.cross(e1).normalized();
}

// -------------------------------------------------------------------------------------------
// The surface method: candidate points on the capsules, the force in closed form.

// A point of a capsule's surface by (t, θ): t along the axis from a (0..L the cylinder, beyond
// that the end caps up to their poles at −r and L + r), θ about the axis.
struct CapsuleSurface {
  int link = 0;
  Vec3 a, axis, e1, e2;  // link frame
  double length = 0.0, radius = 0.0;
  void at(double t, double theta, Vec3& p, Vec3& n) const {
    at(t, std::cos(theta), std::sin(theta), p, n);
  }
  // The same from cos θ and sin θ.
  void at(double t, double cos_theta, double sin_theta, Vec3& p, Vec3& n) const {
    double cos_alpha, sin_alpha;
    capAngle(t, cos_alpha, sin_alpha);
    at(t, cos_theta, sin_theta, cos_alpha, sin_alpha, p, n);
  }
  // The end cap's angle α at t, 0 at the rim and π/2 at the pole, by its cos and sin (α = 0 on
  // the cylinder): a point's normal is cos α · radial ± sin α · axis.
  void capAngle(double t, double& cos_alpha, double& sin_alpha) const {
    if (t >= 0.0 && t <= length) {
      cos_alpha = 1.0;
      sin_alpha = 0.0;
      return;
    }
    const double over = std::min(t > length ? t - length : -t, radius);
    const double alpha = 0.5 * M_PI * over / radius;
    cos_alpha = std::cos(alpha);
    sin_alpha = std::sin(alpha);
  }
  // The same from cos θ, sin θ and the cap's angle at t (capAngle).
  void at(double t, double cos_theta, double sin_theta, double cos_alpha, double sin_alpha, Vec3& p,
          Vec3& n) const {
    const Vec3 radial = cos_theta * e1 + sin_theta * e2;
    if (t >= 0.0 && t <= length) {
      n = radial;
      p = a + t * axis + radius * n;
      return;
    }
    const bool distal = t > length;
    n = cos_alpha * radial + sin_alpha * (distal ? axis : Vec3(-axis));
    p = (distal ? Vec3(a + length * axis) : a) + radius * n;
  }
};

struct GridPoint {
  int surface;
  double t, theta;
  Vec3 p_L, n_L;
  Vec3 c_L;  // p_L × d_L with d_L = −n_L: the moment arm term, precomputed
};

// The collision capsules of links 1..n as surfaces, and a grid of points on them about
// `spacing_m` apart (none buried inside another capsule of the same link).
void buildSurfaceGrid(const RobotModel& m, double spacing_m, std::vector<CapsuleSurface>& surfaces,
                      std::vector<GridPoint>& grid);

// A scalar objective f(p_L, n_L) as the batched one compassSearch takes.
template <typename Objective>
auto eachPoint(const Objective& f) {
  return [&f](const FourPoints& x, double(&v)[4]) {
    for (int l = 0; l < 4; ++l)
      if (x.use[l])
        v[l] = f(Vec3(x.p[0][l], x.p[1][l], x.p[2][l]), Vec3(x.n[0][l], x.n[1][l], x.n[2][l]));
  };
}

// A compass search over a capsule's (t, θ): the four neighbours at a step that halves when none
// is better, from `start_step` down to `min_step`. `f(points, values)` is the objective of the
// four neighbours at once (eachPoint makes one of a scalar objective); t, theta and value are
// updated in place.
template <typename Objective4>
void compassSearch(const CapsuleSurface& surf, double start_step, double min_step,
                   const Objective4& f, double& t, double& theta, double& value) {
  double step_t = start_step, step_th = step_t / surf.radius;
  const double t_lo = -surf.radius, t_hi = surf.length + surf.radius;
  // The point last moved from fits worse than the current one: it is never evaluated again.
  double from_t = std::numeric_limits<double>::quiet_NaN(), from_th = from_t;
  // cos and sin of the current θ and of the θ step: a neighbour's by the angle-sum rule.
  double cos_th = std::cos(theta), sin_th = std::sin(theta);
  double cos_step = std::cos(step_th), sin_step = std::sin(step_th);
  // The cap's angle at the current t: the θ neighbours share it.
  double cos_a, sin_a;
  surf.capAngle(t, cos_a, sin_a);
  // The four neighbours along the axes (the diagonals measured no better, at twice the cost).
  constexpr int kSteps[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
  FourPoints x;
  double tt[4], th[4], c[4], s[4], ca[4], sa[4], v[4];
  for (int iter = 0; iter < 40 && step_t > min_step; ++iter) {
    for (int l = 0; l < 4; ++l) {
      const int dt = kSteps[l][0], dth = kSteps[l][1];
      tt[l] = std::clamp(t + dt * step_t, t_lo, t_hi);
      th[l] = theta + dth * step_th;
      x.use[l] = !(tt[l] == from_t && th[l] == from_th);
      c[l] = dth == 0 ? cos_th : cos_th * cos_step - dth * sin_th * sin_step;
      s[l] = dth == 0 ? sin_th : sin_th * cos_step + dth * cos_th * sin_step;
      if (dt == 0) {
        ca[l] = cos_a;
        sa[l] = sin_a;
      } else {
        surf.capAngle(tt[l], ca[l], sa[l]);
      }
      Vec3 p_L, n_L;
      surf.at(tt[l], c[l], s[l], ca[l], sa[l], p_L, n_L);
      for (int k = 0; k < 3; ++k) {
        x.p[k][l] = p_L[k];
        x.n[k][l] = n_L[k];
      }
    }
    f(x, v);
    int pick = -1;
    double best = value;
    for (int l = 0; l < 4; ++l)
      if (x.use[l] && v[l] < best) {
        best = v[l];
        pick = l;
      }
    if (pick >= 0) {
      from_t = t;
      from_th = theta;
      t = tt[pick];
      theta = th[pick];
      cos_th = c[pick];
      sin_th = s[pick];
      cos_a = ca[pick];
      sin_a = sa[pick];
      value = best;
    } else {
      step_t *= 0.5;
      step_th *= 0.5;
      if (step_th <= 1.5) {  // the half angle's, from a step below π
        cos_step = std::sqrt(0.5 * (1.0 + cos_step));
        sin_step = sin_step / (2.0 * cos_step);
      } else {
        cos_step = std::cos(step_th);
        sin_step = std::sin(step_th);
      }
    }
  }
}

// F moved into the friction cone of coefficient mu about d (a push along d): its tangential part
// cut to mu × its normal part; false, and F zero, where F pulls (no push along d).
inline bool intoCone(Vec3& F, const Vec3& d, double mu) {
  const double in[3] = {F.x(), F.y(), F.z()};
  double out[3];
  localization::coneProjection(in, d.x(), d.y(), d.z(), mu, out);
  F = Vec3(out[0], out[1], out[2]);
  return in[0] * d.x() + in[1] * d.y() + in[2] * d.z() > 0.0;
}

// Occam's rule between links: moves to the front of `candidates` (each with `link` and `chi2`)
// the most proximal link's candidate whose χ² is within `tolerance` of the smallest (the best
// `fit` among that link's); nothing when the tolerance is 0.
template <typename Candidate, typename Fit>
void occamFirst(std::vector<Candidate>& candidates, double tolerance, const Fit& fit) {
  if (tolerance <= 0.0 || candidates.empty()) return;
  double chi2_min = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) chi2_min = std::min(chi2_min, c.chi2);
  size_t pick = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (c.chi2 > chi2_min + tolerance) continue;
    const Candidate& p = candidates[pick];
    if (p.chi2 > chi2_min + tolerance || c.link < p.link || (c.link == p.link && fit(c) < fit(p)))
      pick = i;
  }
  std::rotate(candidates.begin(), candidates.begin() + static_cast<long>(pick),
              candidates.begin() + static_cast<long>(pick) + 1);
}

// Each link's probability from its best candidate's χ² (`candidates` with `link` and `chi2`):
// ∝ exp(−(χ²_k − χ²_min) / 2T), normalized; links without a candidate 0.
template <typename Candidate>
void linkPosterior(const std::vector<Candidate>& candidates, double temperature,
                   std::array<double, kMaxDof>& p) {
  p.fill(0.0);
  std::array<double, kMaxDof + 1> best;
  best.fill(std::numeric_limits<double>::infinity());
  double chi2_min = std::numeric_limits<double>::infinity();
  for (const Candidate& c : candidates) {
    if (c.link < 1 || c.link > kMaxDof || !std::isfinite(c.chi2)) continue;
    best[static_cast<size_t>(c.link)] = std::min(best[static_cast<size_t>(c.link)], c.chi2);
    chi2_min = std::min(chi2_min, c.chi2);
  }
  if (!std::isfinite(chi2_min)) return;
  double sum = 0.0;
  for (int k = 1; k <= kMaxDof; ++k) {
    const double b = best[static_cast<size_t>(k)];
    if (!std::isfinite(b)) continue;
    p[static_cast<size_t>(k - 1)] = std::exp(-(b - chi2_min) / (2.0 * std::max(temperature, 1e-9)));
    sum += p[static_cast<size_t>(k - 1)];
  }
  for (double& x : p) x /= sum;
}

}  // namespace localization

// This folder's own code reads its private helpers unqualified (a private header).
using namespace localization;  // NOLINT(google-build-using-namespace)

struct SurfaceLocalizer::Impl {
  RobotModel model;  // a copy of the shared handle
  LocalizerOptions o;
  Dynamics dyn;
  Skeleton skel;
  std::vector<CapsuleSurface> surfaces;
  std::vector<GridPoint> grid;
  std::array<PointJacobian, kMaxDof + 1> Jv, Jw;
  // Per link, Jvᵀ R and Jwᵀ R (n × 3): a link-frame force direction d_L at p_L gives the joint
  // torques A d_L + B (p_L × d_L).
  using LinkMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, kMaxDof, 3>;
  std::array<LinkMatrix, kMaxDof + 1> A, B;
  // Their 3 × 3 products AᵀA, AᵀB, BᵀB and Aᵀτ, Bᵀτ: the fit of a point costs the same for any
  // number of joints.
  std::array<Eigen::Matrix3d, kMaxDof + 1> AA, AB, BB;
  std::array<Vec3, kMaxDof + 1> At, Bt;
  std::array<Vec3, kMaxDof + 1> x;
  std::array<Eigen::Matrix3d, kMaxDof + 1> R;
  JointVector tau;
  double tau2 = 0.0;
  // The force prior (LocalizerOptions::surface.force_scale_n): 1 / σ_F² for the χ², and the ridge
  // (σ̄ / σ_F)² of the unweighted fits (N·m² per N²); both 0 without it.
  double inv_force2 = 0.0, ridge = 0.0;
  PointJacobian Jp;
  JointVector residual;
  // Scratch of estimate(), sized once: the grid's scores and the refinement seeds.
  std::vector<std::pair<double, size_t>> scored;
  std::array<std::vector<std::pair<double, size_t>>, kMaxDof + 1> buckets;  // per link
  std::vector<size_t> seeds;
  // A refined seed: its capsule coordinates, fit and χ².
  struct Refined {
    int link;
    double r2, chi2;
    Vec3 point, force;
    int surface;
    double t, theta;
  };
  std::vector<Refined> refined;
  // The grid sorted by link: link k's points are [link_begin[k], link_begin[k + 1]).
  std::array<size_t, kMaxDof + 2> link_begin{};
  // The grid's push directions d = −n_L and moment arms c = p_L × d, one array per coordinate,
  // for the grid kernel (normalFits).
  std::array<std::vector<double>, 6> grid_dc;
  // Per link, the products of the normal push's residual (normalResidual), from prepare().
  std::array<LinkProducts, kMaxDof + 1> products;
  // The normal push's squared residual at every point of links normal_from.. (normalFits).
  std::vector<double> normal_r2;
  int normal_from = kMaxDof + 1;
  // The posterior mean's candidates (at most kPosterior) and their spread.
  static constexpr size_t kPosterior = 32;
  std::vector<std::pair<double, size_t>> posterior;
  double spread_point_m = 0.0;

  // Several samples of one event, for the event-wide fit: each sample's link frames and
  // Jacobians, and its torque.
  struct Frame {
    std::array<PointJacobian, kMaxDof + 1> Jv, Jw;
    std::array<Vec3, kMaxDof + 1> x;
    std::array<Eigen::Matrix3d, kMaxDof + 1> R;
    JointVector tau;
    double tau2 = 0.0;
  };
  std::vector<Frame> frames;

  void prepareFrames(const std::vector<JointVector>& qs, const std::vector<JointVector>& taus);

  // The event-wide objective of a surface point (p_L, n_L) of link k as it is at frame `ref`:
  // the point and the force direction fixed in the world (a static obstacle the link moves
  // against), the best force per frame (normal, or in the cone; with the force prior's ridge),
  // the mean relative squared residual (and ridge‖F‖²); with `chi2`, also the mean over frames
  // of Σ_j (r_j / σ_j)², the link choice's (no prior term, as chi2()).
  // (Measured: the point fixed on the link instead, or the better of the two, fits worse.)
  double fitEvent(int k, const Vec3& p_L, const Vec3& n_L, size_t ref,
                  double* chi2 = nullptr) const {
    const size_t kk = static_cast<size_t>(k);
    const Frame& r0 = frames[ref];
    const Vec3 p_W = r0.x[kk] + r0.R[kk] * p_L;
    const Vec3 d_W = -(r0.R[kk] * n_L);
    double sum = 0.0, chi2_sum = 0.0;
    for (const Frame& fr : frames) {
      const Vec3 r = p_W - fr.x[kk];
      Eigen::Matrix3d skew;
      skew << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
      const PointJacobian Jp = fr.Jv[kk] - skew * fr.Jw[kk];  // τ = Jpᵀ F
      Vec3 F = Vec3::Zero();
      if (o.surface.friction > 0.0) {
        // A force in the friction cone about d_W: least squares over F ∈ R³, then into the
        // cone (as fit() does for one sample).
        const Eigen::Matrix3d A =
            Jp * Jp.transpose() + (1e-9 + ridge) * Eigen::Matrix3d::Identity();
        F = A.inverse() * (Jp * fr.tau);
        intoCone(F, d_W, o.surface.friction);
      } else {
        const JointVector g = Jp.transpose() * d_W;
        const double gg = g.squaredNorm(), gt = g.dot(fr.tau);
        if (gg >= 1e-12 && gt > 0.0) F = (gt / (gg + ridge)) * d_W;
      }
      const JointVector res = fr.tau - Jp.transpose() * F;
      sum += std::min(1.0, (res.squaredNorm() + ridge * F.squaredNorm()) / fr.tau2);
      if (chi2) chi2_sum += chi2Of(res, &fr.tau);
    }
    const double count = static_cast<double>(frames.size());
    if (chi2) *chi2 = chi2_sum / count;
    return sum / count;
  }

  // joint_noise_nm no lower than min_joint_noise_nm, and the force prior in its units.
  void floorNoise() {
    if (o.noise.min_joint_nm > 0.0 && o.noise.joint_nm.size() > 0)
      o.noise.joint_nm = o.noise.joint_nm.cwiseMax(o.noise.min_joint_nm);
    if (o.surface.force_scale_n <= 0.0) return;
    const double sigma = o.noise.joint_nm.size() == model.dof()
                             ? std::sqrt(o.noise.joint_nm.squaredNorm() / model.dof())
                             : 0.5 * o.link_choice.distal_floor_nm;
    inv_force2 = 1.0 / (o.surface.force_scale_n * o.surface.force_scale_n);
    ridge = sigma * sigma * inv_force2;
  }
  // ‖τ − J(p)ᵀF‖ / ‖τ‖ from a fit's objective r2, which carries the prior's ridge‖F‖².
  double residualOf(double r2, const Vec3& F) const {
    return std::sqrt(std::max(0.0, r2 - ridge * F.squaredNorm()) / tau2);
  }

  Impl(const RobotModel& m, const LocalizerOptions& opt);

  void prepare(const JointVector& q, const JointVector& tau_ext);

  // |τ_ext,j| above this says the contact is on link j or a more distal one: distal_floor_nm,
  // or three times the joint's noise where that is known and larger.
  double distalFloor(int j) const {
    return o.noise.joint_nm.size() == model.dof()
               ? std::max(o.link_choice.distal_floor_nm, 3.0 * o.noise.joint_nm[j - 1])
               : o.link_choice.distal_floor_nm;
  }

  // Joints distal to the contact feel nothing: the most distal joint that clearly feels the
  // force bounds the contact's link from below.
  int firstLink(const JointVector& tau_ext) const {
    for (int j = model.dof(); j >= 1; --j)
      if (std::abs(tau_ext[j - 1]) > distalFloor(j)) return j;
    return 1;
  }

  // Every grid point of links first_link.. (within warm_radius_m of `around` when given) with
  // its residual into `scored`. With friction, the normal push screens the grid and each link's
  // best get the cone's fit.
  void searchGrid(int first_link, const Vec3* around);

  // The grid search, warm-started around the previous estimate when it holds one; false when
  // no grid point is left.
  bool search(int first_link, const ContactEstimate* previous);

  // The seeds to refine: the best kSeedsPerLink of every link, so that a narrow valley on the
  // right link is not crowded out by a broad one on another (one pass, no sort of the grid); a
  // link's best point unless the link is out of the running, its next ones only where the
  // link is a contender.
  void chooseSeeds();

  // A compass search on the seed's capsule from start_step down to min_step, then its fit and χ².
  void refine(Refined& r, double start_step, double min_step);

  // Coarse: every seed to refine_step_m; then each link's best down to a twentieth of it;
  // `refined` sorted by residual.
  void refineSeeds();

  // The chosen candidate (refined.front() after Occam's rule) as the estimate: its point, force
  // and residual, moved to the posterior mean of its link's points where that is on.
  void fillFromBest(ContactEstimate& e);

  // The RMS distance from the reported point of the posterior over every link: the chosen
  // link's points (their spread `within`, about their mean, the point) and each other link's
  // best fit, weighted by the link probabilities (ContactEstimate::link_probability, filled
  // before). Where the torques leave the link in doubt, the point is as vague as the links'
  // points are apart.
  double spreadOverLinks(const ContactEstimate& e, double within) const;

  // Ambiguous when the first alternative fits about as well as the estimate.
  void markAmbiguous(ContactEstimate& e) const;

  // Σ_j (r_j / σ_j)² of the residual r = τ − J(p)ᵀF of a force F at p_W on link k: the fit in
  // units of the estimate's noise. For choosing between links (`for_link_choice`) each joint's
  // noise also carries the in-contact error (relative_noise, chi2Of); otherwise (the point on a
  // link) the force prior's ‖F‖² / σ_F² is added. The link choice keeps the χ² its tolerance
  // and temperature were chosen with: the prior reaches it only through the fitted force.
  double chi2(int k, const Vec3& p_W, const Vec3& F, bool for_link_choice) {
    dyn.pointJacobianWorld(k, p_W, Jp);
    residual.noalias() = tau - Jp.transpose() * F;
    return for_link_choice ? chi2Of(residual, &tau)
                           : chi2Of(residual, nullptr) + inv_force2 * F.squaredNorm();
  }
  // Σ_j r_j² / (σ_j² + (ε τ_j)²): the noise of joint j, σ_j, and, with `tau_of` (the torque
  // the fit explains), an error relative to the torque the joint carries, ε = relative_noise
  // (a contact's torque comes with an error in proportion: sensor gains, the model's inertia).
  double chi2Of(const JointVector& r, const JointVector* tau_of) const {
    const double eps2 = tau_of ? o.noise.relative * o.noise.relative : 0.0;
    const bool known = o.noise.joint_nm.size() == r.size();
    const double sigma = std::max(1e-6, 0.5 * o.link_choice.distal_floor_nm);
    double sum = 0.0;
    for (int j = 0; j < r.size(); ++j) {
      const double s = known ? o.noise.joint_nm[j] : sigma;
      const double t = tau_of ? (*tau_of)[j] : 0.0;
      sum += r[j] * r[j] / (s * s + eps2 * t * t);
    }
    return sum;
  }

  // Squared residual of the best normal force at a surface point (normal forces only), from
  // link-frame quantities: the hot loop of the grid search. With d = −n_L and c = p_L × d, the
  // torque of a unit push is g = A d + B c, so ‖g‖² and gᵀτ come from the 3 × 3 products.
  double fitNormal(int k, const Vec3& n_L, const Vec3& c_L) const {
    return normalResidual(products[static_cast<size_t>(k)], tau2, ridge, -n_L.x(), -n_L.y(),
                          -n_L.z(), c_L.x(), c_L.y(), c_L.z());
  }
  // fitNormal at every grid point of links first_link.., into normal_r2.
  void normalFits(int first_link);
  double fitAt(int k, const Vec3& p_L, const Vec3& n_L) const {
    return fitAt(k, p_L, n_L, o.surface.friction);
  }
  double fitAt(int k, const Vec3& p_L, const Vec3& n_L, double mu) const {
    if (mu <= 0.0) return fitNormal(k, n_L, p_L.cross(-n_L));
    Vec3 F_L;
    return fitLink(k, p_L, n_L, F_L, mu);
  }

  // With a cone, the normal push screens the grid (a few flops a point): link k's bucket of
  // (normal residual, grid index) is cut to its kScreen best, each rescored with the cone of
  // coefficient mu (residuals in N·m², as fitAt).
  static constexpr size_t kScreen = 16;
  void coneOfBest(int k, double mu);
  // fitAt at the grid points b[..].second of link k with coefficient mu: values into
  // b[..].first, and with `forces` (b.size() of them) each fit's force, link frame; four
  // points at a time by the cone's kernel where it applies.
  void fitGridPoints(int k, double mu, std::vector<std::pair<double, size_t>>& b, Vec3* forces);
  std::vector<double> select_scratch;  // keepSmallest's
  std::vector<Vec3> posterior_forces;

  // Squared residual of the best force at the surface point (p_L, n_L) of link k, in the link
  // frame; F_L out. A link-frame force F_L at p_L gives τ = G F_L, G = A + B [p_L]×, so
  // GᵀG and Gᵀτ are 3 × 3 and 3 × 1 whatever the number of joints.
  double fitLink(int k, const Vec3& p_L, const Vec3& n_L, Vec3& F_L, double mu) const {
    const size_t kk = static_cast<size_t>(k);
    const Vec3 d = -n_L;  // pushing into the surface
    if (mu <= 0.0) {
      // Normal force only: τ = f g, g = G d, f ≥ 0: one-dimensional least squares.
      const Vec3 c = p_L.cross(d);
      const double gg = d.dot(AA[kk] * d) + 2.0 * d.dot(AB[kk] * c) + c.dot(BB[kk] * c);
      const double gt = d.dot(At[kk]) + c.dot(Bt[kk]);
      if (gg < 1e-12 || gt <= 0.0) {
        F_L.setZero();
        return tau2;
      }
      const double f = gt / (gg + ridge);
      F_L = f * d;
      return std::max(0.0, tau2 - f * gt);
    }
    if (o.surface.tangential_penalty <= 0.0)
      return coneResidual(products[kk], tau2, ridge, mu, p_L.x(), p_L.y(), p_L.z(), d.x(), d.y(),
                          d.z(), F_L.x(), F_L.y(), F_L.z());
    // With a penalty on the tangential force: least squares over F ∈ R³ with it, then into the
    // cone.
    Eigen::Matrix3d P;  // [p_L]×
    P << 0, -p_L.z(), p_L.y(), p_L.z(), 0, -p_L.x(), -p_L.y(), p_L.x(), 0;
    const Eigen::Matrix3d ABP = AB[kk] * P;
    const Eigen::Matrix3d GG0 = AA[kk] + ABP + ABP.transpose() - P * BB[kk] * P;
    const Vec3 Gt = At[kk] - P * Bt[kk];
    Eigen::Matrix3d GG = GG0;
    GG.diagonal().array() += 1e-9 + ridge;
    GG += o.surface.tangential_penalty * (GG.trace() / 3.0) *
          (Eigen::Matrix3d::Identity() - d * d.transpose());
    F_L = GG.inverse() * Gt;
    if (!intoCone(F_L, d, mu)) return tau2;
    // ‖τ − G F‖² = τᵀτ − 2 Fᵀ Gᵀτ + Fᵀ GᵀG F (GᵀG without the regularisation and penalty),
    // and the prior's ridge‖F‖².
    return std::max(0.0, tau2 - 2.0 * F_L.dot(Gt) + F_L.dot(GG0 * F_L)) + ridge * F_L.squaredNorm();
  }

  // χ² of a link-frame force F_L at p_L of link k: the residual τ − A F_L − B (p_L × F_L).
  double chi2Link(int k, const Vec3& p_L, const Vec3& F_L) {
    const size_t kk = static_cast<size_t>(k);
    residual.noalias() = tau - A[kk] * F_L - B[kk] * p_L.cross(F_L);
    return chi2Of(residual, nullptr) + inv_force2 * F_L.squaredNorm();
  }

  // Where the torques fit a family of points about equally (a link with few joints proximal to
  // it), the family's middle is nearer the contact on average than any one member: the mean of
  // link k's grid points and of the refined best `best_L` (its χ² `chi2_best`), each weighted by
  // exp(−(χ² − χ²_min) / 2T), T = o.posterior_temperature. The normal push screens the link's
  // points, its kPosterior best get the cone's fit. Link frame.
  // Also the posterior's spread, the RMS distance of its points from their mean, into
  // spread_point_m.
  bool posteriorMean(int k, const Vec3& best_L, double chi2_best, Vec3& mean_L);

  // The surface point of link k nearest p_L (link frame), with its outward normal; false when
  // p_L lies on every capsule's axis.
  bool nearestSurface(int k, const Vec3& p_L, Vec3& s_L, Vec3& n_L) const {
    double best = std::numeric_limits<double>::infinity();
    for (const CapsuleSurface& c : surfaces) {
      if (c.link != k) continue;
      const Vec3 d = p_L - sim::closestOnSegment(c.a, c.a + c.length * c.axis, p_L);
      if (d.norm() < 1e-6) continue;
      const double gap = std::abs(d.norm() - c.radius);
      if (gap < best) {
        best = gap;
        n_L = d.normalized();
        s_L = p_L + (c.radius - d.norm()) * n_L;
      }
    }
    return std::isfinite(best);
  }

  // fitLink with the point and force in the base frame.
  double fit(int k, const Vec3& p_L, const Vec3& n_L, Vec3& F, Vec3& p_W) const {
    const size_t kk = static_cast<size_t>(k);
    Vec3 F_L;
    const double r2 = fitLink(k, p_L, n_L, F_L, o.surface.friction);
    p_W = x[kk] + R[kk] * p_L;
    F = R[kk] * F_L;
    return r2;
  }
};

}  // namespace proprio
