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
  if (b.size() > kScreen) {
    std::nth_element(b.begin(), b.begin() + kScreen, b.end());
    b.resize(kScreen);
  }
  for (auto& [v, i] : b) v = fitAt(k, grid[i].p_L, grid[i].n_L, mu);
}

bool SurfaceLocalizer::Impl::posteriorMean(int k, const Vec3& best_L, double chi2_best,
                                           Vec3& mean_L) {
  auto& b = posterior;
  b.clear();
  for (size_t i : link_points[static_cast<size_t>(k)])
    b.emplace_back(fitNormal(k, grid[i].n_L, grid[i].c_L), i);
  if (b.size() > kPosterior) {
    std::nth_element(b.begin(), b.begin() + kPosterior, b.end());
    b.resize(kPosterior);
  }
  double chi2_min = chi2_best;
  for (auto& [v, i] : b) {
    Vec3 F_L;
    const double r2 = fitLink(k, grid[i].p_L, grid[i].n_L, F_L, o.surface.friction);
    v = r2 >= tau2 ? std::numeric_limits<double>::infinity()  // no push fits there
                   : chi2Link(k, grid[i].p_L, F_L);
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
