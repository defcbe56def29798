// The surface localizer's hot arithmetic (private to src/localization): the normal push's and
// the friction cone's fit at a point from a link's 3 × 3 products, as single fits and as the
// vectorized kernels over a link's grid points and a compass search's four neighbours
// (surface_kernels.cpp), and the choice of a link's best points by their values.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace proprio {
namespace localization {

// Up to four surface points at once, by coordinate (points[c][l]: coordinate c of point l), with
// their outward normals, and which of them are wanted.
struct FourPoints {
  double p[3][4], n[3][4];
  bool use[4];
};

// The three 3 × 3 products a map G = A + B [p]× is made of, AᵀA, AᵀB and BᵀB (the symmetric
// ones by their upper triangles), as plain numbers.
struct SkewGramParts {
  double aa00, aa01, aa02, aa11, aa12, aa22;
  double ab[3][3];
  double bb00, bb01, bb02, bb11, bb12, bb22;
};

// Packs the three products (any 3 × 3 matrix type with m(i, j); aa and bb symmetric: their upper
// triangles are read).
template <typename Matrix>
inline void packSkewGramParts(const Matrix& aa, const Matrix& ab, const Matrix& bb,
                              SkewGramParts& out) {
  double* const upper_aa[6] = {&out.aa00, &out.aa01, &out.aa02, &out.aa11, &out.aa12, &out.aa22};
  double* const upper_bb[6] = {&out.bb00, &out.bb01, &out.bb02, &out.bb11, &out.bb12, &out.bb22};
  constexpr int kRow[6] = {0, 0, 0, 1, 1, 2}, kCol[6] = {0, 1, 2, 1, 2, 2};
  for (int e = 0; e < 6; ++e) {
    *upper_aa[e] = aa(kRow[e], kCol[e]);
    *upper_bb[e] = bb(kRow[e], kCol[e]);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.ab[i][j] = ab(i, j);
}

// Link k's products AᵀA, AᵀB, BᵀB and Aᵀτ, Bᵀτ as plain numbers: what the normal push's and the
// cone's residual at a point need.
struct LinkProducts : SkewGramParts {
  double at[3], bt[3];
};

// F moved into the friction cone of coefficient mu about the unit direction d: its tangential
// part cut to mu × its normal part; zero where F pulls (F·d ≤ 0). Without branches (selects),
// for the kernels' loops; the single fits use the same expression.
[[gnu::always_inline]] inline void coneProjection(const double (&F)[3], double d0, double d1,
                                                  double d2, double mu, double (&out)[3]) {
  const double fn = F[0] * d0 + F[1] * d1 + F[2] * d2;
  const double t0 = F[0] - fn * d0, t1 = F[1] - fn * d1, t2 = F[2] - fn * d2;
  const double tt = t0 * t0 + t1 * t1 + t2 * t2, limit = mu * fn;
  const double cut = limit / std::sqrt(tt);
  const double scale = tt > limit * limit ? cut : 1.0;
  const bool push = fn > 0.0;
  out[0] = push ? fn * d0 + scale * t0 : 0.0;
  out[1] = push ? fn * d1 + scale * t1 : 0.0;
  out[2] = push ? fn * d2 + scale * t2 : 0.0;
}

// Squared residual of the best normal push f d (f ≥ 0) at a point with push direction d and
// moment arm c = p_L × d: the torque of a unit push is g = A d + B c, so ‖g‖² and gᵀτ come from
// the 3 × 3 products; tau2 when no push fits. One expression for the single fit and the grid
// kernel (a loop the compiler vectorizes), so that both give the same bits.
inline double normalResidual(const LinkProducts& f, double tau2, double ridge, double d0, double d1,
                             double d2, double c0, double c1, double c2) {
  const double gaa = f.aa00 * d0 * d0 + f.aa11 * d1 * d1 + f.aa22 * d2 * d2 +
                     2.0 * (f.aa01 * d0 * d1 + f.aa02 * d0 * d2 + f.aa12 * d1 * d2);
  const double gbb = f.bb00 * c0 * c0 + f.bb11 * c1 * c1 + f.bb22 * c2 * c2 +
                     2.0 * (f.bb01 * c0 * c1 + f.bb02 * c0 * c2 + f.bb12 * c1 * c2);
  const double gab = d0 * (f.ab[0][0] * c0 + f.ab[0][1] * c1 + f.ab[0][2] * c2) +
                     d1 * (f.ab[1][0] * c0 + f.ab[1][1] * c1 + f.ab[1][2] * c2) +
                     d2 * (f.ab[2][0] * c0 + f.ab[2][1] * c1 + f.ab[2][2] * c2);
  const double gg = gaa + 2.0 * gab + gbb;
  const double gt =
      f.at[0] * d0 + f.at[1] * d1 + f.at[2] * d2 + f.bt[0] * c0 + f.bt[1] * c1 + f.bt[2] * c2;
  const double r = tau2 - gt * gt / (gg + ridge);
  // Without branches (no short-circuit), so that the kernel's loop vectorizes.
  const bool none = static_cast<int>(gg < 1e-12) | static_cast<int>(gt <= 0.0);
  const double positive = r > 0.0 ? r : 0.0;
  return none ? tau2 : positive;
}

// GᵀG = AᵀA + AᵀB P + (AᵀB P)ᵀ + Pᵀ BᵀB P (P = [p]×, p = (x, y, z)) by its upper triangle,
// from any struct with SkewGramParts' fields: written out for the skew P (each column of M P is
// two columns of M) and the symmetric result. (Always inlined: the kernels' loops vectorize only
// over their bodies.)
template <typename Parts>
[[gnu::always_inline]] inline void skewGram(const Parts& f, double x, double y, double z,
                                            double& g00, double& g01, double& g02, double& g11,
                                            double& g12, double& g22) {
  const double bb[3][3] = {
      {f.bb00, f.bb01, f.bb02}, {f.bb01, f.bb11, f.bb12}, {f.bb02, f.bb12, f.bb22}};
  double abp[3][3], bbp[3][3];  // AᵀB P and BᵀB P: each column two columns of the matrix
  for (int i = 0; i < 3; ++i) {
    abp[i][0] = z * f.ab[i][1] - y * f.ab[i][2];
    abp[i][1] = x * f.ab[i][2] - z * f.ab[i][0];
    abp[i][2] = y * f.ab[i][0] - x * f.ab[i][1];
    bbp[i][0] = z * bb[i][1] - y * bb[i][2];
    bbp[i][1] = x * bb[i][2] - z * bb[i][0];
    bbp[i][2] = y * bb[i][0] - x * bb[i][1];
  }
  // Pᵀ BᵀB P, its upper triangle: (Pᵀ v)_0 = z v_1 − y v_2, _1 = x v_2 − z v_0, _2 = y v_0 − x v_1.
  const double s00 = z * bbp[1][0] - y * bbp[2][0], s01 = z * bbp[1][1] - y * bbp[2][1],
               s02 = z * bbp[1][2] - y * bbp[2][2], s11 = x * bbp[2][1] - z * bbp[0][1],
               s12 = x * bbp[2][2] - z * bbp[0][2], s22 = y * bbp[0][2] - x * bbp[1][2];
  g00 = f.aa00 + 2.0 * abp[0][0] + s00;
  g01 = f.aa01 + abp[0][1] + abp[1][0] + s01;
  g02 = f.aa02 + abp[0][2] + abp[2][0] + s02;
  g11 = f.aa11 + 2.0 * abp[1][1] + s11;
  g12 = f.aa12 + abp[1][2] + abp[2][1] + s12;
  g22 = f.aa22 + 2.0 * abp[2][2] + s22;
}

// Squared residual of the best force F in the friction cone of coefficient mu about d at a point
// p = (x, y, z) with push direction d = −n (link frame): least squares over F ∈ R³ with the ridge,
// then into the cone; F out (zero, and tau2 returned, where no push fits). A link-frame force
// at p gives τ = G F, G = A + B [p]×, so GᵀG = AᵀA + AᵀB P + (AᵀB P)ᵀ + Pᵀ BᵀB P (P = [p]×)
// (skewGram) and Gᵀτ are 3 × 3 and 3 × 1 whatever the number of joints; without branches: one
// expression for the single fit and the four-point kernel (coneResiduals4), so that both give
// the same bits.
// (Always inlined: the kernel's loop vectorizes only over its body.)
[[gnu::always_inline]] inline double coneResidual(const LinkProducts& f, double tau2, double ridge,
                                                  double mu, double x, double y, double z,
                                                  double d0, double d1, double d2, double& F0,
                                                  double& F1, double& F2) {
  double g00, g01, g02, g11, g12, g22;
  skewGram(f, x, y, z, g00, g01, g02, g11, g12, g22);
  // Gᵀτ = Aᵀτ − p × Bᵀτ.
  const double gt0 = f.at[0] - (y * f.bt[2] - z * f.bt[1]),
               gt1 = f.at[1] - (z * f.bt[0] - x * f.bt[2]),
               gt2 = f.at[2] - (x * f.bt[1] - y * f.bt[0]);
  // The regularised GᵀG's inverse by its six cofactors.
  const double reg = 1e-9 + ridge;
  const double r00 = g00 + reg, r11 = g11 + reg, r22 = g22 + reg;
  const double c00 = r11 * r22 - g12 * g12, c01 = g02 * g12 - g01 * r22,
               c02 = g01 * g12 - g02 * r11, c11 = r00 * r22 - g02 * g02,
               c12 = g01 * g02 - r00 * g12, c22 = r00 * r11 - g01 * g01;
  const double inv_det = 1.0 / (r00 * c00 + g01 * c01 + g02 * c02);
  const double free[3] = {inv_det * (c00 * gt0 + c01 * gt1 + c02 * gt2),
                          inv_det * (c01 * gt0 + c11 * gt1 + c12 * gt2),
                          inv_det * (c02 * gt0 + c12 * gt1 + c22 * gt2)};
  const bool push = free[0] * d0 + free[1] * d1 + free[2] * d2 > 0.0;
  double in_cone[3];
  coneProjection(free, d0, d1, d2, mu, in_cone);
  const double f0 = in_cone[0], f1 = in_cone[1], f2 = in_cone[2];
  // ‖τ − G F‖² = τᵀτ − 2 Fᵀ Gᵀτ + Fᵀ GᵀG F (GᵀG without the regularisation), and the prior's
  // ridge‖F‖².
  const double q0 = g00 * f0 + g01 * f1 + g02 * f2, q1 = g01 * f0 + g11 * f1 + g12 * f2,
               q2 = g02 * f0 + g12 * f1 + g22 * f2;
  const double r = tau2 - 2.0 * (f0 * gt0 + f1 * gt1 + f2 * gt2) + (f0 * q0 + f1 * q1 + f2 * q2);
  F0 = f0;
  F1 = f1;
  F2 = f2;
  const double positive = r > 0.0 ? r : 0.0;
  return push ? positive + ridge * (f0 * f0 + f1 * f1 + f2 * f2) : tau2;
}

// coneResidual at the wanted ones of four points of one link: their values and forces (the
// others' are left), vectorized (src/localization/surface_kernels.cpp).
void coneResiduals4(const LinkProducts& f, double tau2, double ridge, double mu,
                    const FourPoints& x, double (&v)[4], double (&F)[3][4]);

// The count-th smallest of `scratch`'s values (reordered; count ≤ its size).
inline double nthSmallest(std::vector<double>& scratch, size_t count) {
  const auto nth = scratch.begin() + static_cast<long>(count - 1);
  std::nth_element(scratch.begin(), nth, scratch.end());
  return *nth;
}

// Keeps the `count` smallest of the entries b[first..] by (value, index), the set
// std::nth_element on the pairs keeps, in b's order (those entries in increasing index order):
// the count-th smallest value among them (`scratch`) decides, the first entries equal to it
// kept.
inline void keepSmallest(std::vector<std::pair<double, size_t>>& b, size_t count,
                         std::vector<double>& scratch, size_t first = 0) {
  if (b.size() - first <= count || count == 0) return;
  scratch.clear();
  for (size_t j = first; j < b.size(); ++j) scratch.push_back(b[j].first);
  const double kth = nthSmallest(scratch, count);
  size_t ties = count;  // how many entries equal to kth are kept: the first ones
  for (size_t j = first; j < b.size(); ++j) ties -= b[j].first < kth ? 1 : 0;
  size_t w = first;
  for (size_t j = first; j < b.size(); ++j)
    if (b[j].first < kth || (b[j].first == kth && ties > 0 && ties-- > 0)) b[w++] = b[j];
  b.resize(w);
}

// The `count` smallest of values[begin, end) by (value, index) appended to `out` as (value,
// index) pairs, in index order. The count-th smallest of every stride-th value bounds the
// count-th smallest of all from above (a subset's is never below), so one pass keeps only the
// few at or below it before the exact choice (keepSmallest).
inline void appendSmallest(const double* values, size_t begin, size_t end, size_t count,
                           std::vector<std::pair<double, size_t>>& out,
                           std::vector<double>& scratch) {
  if (count == 0 || end <= begin) return;
  const size_t first = out.size();
  double bound = std::numeric_limits<double>::infinity();
  const size_t stride = std::max<size_t>(1, (end - begin) / (4 * count));
  if ((end - begin) / stride >= count) {
    scratch.clear();
    for (size_t i = begin; i < end; i += stride) scratch.push_back(values[i]);
    bound = nthSmallest(scratch, count);
  }
  for (size_t i = begin; i < end; ++i)
    if (values[i] <= bound) out.emplace_back(values[i], i);
  keepSmallest(out, count, scratch, first);  // the exact choice among them
}

// normalResidual over points [begin, end) of one link, from the grid's push directions and
// moment arms by coordinate (dc[0..2]: d, dc[3..5]: c), into out[begin, end): the grid search's
// hot loop, vectorized.
void normalResiduals(const LinkProducts& f, double tau2, double ridge,
                     const std::array<std::vector<double>, 6>& dc, size_t begin, size_t end,
                     double* out);

}  // namespace localization
}  // namespace proprio
