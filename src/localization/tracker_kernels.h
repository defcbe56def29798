// The contact tracker's hot arithmetic (private to src/localization): a candidate point's χ² on
// a block from the link's 3 × 3 products, as the vectorized kernel over a run of one link's
// candidates and as the single fit with the friction cone's exact mean force
// (tracker_kernels.cpp).
#pragma once

#include <cstddef>

#include "surface_kernels.h"

namespace proprio {
namespace localization {

// A block as link k sees it (contact_tracker.cpp): for a link-frame force at p the whitened
// torques are G F, G = A + B [p]×; `plain` holds AᵀA, AᵀB, BᵀB, `moment` the same products
// with the block's second moment S̃ between them (AᵀS̃A, AᵀS̃B, BᵀS̃B), and am, bm are Aᵀm̃, Bᵀm̃
// for the block's mean torque m̃.
struct TrackerProducts {
  SkewGramParts plain, moment;
  double am[3], bm[3];
};

// What one block says of a point: tr S̃, its samples n, the independent samples per sample, the
// force prior's ridge (with the 1e-12 that keeps H invertible) and the cone's coefficient.
struct TrackerBlockScalars {
  double tr_s, n, weight, ridge, mu;
};

// The candidates' points and outward normals by coordinate (p[c][i], n[c][i]).
struct TrackerPoints {
  const double* p[3];
  const double* n[3];
};

// The fit of every sample's force at p = (x, y, z): GᵀG (upper triangle), g = Gᵀm̃, the mean
// force H⁻¹g (H = GᵀG + ridge I) and χ² before the cone: Σ‖τ̃ − G F‖² at each sample's ridge
// solution, tr S̃ − 2 tr(H⁻¹Q) + tr(GᵀG H⁻¹QH⁻¹) = tr S̃ − tr(H⁻¹Q) − ridge tr(H⁻²Q) for
// Q = GᵀS̃G (GᵀG = H − ridge I). The prior regularises the force (a point near the joint axes
// needs kilonewtons) but is not counted in χ²: summed over hundreds of samples it would
// outweigh the torques and favour long lever arms. One expression for the kernel and the
// single fit, so that both give the same bits.
struct TrackerFit {
  double g00, g01, g02, g11, g12, g22;
  double g[3], F[3];
  double chi2;
};
[[gnu::always_inline]] inline void trackerFit(const TrackerProducts& L, double tr_s, double ridge,
                                              double x, double y, double z, TrackerFit& out) {
  double q00, q01, q02, q11, q12, q22;
  skewGram(L.plain, x, y, z, out.g00, out.g01, out.g02, out.g11, out.g12, out.g22);
  skewGram(L.moment, x, y, z, q00, q01, q02, q11, q12, q22);
  // g = Aᵀm̃ + [p]×ᵀ Bᵀm̃ = Aᵀm̃ − p × Bᵀm̃.
  out.g[0] = L.am[0] - (y * L.bm[2] - z * L.bm[1]);
  out.g[1] = L.am[1] - (z * L.bm[0] - x * L.bm[2]);
  out.g[2] = L.am[2] - (x * L.bm[1] - y * L.bm[0]);
  // H⁻¹ = C / det by the six cofactors of the symmetric H.
  const double h00 = out.g00 + ridge, h11 = out.g11 + ridge, h22 = out.g22 + ridge;
  const double h01 = out.g01, h02 = out.g02, h12 = out.g12;
  const double c00 = h11 * h22 - h12 * h12, c01 = h02 * h12 - h01 * h22,
               c02 = h01 * h12 - h02 * h11, c11 = h00 * h22 - h02 * h02,
               c12 = h01 * h02 - h00 * h12, c22 = h00 * h11 - h01 * h01;
  const double inv_det = 1.0 / (h00 * c00 + h01 * c01 + h02 * c02);
  // C², symmetric: tr(H⁻²Q) = tr(C²Q) / det².
  const double d00 = c00 * c00 + c01 * c01 + c02 * c02, d01 = c00 * c01 + c01 * c11 + c02 * c12,
               d02 = c00 * c02 + c01 * c12 + c02 * c22, d11 = c01 * c01 + c11 * c11 + c12 * c12,
               d12 = c01 * c02 + c11 * c12 + c12 * c22, d22 = c02 * c02 + c12 * c12 + c22 * c22;
  const double tr_cq =
      c00 * q00 + c11 * q11 + c22 * q22 + 2.0 * (c01 * q01 + c02 * q02 + c12 * q12);
  const double tr_ccq =
      d00 * q00 + d11 * q11 + d22 * q22 + 2.0 * (d01 * q01 + d02 * q02 + d12 * q12);
  out.chi2 = tr_s - inv_det * tr_cq - ridge * (inv_det * inv_det) * tr_ccq;
  out.F[0] = inv_det * (c00 * out.g[0] + c01 * out.g[1] + c02 * out.g[2]);
  out.F[1] = inv_det * (c01 * out.g[0] + c11 * out.g[1] + c12 * out.g[2]);
  out.F[2] = inv_det * (c02 * out.g[0] + c12 * out.g[1] + c22 * out.g[2]);
}

// FᵀGᵀG F − 2 Fᵀg: twice the mean part's objective at a mean force F.
[[gnu::always_inline]] inline double meanForceQuadratic(const TrackerFit& f, const double (&v)[3]) {
  const double q0 = f.g00 * v[0] + f.g01 * v[1] + f.g02 * v[2],
               q1 = f.g01 * v[0] + f.g11 * v[1] + f.g12 * v[2],
               q2 = f.g02 * v[0] + f.g12 * v[1] + f.g22 * v[2];
  return (v[0] * q0 + v[1] * q1 + v[2] * q2) -
         2.0 * (v[0] * f.g[0] + v[1] * f.g[1] + v[2] * f.g[2]);
}

// The mean part's cost of the force Fc instead of the unconstrained F, per sample.
[[gnu::always_inline]] inline double meanForceCost(const TrackerFit& f, const double (&Fc)[3]) {
  return meanForceQuadratic(f, Fc) - meanForceQuadratic(f, f.F);
}

// The tracker's χ² of candidates [begin, end), all of one link, on a block, the block's mean
// force projected into the cone about each inward normal (an upper bound of the cone's best):
// into out[begin, end), vectorized.
void trackerScores(const TrackerProducts& L, const TrackerBlockScalars& b, const TrackerPoints& x,
                   size_t begin, size_t end, double* out);

// The same χ² of one point, with the cone's best mean force where the projection moved it: the
// best of the projection and `iterations` steps of accelerated projected gradient from it.
double trackerScoreExact(const TrackerProducts& L, const TrackerBlockScalars& b, double x, double y,
                         double z, double nx, double ny, double nz, int iterations);

}  // namespace localization
}  // namespace proprio
