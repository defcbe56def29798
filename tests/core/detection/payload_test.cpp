// A payload the model lacks, corrected for: from the start (MonitorOptions::payload) or at run
// time (setPayload, a grasp), against the simulator's robot carrying that mass at its flange.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "proprio/core/error.h"
#include "proprio/core/monitor.h"
#include "proprio/pipeline/pipeline.h"
#include "proprio/sim/simulator.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

constexpr double kPayload = 0.8;  // kg, at the flange

// Free motion of an iiwa whose only difference from its model is the payload.
const Recording& carrying() {
  static const Recording rec = [] {
    SimulationOptions o;
    o.scenario = "free";
    o.duration_s = 20.0;
    o.seed = 9;
    o.mass_error = 0.0;
    o.com_error_m = 0.0;
    o.payload_kg = kPayload;
    return simulate(RobotModel::load("iiwa14"), "iiwa14", o);
  }();
  return rec;
}

// The RMS of τ_ext per joint over the samples from t_from on, and the events started there.
struct Quiet {
  JointVector rms;
  int events = 0;
};
Quiet quietAfter(CollisionMonitor& mon, const Recording& rec, double t_from,
                 double t_set = std::numeric_limits<double>::infinity(),
                 const Payload* set = nullptr) {
  JointVector sum2 = JointVector::Zero(7);
  long n = 0;
  Quiet q;
  bool done = false;
  for (const Sample& s : rec.samples) {
    if (set && !done && s.t >= t_set) {
      EXPECT_TRUE(mon.setPayload(*set));
      done = true;
    }
    const MonitorOutput& out = mon.update(s);
    if (s.t < t_from || out.status != Status::kOk) continue;
    sum2.array() += out.tau_ext.array().square();
    ++n;
    q.events += out.detection.transition == Transition::kStarted;
  }
  q.rms = (sum2 / static_cast<double>(n)).cwiseSqrt();
  return q;
}

TEST(Payload, CorrectedFromTheStartTheEstimateIsQuiet) {
  const RobotModel model = RobotModel::load("iiwa14");
  CollisionMonitor plain(model);
  const Quiet off = quietAfter(plain, carrying(), 1.0);
  MonitorOptions o;
  o.payload = Payload::atFlange(model, kPayload);
  CollisionMonitor corrected(model, o);
  const Quiet on = quietAfter(corrected, carrying(), 1.0);
  // Joints 2 and 4 carry the payload's gravity: several N·m without the correction.
  for (int j : {1, 3}) {
    EXPECT_GT(off.rms[j], 2.0) << "joint " << j + 1;
    EXPECT_LT(on.rms[j], 0.2 * off.rms[j]) << "joint " << j + 1;
  }
  EXPECT_GT(off.events, 0);  // the fixed thresholds take the payload for collisions
  EXPECT_EQ(on.events, 0);
}

TEST(Payload, SetAtRunTimeTheMonitorRebaselinesWithoutACollision) {
  const RobotModel model = RobotModel::load("iiwa14");
  MonitorOptions o;
  o.payload = Payload{};  // none yet; room to set one without an allocation
  CollisionMonitor mon(model, o);
  const Payload grasped = Payload::atFlange(model, kPayload);
  const Recording& rec = carrying();  // simulated before the allocations are counted
  size_t allocations = 0;
  Quiet after;
  {
    test::CountAllocations guard;
    after = quietAfter(mon, rec, 11.0, 10.0, &grasped);
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  MonitorOptions from_start;
  from_start.payload = grasped;
  CollisionMonitor reference(model, from_start);
  const Quiet ref = quietAfter(reference, carrying(), 11.0);
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR(after.rms[j], ref.rms[j], 0.05 + 0.1 * ref.rms[j]) << "joint " << j + 1;
  EXPECT_EQ(after.events, 0);
  // A payload that is not finite changes nothing; in the options it is refused by name.
  Payload bad;
  bad.mass_kg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(mon.setPayload(bad));
  bad.mass_kg = -1.0;
  EXPECT_FALSE(mon.setPayload(bad));
  o.payload = bad;
  EXPECT_THROW(CollisionMonitor(model, o), Error);
}

// The pipeline passes it on and starts its stages afresh (the localizer keeps its noise).
TEST(Payload, ThePipelineTakesItToo) {
  const RobotModel model = RobotModel::load("iiwa14");
  PipelineOptions o;
  o.monitor.payload = Payload{};
  CollisionPipeline p(model, o);
  int events = 0;
  bool set = false;
  for (const Sample& s : carrying().samples) {
    if (!set && s.t >= 10.0) set = p.setPayload(Payload::atFlange(model, kPayload));
    const PipelineOutput& out = p.update(s);
    if (s.t > 10.5) events += out.monitor->detection.transition == Transition::kStarted;
  }
  EXPECT_TRUE(set);
  EXPECT_EQ(events, 0);
}

}  // namespace
}  // namespace proprio
