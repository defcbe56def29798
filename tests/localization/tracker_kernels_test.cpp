// The contact tracker's block χ² (src/localization/tracker_kernels.h) against its definition
// computed sample by sample: every sample's ridge force at the point, the block's mean force
// moved into the friction cone, the residual summed over the samples.
#include "localization/tracker_kernels.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

namespace proprio {
namespace {

using Mat3 = Eigen::Matrix3d;
using Vec3 = Eigen::Vector3d;
using Map = Eigen::Matrix<double, 7, 3>;

Mat3 skew(const Vec3& p) {
  Mat3 S;
  S << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  return S;
}

void parts(const Map& A, const Map& A2, const Map& B, const Map& B2,
           localization::SkewGramParts& out) {
  localization::packSkewGramParts(Mat3(A.transpose() * A2), Mat3(A.transpose() * B2),
                                  Mat3(B.transpose() * B2), out);
}

// A link's whitened maps and a block of 40 samples of a wandering force at p0 with noise.
struct Block {
  Map A, B;
  std::vector<Eigen::Matrix<double, 7, 1>> tau;
  localization::TrackerProducts products;
  double tr_s = 0.0;
  explicit Block(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 3; ++j) {
        A(i, j) = g(rng);
        B(i, j) = 0.3 * g(rng);
      }
    const Vec3 p0(0.05, -0.02, 0.1);
    const Map G0 = A + B * skew(p0);
    Eigen::Matrix<double, 7, 7> S = Eigen::Matrix<double, 7, 7>::Zero();
    Eigen::Matrix<double, 7, 1> sum = Eigen::Matrix<double, 7, 1>::Zero();
    for (int s = 0; s < 40; ++s) {
      const Vec3 F(2.0 + 0.5 * std::sin(0.3 * s), 0.4 * std::cos(0.2 * s), 8.0);
      Eigen::Matrix<double, 7, 1> t = G0 * F;
      for (int j = 0; j < 7; ++j) t[j] += 0.2 * g(rng);
      tau.push_back(t);
      S += t * t.transpose();
      sum += t;
    }
    const Eigen::Matrix<double, 7, 1> m = sum / 40.0;
    parts(A, A, B, B, products.plain);
    parts(A, S * A, B, S * B, products.moment);
    const Vec3 am = A.transpose() * m, bm = B.transpose() * m;
    for (int c = 0; c < 3; ++c) {
      products.am[c] = am[c];
      products.bm[c] = bm[c];
    }
    tr_s = S.trace();
  }

  // The definition: Σ‖τᵢ − G (Fᵢ + Fc − F̄)‖², Fᵢ each sample's ridge force, F̄ their mean and
  // Fc its projection into the cone about the inward normal −n (mu < 0: no cone, Fc the least
  // squares mean force without the ridge, so that nothing in the cone does better).
  double chi2(const Vec3& p, const Vec3& n, double ridge, double mu) const {
    const Map G = A + B * skew(p);
    const Mat3 H = G.transpose() * G + ridge * Mat3::Identity();
    std::vector<Vec3> F;
    Vec3 mean = Vec3::Zero();
    for (const auto& t : tau) {
      F.push_back(H.ldlt().solve(G.transpose() * t));
      mean += F.back() / static_cast<double>(tau.size());
    }
    const Vec3 d = -n;
    Vec3 Fc = Vec3::Zero();
    if (mu < 0.0) {
      Eigen::Matrix<double, 7, 1> r = Eigen::Matrix<double, 7, 1>::Zero();
      for (size_t i = 0; i < tau.size(); ++i)
        r += (tau[i] - G * F[i]) / static_cast<double>(tau.size());
      Fc = mean + (G.transpose() * G).ldlt().solve(G.transpose() * r);
    }
    const double fn = mean.dot(d);
    if (mu >= 0.0 && fn > 0.0) {
      Vec3 tangential = mean - fn * d;
      if (tangential.norm() > mu * fn) tangential *= mu * fn / tangential.norm();
      Fc = fn * d + tangential;
    }
    double sum = 0.0;
    for (size_t i = 0; i < tau.size(); ++i) sum += (tau[i] - G * (F[i] + Fc - mean)).squaredNorm();
    return sum;
  }
};

TEST(TrackerKernels, BlockChi2IsItsDefinitionSampleBySample) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.15, 0.15);
  const double ridge = 1e-3, mu = 0.6;
  int inside = 0, cut = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Block b(rng);
    const localization::TrackerBlockScalars s{b.tr_s, 40.0, 1.0, ridge, mu};
    for (int k = 0; k < 10; ++k) {
      const Vec3 p(u(rng), u(rng), u(rng));
      // Normals from pushing along the mean force (inside the cone) to across it (cut).
      const Vec3 n =
          k % 2 == 0 ? Vec3(-0.1, 0.05, -1.0).normalized() : Vec3(1.0, u(rng), 0.2).normalized();
      const double expected = b.chi2(p, n, ridge, mu);
      const double got = localization::trackerScoreExact(b.products, s, p.x(), p.y(), p.z(), n.x(),
                                                         n.y(), n.z(), 0);
      EXPECT_NEAR(got, expected, 1e-7 * (1.0 + expected)) << "trial " << trial << " point " << k;
      (k % 2 == 0 ? inside : cut) += 1;
    }
  }
  EXPECT_EQ(inside, 100);
  EXPECT_EQ(cut, 100);
}

// The vectorized kernel gives the single fit's bits (the projection, no iterations); the cone's
// best mean force is never worse than the projection and never better than no cone.
TEST(TrackerKernels, KernelIsTheSingleFitAndTheConeBestLiesBetween) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.15, 0.15), un(-1.0, 1.0);
  const Block b(rng);
  const double ridge = 1e-3;
  const localization::TrackerBlockScalars s{b.tr_s, 40.0, 0.5, ridge, 0.6};
  constexpr size_t kPoints = 203;  // not a multiple of any vector width
  std::array<std::vector<double>, 3> p, n;
  for (size_t i = 0; i < kPoints; ++i) {
    const Vec3 nn = Vec3(un(rng), un(rng), un(rng)).normalized();
    for (int c = 0; c < 3; ++c) {
      p[static_cast<size_t>(c)].push_back(u(rng));
      n[static_cast<size_t>(c)].push_back(nn[c]);
    }
  }
  std::vector<double> out(kPoints + 2, -1.0);
  const localization::TrackerPoints points{{p[0].data(), p[1].data(), p[2].data()},
                                           {n[0].data(), n[1].data(), n[2].data()}};
  localization::trackerScores(b.products, s, points, 1, kPoints, out.data());
  EXPECT_EQ(out[0], -1.0);  // outside [begin, end): untouched
  int improved = 0;
  for (size_t i = 1; i < kPoints; ++i) {
    const double single = localization::trackerScoreExact(b.products, s, p[0][i], p[1][i], p[2][i],
                                                          n[0][i], n[1][i], n[2][i], 0);
    EXPECT_EQ(out[i], single) << "point " << i;
    const double best = localization::trackerScoreExact(b.products, s, p[0][i], p[1][i], p[2][i],
                                                        n[0][i], n[1][i], n[2][i], 10);
    const double free = 0.5 * b.chi2(Vec3(p[0][i], p[1][i], p[2][i]), Vec3::Zero(), ridge, -1.0);
    EXPECT_LE(best, single * (1.0 + 1e-12) + 1e-12) << "point " << i;
    EXPECT_GE(best, free * (1.0 - 1e-9) - 1e-9) << "point " << i;
    improved += best < single * (1.0 - 1e-6) ? 1 : 0;
  }
  EXPECT_GT(improved, 10);
}

}  // namespace
}  // namespace proprio
