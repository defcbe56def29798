// The surface localizer's public API: estimates, link fits, the event-wide fit.
#include "localization/options.h"
#include "localization/surface_impl.h"

namespace proprio {
SurfaceLocalizer::SurfaceLocalizer(const RobotModel& model, const LocalizerOptions& options)
    : impl_(std::make_unique<Impl>(model, options)) {}
SurfaceLocalizer::~SurfaceLocalizer() = default;
size_t SurfaceLocalizer::candidateCount() const { return impl_->grid.size(); }
bool SurfaceLocalizer::setJointNoise(const JointVector& sigma_nm) {
  Impl& m = *impl_;
  if (sigma_nm.size() != m.model.dof() ||
      localization::badJointNoise(sigma_nm, m.o.noise.min_joint_nm) >= 0)
    return false;
  m.o.noise.joint_nm = sigma_nm;
  m.floorNoise();
  return true;
}

void SurfaceLocalizer::linkFits(const JointVector& q, const JointVector& tau_ext, double* residual,
                                double* s, double friction) {
  Impl& m = *impl_;
  const int n = m.model.dof();
  std::fill(residual, residual + n, 1.0);
  std::fill(s, s + n, 0.0);
  if (unusable(q, tau_ext, n, m.o)) return;
  m.prepare(q, tau_ext);
  std::array<int, kMaxDof + 1> best;
  best.fill(-1);
  for (auto& b : m.buckets) b.clear();
  m.normalFits(1);
  for (size_t i = 0; i < m.grid.size(); ++i) {
    const GridPoint& g = m.grid[i];
    const int k = m.surfaces[static_cast<size_t>(g.surface)].link;
    const double r2 = m.normal_r2[i], r = r2 / m.tau2;
    if (friction > 0.0) m.buckets[static_cast<size_t>(k)].emplace_back(r2, i);
    if (r < residual[k - 1]) {
      residual[k - 1] = r;
      best[static_cast<size_t>(k)] = static_cast<int>(i);
    }
  }
  if (friction > 0.0)
    for (int k = 1; k <= n; ++k) {
      m.coneOfBest(k, friction);
      for (const auto& [r2, i] : m.buckets[static_cast<size_t>(k)])
        if (r2 / m.tau2 < residual[k - 1]) {
          residual[k - 1] = r2 / m.tau2;
          best[static_cast<size_t>(k)] = static_cast<int>(i);
        }
    }
  for (int k = 1; k <= n; ++k) {
    const int i = best[static_cast<size_t>(k)];
    if (i < 0) continue;
    const Vec3 p_W = m.x[static_cast<size_t>(k)] +
                     m.R[static_cast<size_t>(k)] * m.grid[static_cast<size_t>(i)].p_L;
    s[k - 1] = m.skel.sOfPoint(m.dyn, k, p_W);
  }
}

ContactEstimate SurfaceLocalizer::estimate(const JointVector& q, const JointVector& tau_ext,
                                           const ContactEstimate* previous) {
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  ContactEstimate e;
  if (!unusable(q, tau_ext, m.model.dof(), m.o)) {
    m.prepare(q, tau_ext);
    if (m.search(m.firstLink(tau_ext), previous)) {
      m.chooseSeeds();
      m.refineSeeds();
      if (!m.refined.empty()) {
        linkPosterior(m.refined, m.o.link_choice.temperature, e.link_probability);
        e.link_set_mass = m.o.link_choice.link_set_mass;
        occamFirst(m.refined, m.o.link_choice.tolerance,
                   [](const Impl::Refined& r) { return r.r2; });
        m.fillFromBest(e);
      }
    }
  }
  e.us = microsSince(t0);
  return e;
}

ContactEstimate SurfaceLocalizer::estimateEvent(const std::vector<JointVector>& qs,
                                                const std::vector<JointVector>& taus, size_t peak) {
  const auto t0 = Clock::now();
  Impl& m = *impl_;
  ContactEstimate e;
  if (qs.empty() || qs.size() != taus.size() || peak >= qs.size() ||
      unusable(qs[peak], taus[peak], m.model.dof(), m.o)) {
    e.us = microsSince(t0);
    return e;
  }
  // Frames above the noise floor only; the peak is the reference.
  std::vector<JointVector> q_used, tau_used;
  size_t ref = 0;
  for (size_t f = 0; f < qs.size(); ++f) {
    if (unusable(qs[f], taus[f], m.model.dof(), m.o)) continue;
    if (f == peak) ref = q_used.size();
    q_used.push_back(qs[f]);
    tau_used.push_back(taus[f]);
  }
  m.prepareFrames(q_used, tau_used);
  const int n = m.model.dof();
  // The distal bound from the peak (the strongest sample; over every sample, the noise of weak
  // ones pushes it too far out).
  const int first_link = m.firstLink(taus[peak]);
  std::vector<std::pair<double, size_t>> scored;
  for (size_t i = 0; i < m.grid.size(); ++i) {
    const GridPoint& g = m.grid[i];
    const int k = m.surfaces[static_cast<size_t>(g.surface)].link;
    if (k < first_link) continue;
    scored.emplace_back(m.fitEvent(k, g.p_L, g.n_L, ref), i);
  }
  if (scored.empty()) {
    e.us = microsSince(t0);
    return e;
  }
  std::sort(scored.begin(), scored.end());
  struct Refined {
    int link;
    double v;
    double t, theta;
    int surface;
    double chi2;
  };
  std::vector<Refined> refined;
  std::vector<size_t> per_link(static_cast<size_t>(n + 1), 0);
  for (const auto& [v0, i] : scored) {
    const GridPoint& g = m.grid[i];
    const CapsuleSurface& surf = m.surfaces[static_cast<size_t>(g.surface)];
    if (per_link[static_cast<size_t>(surf.link)]++ >= 2) continue;
    double t = g.t, theta = g.theta, v = v0;
    compassSearch(surf, 0.5 * m.o.surface.grid_spacing_m, 0.25 * m.o.surface.refine_step_m,
                  eachPoint([&](const Vec3& p_L, const Vec3& n_L) {
                    return m.fitEvent(surf.link, p_L, n_L, ref);
                  }),
                  t, theta, v);
    Vec3 p_L, n_L;
    surf.at(t, theta, p_L, n_L);
    double chi2 = 0.0;
    m.fitEvent(surf.link, p_L, n_L, ref, &chi2);
    refined.push_back({surf.link, v, t, theta, g.surface, chi2});
  }
  std::sort(refined.begin(), refined.end(),
            [](const Refined& a, const Refined& b) { return a.v < b.v; });
  // Occam's rule as for one sample, on the mean χ² per frame.
  linkPosterior(refined, m.o.link_choice.temperature, e.link_probability);
  e.link_set_mass = m.o.link_choice.link_set_mass;
  occamFirst(refined, m.o.link_choice.tolerance, [](const Refined& r) { return r.v; });
  // The answer at the peak frame: its point, and the force fitted there.
  const Refined& best = refined.front();
  const CapsuleSurface& surf = m.surfaces[static_cast<size_t>(best.surface)];
  Vec3 p_L, n_L, F, p_W;
  surf.at(best.t, best.theta, p_L, n_L);
  m.prepare(qs[peak], taus[peak]);
  const double r2 = m.fit(best.link, p_L, n_L, F, p_W);
  e.valid = true;
  e.link = best.link;
  e.point = p_W;
  e.force = F;
  e.residual = m.residualOf(r2, F);
  e.objective = std::sqrt(best.v);
  e.s = m.skel.sOfPoint(m.dyn, best.link, p_W);
  for (size_t i = 1; i < refined.size() && e.alternatives.size() < CandidateList::kCapacity; ++i) {
    const Refined& r = refined[i];
    Vec3 pl, nl;
    m.surfaces[static_cast<size_t>(r.surface)].at(r.t, r.theta, pl, nl);
    const Vec3 pw = m.x[static_cast<size_t>(r.link)] + m.R[static_cast<size_t>(r.link)] * pl;
    if (r.link == best.link && (pw - p_W).norm() < 0.1) continue;
    e.alternatives.push_back({r.link, pw, std::sqrt(r.v)});
  }
  m.markAmbiguous(e);
  e.us = microsSince(t0);
  return e;
}

}  // namespace proprio
