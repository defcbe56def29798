// proprio info: a robot model.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "common.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/skeleton.h"

namespace proprio::cli {
namespace {

int runInfo(const std::string& robot) {
  const RobotModel model = loadRobot(robot);
  const Skeleton skel(model);
  std::cout << "robot " << model.name() << " (" << model.path() << "): " << model.dof()
            << " joints\n";
  std::cout << "skeleton length L = " << fmt("%.4f", skel.length())
            << " m; segments (base, links 1.." << model.dof() << "):";
  for (int k = 0; k <= model.dof(); ++k) std::cout << " " << fmt("%.4f", skel.segmentLength(k));
  std::cout << "\njoint  name        q_min    q_max  dq_max  tau_max  threshold\n";
  for (int j = 0; j < model.dof(); ++j) {
    char line[160];
    std::snprintf(line, sizeof line, "%5d  %-10s %7.3f  %7.3f  %6.3f  %7.1f  %6.2f\n", j + 1,
                  model.jointNames()[static_cast<size_t>(j)].c_str(), model.positionLower()[j],
                  model.positionUpper()[j], model.velocityLimit()[j], model.torqueLimit()[j],
                  model.defaults().thresholds[j]);
    std::cout << line;
  }
  return 0;
}

}  // namespace

void addInfo(CLI::App& app, Commands& commands) {
  auto info_robot = std::make_shared<std::string>("iiwa14");
  auto* c_info =
      app.add_subcommand("info", "Print a robot model: joints, limits, skeleton, defaults.");
  c_info->add_option("--robot", *info_robot, "Built-in name or .xml/.urdf path")
      ->capture_default_str();
  commands.push_back({c_info, [info_robot] { return runInfo(*info_robot); }});
}

}  // namespace proprio::cli
