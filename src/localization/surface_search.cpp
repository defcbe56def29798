// The surface localizer's search: its construction (capsules, grid), each estimate's
// preparation, the grid search and the refinement of its seeds.
#include "localization/surface_impl.h"

namespace proprio {
void SurfaceLocalizer::Impl::prepareFrames(const std::vector<JointVector>& qs,
                                           const std::vector<JointVector>& taus) {
  frames.resize(qs.size());
  for (size_t f = 0; f < qs.size(); ++f) {
    prepare(qs[f], taus[f]);
    Frame& fr = frames[f];
    fr.Jv = Jv;
    fr.Jw = Jw;
    fr.x = x;
    fr.R = R;
    fr.tau = tau;
    fr.tau2 = tau2;
  }
}

namespace localization {

void buildSurfaceGrid(const RobotModel& m, double spacing_m, std::vector<CapsuleSurface>& surfaces,
                      std::vector<GridPoint>& grid) {
  surfaces.clear();
  grid.clear();
  const auto caps = sim::robotCapsules(m);
  for (const auto& c : caps) {
    if (c.link < 1) continue;
    CapsuleSurface s;
    s.link = c.link;
    s.a = c.a_L;
    const Vec3 ab = c.b_L - c.a_L;
    s.length = ab.norm();
    s.axis = s.length > 1e-9 ? Vec3(ab / s.length) : Vec3::UnitZ();
    lineFrame(s.axis, s.e1, s.e2);
    s.radius = c.radius;
    surfaces.push_back(s);
  }
  // A grid over each capsule, without the points buried in another capsule of the same link.
  const double h = spacing_m;
  for (size_t i = 0; i < surfaces.size(); ++i) {
    const CapsuleSurface& s = surfaces[i];
    const double span = s.length + 2.0 * s.radius;
    const int nt = std::max(3, static_cast<int>(std::ceil(span / h)) + 1);
    const int nth = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * s.radius / h)));
    for (int it = 0; it < nt; ++it) {
      const double t = -s.radius + span * it / (nt - 1);
      for (int ith = 0; ith < nth; ++ith) {
        const double theta = 2.0 * M_PI * ith / nth;
        GridPoint g{static_cast<int>(i), t, theta, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
        s.at(t, theta, g.p_L, g.n_L);
        g.c_L = g.p_L.cross(-g.n_L);
        bool buried = false;
        for (size_t j = 0; j < surfaces.size() && !buried; ++j) {
          const CapsuleSurface& o2 = surfaces[j];
          if (j == i || o2.link != s.link) continue;
          const Vec3 on = sim::closestOnSegment(o2.a, o2.a + o2.length * o2.axis, g.p_L);
          buried = (g.p_L - on).norm() < o2.radius - 1e-3;
        }
        if (!buried) grid.push_back(g);
      }
    }
  }
}

}  // namespace localization

SurfaceLocalizer::Impl::Impl(const RobotModel& m, const LocalizerOptions& opt)
    : model(m), o(opt), dyn(m), skel(m) {
  checkOptions(opt, m.dof());
  floorNoise();
  buildSurfaceGrid(m, o.surface.grid_spacing_m, surfaces, grid);
  const auto link_of = [&](const GridPoint& g) {
    return surfaces[static_cast<size_t>(g.surface)].link;
  };
  std::stable_sort(grid.begin(), grid.end(),
                   [&](const GridPoint& a, const GridPoint& b) { return link_of(a) < link_of(b); });
  link_begin.fill(grid.size());
  for (size_t i = grid.size(); i-- > 0;) link_begin[static_cast<size_t>(link_of(grid[i]))] = i;
  for (size_t k = kMaxDof; k-- > 0;) link_begin[k] = std::min(link_begin[k], link_begin[k + 1]);
  for (auto& a : grid_dc) a.resize(grid.size());
  for (size_t i = 0; i < grid.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      grid_dc[static_cast<size_t>(c)][i] = -grid[i].n_L[c];
      grid_dc[static_cast<size_t>(c) + 3][i] = grid[i].c_L[c];
    }
  normal_r2.assign(grid.size(), 0.0);
  select_scratch.reserve(grid.size());
  posterior_forces.resize(kPosterior);
  scored.reserve(grid.size());
  for (auto& b : buckets) b.reserve(grid.size());
  seeds.reserve(3 * (kMaxDof + 1));
  refined.reserve(3 * (kMaxDof + 1));
  posterior.reserve(grid.size());
}

void SurfaceLocalizer::Impl::prepare(const JointVector& q, const JointVector& tau_ext) {
  dyn.updateKinematics(q);
  tau = tau_ext;
  tau2 = tau.squaredNorm();
  for (int k = 1; k <= model.dof(); ++k) {
    const size_t kk = static_cast<size_t>(k);
    dyn.linkJacobians(k, Jv[kk], Jw[kk]);
    x[kk] = dyn.linkPosition(k);
    R[kk] = dyn.linkRotation(k);
    A[kk] = Jv[kk].transpose() * R[kk];
    B[kk] = Jw[kk].transpose() * R[kk];
    AA[kk] = A[kk].transpose() * A[kk];
    AB[kk] = A[kk].transpose() * B[kk];
    BB[kk] = B[kk].transpose() * B[kk];
    At[kk] = A[kk].transpose() * tau;
    Bt[kk] = B[kk].transpose() * tau;
    LinkProducts& f = products[kk];
    packSkewGramParts(AA[kk], AB[kk], BB[kk], f);
    for (int c = 0; c < 3; ++c) {
      f.at[c] = At[kk][c];
      f.bt[c] = Bt[kk][c];
    }
  }
  normal_from = kMaxDof + 1;
}

void SurfaceLocalizer::Impl::normalFits(int first_link) {
  for (int k = first_link; k <= model.dof(); ++k)
    normalResiduals(products[static_cast<size_t>(k)], tau2, ridge, grid_dc,
                    link_begin[static_cast<size_t>(k)], link_begin[static_cast<size_t>(k) + 1],
                    normal_r2.data());
  normal_from = first_link;
}

void SurfaceLocalizer::Impl::searchGrid(int first_link, const Vec3* around) {
  scored.clear();
  for (auto& b : buckets) b.clear();
  if (normal_from > first_link) normalFits(first_link);
  const double radius2 = o.surface.warm_radius_m * o.surface.warm_radius_m;
  for (int k = first_link; k <= model.dof(); ++k) {
    const size_t kk = static_cast<size_t>(k);
    auto& out = o.surface.friction <= 0.0 ? scored : buckets[kk];
    if (!around && o.surface.friction > 0.0) {  // only the bucket's best are used
      appendSmallest(normal_r2.data(), link_begin[kk], link_begin[kk + 1], kScreen, out,
                     select_scratch);
      continue;
    }
    for (size_t i = link_begin[kk]; i < link_begin[kk + 1]; ++i) {
      if (around && (x[kk] + R[kk] * grid[i].p_L - *around).squaredNorm() > radius2) continue;
      out.emplace_back(normal_r2[i], i);
    }
  }
  if (o.surface.friction <= 0.0) return;
  for (int k = first_link; k <= model.dof(); ++k) {
    coneOfBest(k, o.surface.friction);
    const auto& b = buckets[static_cast<size_t>(k)];
    scored.insert(scored.end(), b.begin(), b.end());
  }
}

bool SurfaceLocalizer::Impl::search(int first_link, const ContactEstimate* previous) {
  bool warm = previous && previous->valid;
  if (warm) {
    searchGrid(first_link, &previous->point);
    double r2 = 1e300;
    for (const auto& [v, i] : scored) r2 = std::min(r2, v);
    // The contact moved or changed: search everywhere.
    if (scored.empty() || std::sqrt(r2 / tau2) > 2.0 * previous->residual + 0.05) warm = false;
  }
  if (!warm) searchGrid(first_link, nullptr);
  return !scored.empty();
}

void SurfaceLocalizer::Impl::chooseSeeds() {
  constexpr size_t kSeedsPerLink = 3;
  std::array<std::array<std::pair<double, size_t>, kSeedsPerLink>, kMaxDof + 1> best_of;
  for (auto& b : best_of) b.fill({std::numeric_limits<double>::infinity(), 0});
  for (const auto& c : scored) {
    auto& b =
        best_of[static_cast<size_t>(surfaces[static_cast<size_t>(grid[c.second].surface)].link)];
    if (c < b.back()) {
      b.back() = c;
      std::sort(b.begin(), b.end());
    }
  }
  double grid_best = std::numeric_limits<double>::infinity();
  for (const auto& b : best_of) grid_best = std::min(grid_best, b.front().first);
  const double contender = 4.0 * grid_best + 0.02 * tau2;
  const double hopeless = 16.0 * grid_best + 0.1 * tau2;
  seeds.clear();
  for (int k = 1; k <= model.dof(); ++k)
    for (size_t q = 0; q < kSeedsPerLink; ++q) {
      const auto& [r2, i] = best_of[static_cast<size_t>(k)][q];
      if (!std::isfinite(r2) || r2 > (q > 0 ? contender : hopeless)) continue;
      seeds.push_back(i);
    }
}

void SurfaceLocalizer::Impl::refine(Refined& r, double start_step, double min_step) {
  const CapsuleSurface& surf = surfaces[static_cast<size_t>(r.surface)];
  const double mu = o.surface.friction;
  if (mu > 0.0 && o.surface.tangential_penalty <= 0.0)
    compassSearch(
        surf, start_step, min_step,
        [&](const FourPoints& x, double(&v)[4]) {
          double F[3][4];
          coneResiduals4(products[static_cast<size_t>(surf.link)], tau2, ridge, mu, x, v, F);
        },
        r.t, r.theta, r.r2);
  else
    compassSearch(surf, start_step, min_step, eachPoint([&](const Vec3& p_L, const Vec3& n_L) {
                    return fitAt(surf.link, p_L, n_L);
                  }),
                  r.t, r.theta, r.r2);
  Vec3 p_L, n_L;
  surf.at(r.t, r.theta, p_L, n_L);
  r.r2 = fit(r.link, p_L, n_L, r.force, r.point);
  r.chi2 = chi2(r.link, r.point, r.force, true);
}

void SurfaceLocalizer::Impl::refineSeeds() {
  refined.clear();
  for (size_t seed : seeds) {
    const GridPoint& g = grid[seed];
    const int k = surfaces[static_cast<size_t>(g.surface)].link;
    Refined r{k, fitAt(k, g.p_L, g.n_L), 0.0, Vec3::Zero(), Vec3::Zero(), g.surface, g.t, g.theta};
    refine(r, 0.5 * o.surface.grid_spacing_m, o.surface.refine_step_m);
    refined.push_back(r);
  }
  for (int k = 1; k <= model.dof(); ++k) {
    Refined* best_k = nullptr;
    for (Refined& r : refined)
      if (r.link == k && (!best_k || r.r2 < best_k->r2)) best_k = &r;
    if (best_k) refine(*best_k, o.surface.refine_step_m, 0.05 * o.surface.refine_step_m);
  }
  std::sort(refined.begin(), refined.end(),
            [](const Refined& a, const Refined& b) { return a.r2 < b.r2; });
}

}  // namespace proprio
