// The surface localizer's link choice and posterior: the best fit filled in, the spread over
// links, ambiguity, the friction cone of the best, the posterior mean.
#include "localization/surface_impl.h"

namespace proprio {
void SurfaceLocalizer::Impl::fillFromBest(ContactEstimate& e) {
  const Refined& best = refined.front();
  e.valid = true;
  e.link = best.link;
  e.point = best.point;
  e.force = best.force;
  e.residual = residualOf(best.r2, best.force);
  e.objective = e.residual;  // the best fit's, also when the posterior mean moves the point
  Vec3 best_L, mean_L, s_L, n_L;
  surfaces[static_cast<size_t>(best.surface)].at(best.t, best.theta, best_L, n_L);
  // The mean moved onto the surface, unless no push fits there (the mean of points around a
  // capsule can land on its far side): then the best fit stays.
  Vec3 F_mean, p_mean;
  if (o.surface.posterior_temperature > 0.0 &&
      posteriorMean(best.link, best_L, chi2(best.link, best.point, best.force, false), mean_L) &&
      nearestSurface(best.link, mean_L, s_L, n_L)) {
    const double r2 = fit(best.link, s_L, n_L, F_mean, p_mean);
    if (r2 < tau2 && F_mean.squaredNorm() > 0.0) {
      e.force = F_mean;
      e.point = p_mean;
      e.residual = residualOf(r2, F_mean);
    }
    e.point_sd_m = spreadOverLinks(e, spread_point_m);
  }
  e.s = skel.sOfPoint(dyn, best.link, e.point);
  for (size_t i = 1; i < refined.size() && e.alternatives.size() < CandidateList::kCapacity; ++i) {
    const Refined& r = refined[i];
    if (r.link == best.link && (r.point - best.point).norm() < 0.1) continue;
    bool repeated = false;  // seeds that converged to one point
    for (const auto& a : e.alternatives) repeated = repeated || (a.point - r.point).norm() < 0.02;
    if (repeated) continue;
    e.alternatives.push_back({r.link, r.point, residualOf(r.r2, r.force)});
  }
  markAmbiguous(e);
  // Too few joints proximal to the contact: link k gives k equations, the point on the surface
  // and the force have 3 unknowns (5 with friction); with no more equations than that, other
  // points fit as well or equally.
  const int unknowns = o.surface.friction > 0.0 ? 5 : 3;
  if (best.link <= unknowns) e.ambiguous = true;
}

double SurfaceLocalizer::Impl::spreadOverLinks(const ContactEstimate& e, double within) const {
  double var = 0.0, total = 0.0;
  for (int k = 1; k <= model.dof(); ++k) {
    const double p = e.link_probability[static_cast<size_t>(k - 1)];
    if (!(p > 0.0)) continue;
    if (k == e.link) {
      var += p * within * within;
      total += p;
      continue;
    }
    const Refined* best_k = nullptr;
    for (const Refined& r : refined)
      if (r.link == k && (!best_k || r.chi2 < best_k->chi2)) best_k = &r;
    if (!best_k) continue;
    var += p * (best_k->point - e.point).squaredNorm();
    total += p;
  }
  return total > 0.0 ? std::sqrt(var / total) : within;
}

void SurfaceLocalizer::Impl::markAmbiguous(ContactEstimate& e) const {
  if (!e.alternatives.empty())
    e.ambiguous = e.alternatives.front().residual <= o.ambiguity_ratio * e.objective + 0.02;
}

void SurfaceLocalizer::Impl::coneOfBest(int k, double mu) {
  auto& b = buckets[static_cast<size_t>(k)];
  keepSmallest(b, kScreen, select_scratch);
  fitGridPoints(k, mu, b, nullptr);
}

void SurfaceLocalizer::Impl::fitGridPoints(int k, double mu,
                                           std::vector<std::pair<double, size_t>>& b,
                                           Vec3* forces) {
  if (mu <= 0.0 || o.surface.tangential_penalty > 0.0) {
    for (size_t j = 0; j < b.size(); ++j) {
      const GridPoint& g = grid[b[j].second];
      b[j].first = forces ? fitLink(k, g.p_L, g.n_L, forces[j], mu) : fitAt(k, g.p_L, g.n_L, mu);
    }
    return;
  }
  for (size_t j0 = 0; j0 < b.size(); j0 += 4) {
    FourPoints x;
    for (size_t l = 0; l < 4; ++l) {
      const GridPoint& g = grid[b[std::min(j0 + l, b.size() - 1)].second];
      x.use[l] = j0 + l < b.size();
      for (int c = 0; c < 3; ++c) {
        x.p[c][l] = g.p_L[c];
        x.n[c][l] = g.n_L[c];
      }
    }
    double v[4], F[3][4];
    coneResiduals4(products[static_cast<size_t>(k)], tau2, ridge, mu, x, v, F);
    for (size_t l = 0; l < 4 && j0 + l < b.size(); ++l) {
      b[j0 + l].first = v[l];
      if (forces) forces[j0 + l] = Vec3(F[0][l], F[1][l], F[2][l]);
    }
  }
}

bool SurfaceLocalizer::Impl::posteriorMean(int k, const Vec3& best_L, double chi2_best,
                                           Vec3& mean_L) {
  auto& b = posterior;
  b.clear();
  if (normal_from > k) normalFits(k);
  appendSmallest(normal_r2.data(), link_begin[static_cast<size_t>(k)],
                 link_begin[static_cast<size_t>(k) + 1], kPosterior, b, select_scratch);
  fitGridPoints(k, o.surface.friction, b, posterior_forces.data());
  double chi2_min = chi2_best;
  for (size_t j = 0; j < b.size(); ++j) {
    auto& [v, i] = b[j];
    v = v >= tau2 ? std::numeric_limits<double>::infinity()  // no push fits there
                  : chi2Link(k, grid[i].p_L, posterior_forces[j]);
    chi2_min = std::min(chi2_min, v);
  }
  double w_sum = std::exp(-(chi2_best - chi2_min) / (2.0 * o.surface.posterior_temperature));
  mean_L = w_sum * best_L;
  double p2 = w_sum * best_L.squaredNorm();  // the second moment
  for (const auto& [v, i] : b) {
    if (!std::isfinite(v)) continue;
    const double w = std::exp(-(v - chi2_min) / (2.0 * o.surface.posterior_temperature));
    mean_L += w * grid[i].p_L;
    p2 += w * grid[i].p_L.squaredNorm();
    w_sum += w;
  }
  if (w_sum <= 0.0) return false;
  mean_L /= w_sum;
  spread_point_m = std::sqrt(std::max(0.0, p2 / w_sum - mean_L.squaredNorm()));
  return true;
}

}  // namespace proprio
