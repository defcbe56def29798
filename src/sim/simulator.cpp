// The simulator's entry points: the scenario names and simulate().
#include "proprio/sim/simulator.h"

#include "sim/simulation.h"

namespace proprio {

std::vector<std::string> scenarioNames() {
  return {"free",  "hard_static", "hard_dynamic", "soft_dynamic", "clamp",    "static_load",
          "mixed", "guided",      "force_push",   "touch",        "two_push", "post_push"};
}

Recording simulate(const RobotModel& nominal, const std::string& robot_name,
                   const SimulationOptions& o) {
  return simulation::Simulation(nominal, robot_name, o).run();
}

}  // namespace proprio
