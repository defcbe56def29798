// Shared test helpers: tolerance checks that print both sides, random states, model access.
#pragma once

#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>

#include "proprio/core/error.h"
#include "proprio/core/robot_model.h"

namespace proprio::test {

/// ‖a − b‖∞ ≤ rel · max(1, ‖b‖∞), printing both on failure.
template <typename A, typename B>
::testing::AssertionResult nearRel(const A& a, const B& b, double rel) {
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= rel * scale) return ::testing::AssertionSuccess();
  std::ostringstream os;
  os << "max |a-b| = " << err << " > " << rel * scale << "\n a = " << a.transpose()
     << "\n b = " << b.transpose();
  return ::testing::AssertionFailure() << os.str();
}

/// Uniform random joint positions inside the limits and velocities inside the velocity limits.
inline void randomState(const RobotModel& m, std::mt19937_64& rng, JointVector& q,
                        JointVector& dq) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  q.resize(m.dof());
  dq.resize(m.dof());
  for (int j = 0; j < m.dof(); ++j) {
    q[j] = m.positionLower()[j] + u(rng) * (m.positionUpper()[j] - m.positionLower()[j]);
    dq[j] = (2.0 * u(rng) - 1.0) * m.velocityLimit()[j];
  }
}

/// The message of the proprio::Error that f() throws, or "" when it throws none.
template <typename F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

inline std::string modelFile(const std::string& robot, const std::string& ext) {
  return std::string(PROPRIO_TEST_MODELS_DIR) + "/" + robot + "/" + robot + ext;
}

/// A file of tests/data (robots and recordings made for the tests).
inline std::string dataFile(const std::string& relative) {
  return std::string(PROPRIO_TEST_DATA_DIR) + "/" + relative;
}

}  // namespace proprio::test
