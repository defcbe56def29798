#include "proprio/core/filters.h"

#include <gtest/gtest.h>

#include <cmath>

namespace proprio {
namespace {

TEST(LowPass, StepResponseMatchesTheContinuousFirstOrderFilter) {
  LowPass lp(5.0);
  JointVector x = JointVector::Zero(1);
  lp.step(x, 0.001);
  x[0] = 1.0;
  double y = 0.0;
  for (int i = 1; i <= 100; ++i) y = lp.step(x, 0.001)[0];
  // After 0.1 s: 1 − exp(−2π·5·0.1).
  EXPECT_NEAR(y, 1.0 - std::exp(-2.0 * M_PI * 5.0 * 0.1), 1e-12);
}

TEST(FilteredDerivative, RecoversTheSlopeOfARamp) {
  FilteredDerivative d(20.0);
  JointVector x(2), dx;
  EXPECT_FALSE(d.step(x.setZero(), 0.01, dx));
  for (int i = 1; i <= 200; ++i) {
    x << 0.5 * i * 0.01, -2.0 * i * 0.01;
    ASSERT_TRUE(d.step(x, 0.01, dx));
  }
  EXPECT_NEAR(dx[0], 0.5, 1e-9);
  EXPECT_NEAR(dx[1], -2.0, 1e-9);
}

}  // namespace
}  // namespace proprio
