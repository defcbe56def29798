// The false-alarm tail: a Gumbel fit of block maxima against the exact law of Gaussian noise's
// block maxima, and the contact-free blocks of a simulated recording.
#include "proprio/train/false_alarms.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "proprio/core/error.h"
#include "proprio/sim/simulator.h"

namespace proprio {
namespace {

// Blocks of 1000 samples of |N(0, σ)|: P(block max > x) = 1 − (1 − erfc(x / σ√2))^1000. The fit
// on 3000 blocks predicts it within a factor of 2 at the levels where it is 0.3 ... 0.01 (the
// fit extrapolates: a block maximum of Gaussian noise is Gumbel only in the limit).
TEST(RatioTail, PredictsTheExceedancesOfGaussianBlockMaxima) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.25);
  std::vector<double> maxima;
  for (int b = 0; b < 3000; ++b) {
    double m = 0.0;
    for (int i = 0; i < 1000; ++i) m = std::max(m, std::abs(noise(rng)));
    maxima.push_back(m);
  }
  const RatioTail tail = fitRatioTail(maxima, 1.0);
  ASSERT_GT(tail.scale, 0.0);
  EXPECT_EQ(tail.blocks, 3000);
  for (const double level : {0.9, 1.0, 1.1}) {
    const double exact = 1.0 - std::pow(1.0 - std::erfc(level / (0.25 * std::sqrt(2.0))), 1000.0);
    const double fitted = tail.probabilityOver(level);
    EXPECT_GT(fitted, exact / 2.0) << level;
    EXPECT_LT(fitted, exact * 2.0) << level;
  }
  EXPECT_NEAR(tail.perHour(1.0), 3600.0 * tail.probabilityOver(1.0), 1e-9);
  // Too few blocks, or all equal: no fit.
  EXPECT_EQ(fitRatioTail({0.5}, 1.0).scale, 0.0);
  EXPECT_EQ(fitRatioTail({0.5, 0.5, 0.5}, 1.0).scale, 0.0);
  EXPECT_TRUE(std::isnan(fitRatioTail({0.5}, 1.0).probabilityOver(1.0)));
}

// A minute of free motion: about 59 blocks of 1 s (the first 0.5 s and the monitor's warm-up
// left out), each maximum a ratio below 1 (the default thresholds hold in free motion) and above
// 0; an unlabelled recording is refused.
TEST(QuietRatios, BlocksOfContactFreeMotion) {
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "free";
  so.duration_s = 60.0;
  so.seed = 2;
  Recording rec = simulate(model, "iiwa14", so);
  const QuietRatios q = quietRatios(model, rec, {}, 1.0, 0.3);
  EXPECT_GE(q.maxima.size(), 55u);
  EXPECT_LE(q.maxima.size(), 60u);
  EXPECT_NEAR(q.hours, static_cast<double>(q.maxima.size()) / 3600.0, 0.002);
  EXPECT_EQ(q.alarms, 0);
  for (const double m : q.maxima) {
    EXPECT_GT(m, 0.0);
    EXPECT_LT(m, 1.0);
  }
  rec.meta.labelled = false;
  EXPECT_THROW(quietRatios(model, rec, {}, 1.0, 0.3), Error);
}

}  // namespace
}  // namespace proprio
