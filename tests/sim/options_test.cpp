// The simulator's options are checked before anything runs: a NaN or infinite duration, a zero
// speed, a negative noise is refused by name instead of hanging or writing NaN samples.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "proprio/core/error.h"
#include "proprio/sim/simulator.h"
#include "support/helpers.h"

namespace proprio {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string refusal(const SimulationOptions& o) {
  return test::errorOf([&] { checkOptions(o); });
}

struct Field {
  const char* name;
  std::function<void(SimulationOptions&, double)> set;
  double bad;  // a finite value the rule refuses
};

#define PROPRIO_FIELD(f, bad)                                 \
  {                                                           \
#f, [](SimulationOptions & o, double v) { o.f = v; }, bad \
  }

std::vector<Field> fields() {
  return {
      PROPRIO_FIELD(duration_s, 0.0),
      PROPRIO_FIELD(physics_rate_hz, 50.0),
      PROPRIO_FIELD(output_rate_hz, 2000.0),
      PROPRIO_FIELD(stiffness, 0.0),
      PROPRIO_FIELD(damping_ratio, -0.7),
      PROPRIO_FIELD(speed_scale, 0.0),
      PROPRIO_FIELD(torque_noise, -0.05),
      PROPRIO_FIELD(torque_offset, -0.1),
      PROPRIO_FIELD(ripple_amplitude, -0.05),
      PROPRIO_FIELD(ripple_periods, -100.0),
      PROPRIO_FIELD(encoder_bits, 0.0),
      PROPRIO_FIELD(velocity_noise, -0.002),
      PROPRIO_FIELD(robot_estimate_cutoff_hz, 0.0),
      PROPRIO_FIELD(robot_estimate_noise, -0.05),
      PROPRIO_FIELD(mass_error, 1.0),
      PROPRIO_FIELD(com_error_m, -0.003),
      PROPRIO_FIELD(payload_kg, -1.0),
      PROPRIO_FIELD(contact_gap_s, 0.0),
      PROPRIO_FIELD(contact_timeconst_scale, 0.0),
      PROPRIO_FIELD(approach_speed_scale, -1.0),
      PROPRIO_FIELD(force_scale, 0.0),
      PROPRIO_FIELD(touch_wander_scale, -0.5),
  };
}
#undef PROPRIO_FIELD

TEST(SimulationOptions, DefaultsAndEveryScenarioAreAccepted) {
  for (const std::string& s : scenarioNames()) {
    SimulationOptions o;
    o.scenario = s;
    EXPECT_EQ(refusal(o), "") << s;
  }
  SimulationOptions paper;  // the paper's 100 Hz and ideal sensors
  paper.output_rate_hz = 100.0;
  paper.torque_noise = paper.torque_offset = paper.ripple_amplitude = paper.velocity_noise = 0.0;
  paper.mass_error = paper.com_error_m = 0.0;
  EXPECT_EQ(refusal(paper), "");
}

TEST(SimulationOptions, EachFieldIsRefusedByNameWithItsValue) {
  for (const Field& f : fields()) {
    SCOPED_TRACE(f.name);
    for (double v : {f.bad, kNaN, kInf}) {
      SimulationOptions o;
      f.set(o, v);
      const std::string why = refusal(o);
      EXPECT_NE(why.find(std::string("option ") + f.name + " must be"), std::string::npos)
          << v << ": " << why;
    }
  }
  SimulationOptions o;
  o.output_rate_hz = 300.0;  // within the range, but does not divide 1 kHz
  EXPECT_NE(refusal(o).find("must divide the physics rate"), std::string::npos) << refusal(o);
  o = {};
  o.scenario = "earthquake";
  EXPECT_NE(refusal(o).find("unknown scenario 'earthquake'"), std::string::npos);
}

TEST(SimulationOptions, AnEndlessDurationIsRefusedBeforeTheRun) {
  SimulationOptions o;
  o.duration_s = kInf;  // before the check: a simulation without end
  EXPECT_THROW(simulate(RobotModel::load("iiwa14"), "iiwa14", o), Error);
}

}  // namespace
}  // namespace proprio
