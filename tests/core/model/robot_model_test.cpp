#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "proprio/core/error.h"
#include "proprio/core/robot_model.h"
#include "support/helpers.h"

namespace proprio {
namespace {

TEST(RobotModel, LoadsTheIiwa14WithItsDataSheetLimits) {
  const RobotModel m = RobotModel::load("iiwa14");
  ASSERT_EQ(m.dof(), 7);
  const double deg = M_PI / 180.0;
  const double qmax[7] = {170, 120, 170, 120, 170, 120, 175};
  const double vmax[7] = {85, 85, 100, 75, 130, 135, 135};
  const double tmax[7] = {320, 320, 176, 176, 110, 40, 40};
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(m.positionUpper()[j], qmax[j] * deg, 1e-9);
    EXPECT_NEAR(m.positionLower()[j], -qmax[j] * deg, 1e-9);
    EXPECT_NEAR(m.velocityLimit()[j], vmax[j] * deg, 1e-9);
    EXPECT_DOUBLE_EQ(m.torqueLimit()[j], tmax[j]);
  }
  const double th[7] = {2.5, 2.5, 2, 2, 1, 1, 1};
  for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(m.defaults().thresholds[j], th[j]);
}

TEST(RobotModel, LoadsThePandaWithItsLimits) {
  const RobotModel m = RobotModel::load("panda");
  ASSERT_EQ(m.dof(), 7);
  EXPECT_NEAR(m.positionLower()[3], -3.0718, 1e-12);
  EXPECT_NEAR(m.positionUpper()[5], 3.7525, 1e-12);
  EXPECT_DOUBLE_EQ(m.torqueLimit()[4], 12.0);
  EXPECT_DOUBLE_EQ(m.velocityLimit()[6], 2.61);
}

TEST(RobotModel, LoadsAUrdfByPathWithItsLimits) {
  const RobotModel m = RobotModel::load(test::modelFile("panda", ".urdf"));
  ASSERT_EQ(m.dof(), 7);
  EXPECT_DOUBLE_EQ(m.torqueLimit()[0], 87.0);
  EXPECT_DOUBLE_EQ(m.velocityLimit()[4], 2.61);
}

// A built-in model is compiled once: loading it again shares the MuJoCo model; a change to its
// files compiles it again.
TEST(RobotModel, ABuiltinModelIsCompiledOnceUntilItsFilesChange) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("proprio_models_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::copy(fs::path(RobotModel::modelsDirectory()) / "panda", dir / "panda");
  ::setenv("PROPRIO_MODELS_DIR", dir.c_str(), 1);
  const RobotModel a = RobotModel::load("panda"), b = RobotModel::load("panda");
  EXPECT_EQ(a.mj(), b.mj());
  EXPECT_THROW(RobotModel::load("iiwa14"), Error);  // not in this models directory
  const fs::path json = dir / "panda" / "robot.json";
  auto j = nlohmann::json::parse(std::ifstream(json));
  j["thresholds"][0] = 9.5;
  std::ofstream(json) << j.dump(2);
  fs::last_write_time(json, fs::last_write_time(json) + std::chrono::seconds(5));
  const RobotModel c = RobotModel::load("panda");
  EXPECT_NE(c.mj(), a.mj());
  EXPECT_DOUBLE_EQ(c.defaults().thresholds[0], 9.5);
  EXPECT_NE(a.defaults().thresholds[0], 9.5);  // a copy loaded before keeps its own
  ::unsetenv("PROPRIO_MODELS_DIR");
  fs::remove_all(dir);
}

TEST(RobotModel, UnknownRobotNamesTheBuiltins) {
  try {
    RobotModel::load("ur5");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown robot 'ur5'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("iiwa14"), std::string::npos) << e.what();
  }
}

TEST(RobotModel, MissingModelFileIsNamed) {
  try {
    RobotModel::load("/nonexistent/arm.urdf");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/arm.urdf"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos) << e.what();
  }
}

TEST(RobotModel, UnreadableModelGivesMujocosMessage) {
  const auto path = std::filesystem::temp_directory_path() / "proprio_broken_model.xml";
  std::ofstream(path) << "<mujoco><worldbody><body><joint type='hinge'/></body></worldbody>";
  try {
    RobotModel::load(path.string());
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("could not be loaded"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(RobotModel, RejectsAModelThatIsNotASerialChainOfHinges) {
  const auto path = std::filesystem::temp_directory_path() / "proprio_slider.xml";
  std::ofstream(path) << "<mujoco><worldbody><body><joint type='slide'/>"
                         "<geom size='0.1' mass='1'/></body></worldbody></mujoco>";
  EXPECT_THROW(RobotModel::load(path.string()), Error);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace proprio
