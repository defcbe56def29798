// The surface localizer's vectorized kernels: the normal push's residual over a link's grid
// points and the cone fit at a compass search's four neighbours. Each has an AVX2 version chosen
// at load time where the processor has it (no FMA, so that every version gives the scalar
// expression's bits). This file is built without errno from math functions and without
// floating-point traps (CMakeLists.txt), so that the branch-free expressions vectorize.
#include "localization/surface_kernels.h"

namespace proprio {
namespace localization {

__attribute__((target_clones("avx512f", "avx2", "default"))) void normalResiduals(
    const LinkProducts& products, double tau2, double ridge,
    const std::array<std::vector<double>, 6>& dc, size_t begin, size_t end,
    double* __restrict out) {
  const LinkProducts f = products;
  const double* __restrict d0 = dc[0].data();
  const double* __restrict d1 = dc[1].data();
  const double* __restrict d2 = dc[2].data();
  const double* __restrict c0 = dc[3].data();
  const double* __restrict c1 = dc[4].data();
  const double* __restrict c2 = dc[5].data();
  for (size_t i = begin; i < end; ++i)
    out[i] = normalResidual(f, tau2, ridge, d0[i], d1[i], d2[i], c0[i], c1[i], c2[i]);
}

// The attribute on its own line: clang-format would align the parameters past it.
__attribute__((target_clones("avx2", "default")))  //
void coneResiduals4(const LinkProducts& products, double tau2, double ridge, double mu,
                    const FourPoints& x, double (&v)[4], double (&F)[3][4]) {
  const LinkProducts f = products;
  double out[4], force[3][4];
  for (int l = 0; l < 4; ++l)
    out[l] = coneResidual(f, tau2, ridge, mu, x.p[0][l], x.p[1][l], x.p[2][l], -x.n[0][l],
                          -x.n[1][l], -x.n[2][l], force[0][l], force[1][l], force[2][l]);
  for (int l = 0; l < 4; ++l)
    if (x.use[l]) {
      v[l] = out[l];
      for (int c = 0; c < 3; ++c) F[c][l] = force[c][l];
    }
}

}  // namespace localization
}  // namespace proprio
