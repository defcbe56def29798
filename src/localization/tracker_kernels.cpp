// The contact tracker's vectorized kernel: a run of one link's candidates scored on a block.
// It has AVX-512 and AVX2 versions chosen at load time where the processor has them (no FMA, so
// that every version and the single fit give the same bits). Built without errno from math
// functions and without floating-point traps (CMakeLists.txt), so that the branch-free
// expressions vectorize.
#include "localization/tracker_kernels.h"

#include <cmath>

namespace proprio {
namespace localization {

namespace {

[[gnu::always_inline]] inline bool moved(const double (&a)[3], const double (&b)[3]) {
  return (a[0] != b[0]) | (a[1] != b[1]) | (a[2] != b[2]);
}

// χ² of a fit with its mean force Fc, in independent samples.
[[gnu::always_inline]] inline double blockChi2(const TrackerFit& f, const TrackerBlockScalars& b,
                                               const double (&Fc)[3]) {
  const double chi2 = f.chi2 + (moved(Fc, f.F) ? b.n * meanForceCost(f, Fc) : 0.0);
  return (chi2 > 0.0 ? chi2 : 0.0) * b.weight;
}

}  // namespace

__attribute__((target_clones("avx512f", "avx2", "default"))) void trackerScores(
    const TrackerProducts& products, const TrackerBlockScalars& scalars, const TrackerPoints& x,
    size_t begin, size_t end, double* __restrict out) {
  const TrackerProducts L = products;
  const TrackerBlockScalars b = scalars;
  const double* __restrict px = x.p[0];
  const double* __restrict py = x.p[1];
  const double* __restrict pz = x.p[2];
  const double* __restrict nx = x.n[0];
  const double* __restrict ny = x.n[1];
  const double* __restrict nz = x.n[2];
  for (size_t i = begin; i < end; ++i) {
    TrackerFit f;
    trackerFit(L, b.tr_s, b.ridge, px[i], py[i], pz[i], f);
    double Fc[3];
    coneProjection(f.F, -nx[i], -ny[i], -nz[i], b.mu, Fc);
    out[i] = blockChi2(f, b, Fc);
  }
}

double trackerScoreExact(const TrackerProducts& L, const TrackerBlockScalars& b, double x, double y,
                         double z, double nx, double ny, double nz, int iterations) {
  TrackerFit f;
  trackerFit(L, b.tr_s, b.ridge, x, y, z, f);
  const double d0 = -nx, d1 = -ny, d2 = -nz;
  double Fc[3];
  coneProjection(f.F, d0, d1, d2, b.mu, Fc);
  const bool push = f.F[0] * d0 + f.F[1] * d1 + f.F[2] * d2 > 0.0;
  if (push && moved(Fc, f.F)) {
    // The best mean force in the cone: accelerated projected gradient on ½FᵀGᵀG F − Fᵀg from the
    // projection (where G is rank-deficient — a proximal link — the unconstrained minimum is a
    // line, and its ridge point's projection may be far from the cone's best). The method is
    // not monotone: the best force it visits is kept, the projection included.
    const double eta = 1.0 / (f.g00 + f.g11 + f.g22 + 1e-12);
    double yv[3] = {Fc[0], Fc[1], Fc[2]}, prev[3] = {Fc[0], Fc[1], Fc[2]};
    double best[3] = {Fc[0], Fc[1], Fc[2]};
    double best_value = meanForceQuadratic(f, Fc);
    double tk = 1.0;
    for (int it = 0; it < iterations; ++it) {
      const double step[3] = {
          yv[0] - eta * (f.g00 * yv[0] + f.g01 * yv[1] + f.g02 * yv[2] - f.g[0]),
          yv[1] - eta * (f.g01 * yv[0] + f.g11 * yv[1] + f.g12 * yv[2] - f.g[1]),
          yv[2] - eta * (f.g02 * yv[0] + f.g12 * yv[1] + f.g22 * yv[2] - f.g[2])};
      double next[3];
      coneProjection(step, d0, d1, d2, b.mu, next);
      const double value = meanForceQuadratic(f, next);
      if (value < best_value) {
        best_value = value;
        for (int c = 0; c < 3; ++c) best[c] = next[c];
      }
      const double tn = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * tk * tk));
      for (int c = 0; c < 3; ++c) {
        yv[c] = next[c] + ((tk - 1.0) / tn) * (next[c] - prev[c]);
        prev[c] = next[c];
      }
      tk = tn;
    }
    for (int c = 0; c < 3; ++c) Fc[c] = best[c];
  }
  return blockChi2(f, b, Fc);
}

}  // namespace localization
}  // namespace proprio
