// ModelFitCheck: a recording of another robot, or of a robot carrying a load its model lacks, is
// said; the robot's own model is not; the check allocates nothing per sample.
#include "proprio/core/model_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "proprio/sim/synthetic.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

Recording motion(const RobotModel& model, const char* name) {
  SyntheticOptions so;
  so.duration_s = 10.0;
  so.push_interval_s = 4.0;
  so.seed = 3;
  return makeSyntheticRecording(model, name, so);
}

TEST(ModelFit, TheRobotsOwnModelFitsAndAnotherRobotsDoesNot) {
  const RobotModel iiwa = RobotModel::load("iiwa14");
  const RobotModel panda = RobotModel::load("panda");
  const Recording of_panda = motion(panda, "panda");
  const ModelFit own = checkModelFit(panda, of_panda.samples);
  EXPECT_TRUE(own.judged);
  EXPECT_TRUE(own.fits) << own.warning;
  EXPECT_TRUE(own.warning.empty());
  ASSERT_EQ(own.median_ratio.size(), 7);
  EXPECT_LT(own.median_ratio.maxCoeff(), ModelFitCheck::kMaxMedianRatio);

  const ModelFit wrong = checkModelFit(iiwa, of_panda.samples);
  EXPECT_TRUE(wrong.judged);
  EXPECT_FALSE(wrong.fits);
  EXPECT_NE(wrong.warning.find("the iiwa14 model does not fit"), std::string::npos)
      << wrong.warning;
  EXPECT_NE(wrong.warning.find("joint"), std::string::npos);
  EXPECT_GT(wrong.median_ratio.maxCoeff(), ModelFitCheck::kMaxMedianRatio);

  const ModelFit other_way = checkModelFit(panda, motion(iiwa, "iiwa14").samples);
  EXPECT_FALSE(other_way.fits) << "the iiwa's samples on the Panda's model";
}

// A load the model lacks (here: the Panda's samples with 6 N·m more at joint 2, as a carried
// mass would add) fails the torque test alone; the joints still fit.
TEST(ModelFit, AnUnmodelledLoadFailsTheTorqueTestAlone) {
  const RobotModel panda = RobotModel::load("panda");
  Recording rec = motion(panda, "panda");
  for (Sample& s : rec.samples) s.tau[1] -= 6.0;
  const ModelFit fit = checkModelFit(panda, rec.samples);
  EXPECT_FALSE(fit.dynamics_fit);
  EXPECT_TRUE(fit.joints_fit);
  EXPECT_NE(fit.warning.find("joint 2 ("), std::string::npos) << fit.warning;
  EXPECT_EQ(fit.warning.find("position limits"), std::string::npos) << fit.warning;
}

// Joints beyond the limits fail the limits test; too few samples judge nothing.
TEST(ModelFit, JointsBeyondTheLimitsAndTooFewSamples) {
  const RobotModel panda = RobotModel::load("panda");
  Recording rec = motion(panda, "panda");
  const ModelFit few = checkModelFit(panda, rec.samples, {}, 0.2);
  EXPECT_FALSE(few.judged);
  EXPECT_TRUE(few.fits);
  for (Sample& s : rec.samples) s.q[3] = panda.positionUpper()[3] + 0.2;
  const ModelFit beyond = checkModelFit(panda, rec.samples);
  EXPECT_FALSE(beyond.joints_fit);
  EXPECT_NEAR(beyond.beyond_limits[3], 1.0, 1e-12);
  EXPECT_NE(beyond.warning.find("position limits at joint 4 (100 % of samples)"), std::string::npos)
      << beyond.warning;
}

TEST(NoAllocation, InModelFitCheckAdd) {
  const RobotModel panda = RobotModel::load("panda");
  const Recording rec = motion(panda, "panda");
  ModelFitCheck check(panda);
  ASSERT_TRUE(test::counterSeesAllocations());
  size_t allocations = 0;
  {
    test::CountAllocations guard;
    for (const Sample& s : rec.samples) check.add(s);
    Sample bad = rec.samples.back();
    bad.tau[0] = std::numeric_limits<double>::quiet_NaN();
    check.add(bad);  // rejected: not counted
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(check.samples(), ModelFitCheck::kMinSamples);
  EXPECT_LT(check.samples(), static_cast<long>(rec.samples.size()));
}

}  // namespace
}  // namespace proprio
