// Soak: the streaming monitor and event localizer over an hour of simulated 1 kHz data (six
// 10-minute mixed recordings streamed as one) with bad samples injected at random — NaN, absurd
// values, corrupt stamps, duplicates. Every bad sample is rejected with its status, none
// allocates, τ_ext does not drift, and the events outside the bad samples are those of the
// clean stream. PROPRIO_SOAK_MINUTES shortens or lengthens it (default 60).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>

#include "proprio/core/monitor.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/sim/simulator.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

struct Tally {
  int injected = 0, rejected_as_expected = 0, allocations = 0;
  std::vector<double> starts;    // event start times
  double max_quiet_drift = 0.0;  // largest |τ_ext(poisoned) − τ_ext(clean)|, N·m
  long samples = 0;
};

// A bad copy of sample s (the kind by k), and the status the monitor must give it.
Sample corrupt(const Sample& s, int k, std::mt19937& rng, Status& expected) {
  Sample b = s;
  std::uniform_int_distribution<int> joint(0, static_cast<int>(s.q.size()) - 1);
  const int j = joint(rng);
  switch (k) {
    case 0:
      b.tau[j] = std::numeric_limits<double>::quiet_NaN();
      expected = Status::kNonFinite;
      break;
    case 1:
      b.dq[j] = (rng() % 2 ? 1.0 : -1.0) * std::pow(10.0, 20 + static_cast<int>(rng() % 280));
      expected = Status::kImplausible;
      break;
    case 2:
      b.tau[j] = 1e308;
      expected = Status::kImplausible;
      break;
    case 3:
      b.t = s.t + 1e4;  // a corrupt stamp far ahead
      expected = Status::kTimeJump;
      break;
    default:
      b.t = s.t - 0.002;  // a late duplicate (older than the sample before it)
      expected = Status::kNonIncreasingTime;
      break;
  }
  return b;
}

TEST(Soak, AnHourOfStreamWithBadSamples) {
  const char* env = std::getenv("PROPRIO_SOAK_MINUTES");
  const double minutes = env ? std::atof(env) : 60.0;
  ASSERT_TRUE(test::counterSeesAllocations());
  const RobotModel model = RobotModel::load("iiwa14");
  CollisionMonitor clean(model), poisoned(model);
  const JointVector th = poisoned.options().detector.thresholds;
  EventLocalizer localizer(model, th);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Tally clean_t, bad_t;
  std::vector<double> bad_times;
  double offset = 0.0;
  const int segments = std::max(1, static_cast<int>(std::ceil(minutes / 10.0)));
  for (int seg = 0; seg < segments; ++seg) {
    SimulationOptions so;
    so.scenario = "mixed";
    so.duration_s = std::min(600.0, 60.0 * minutes - 600.0 * seg);
    so.output_rate_hz = 1000.0;
    so.seed = 100 + static_cast<unsigned>(seg);
    const Recording rec = simulate(model, "iiwa14", so);
    const double t_first = rec.samples.front().t;
    for (const Sample& raw : rec.samples) {
      Sample s = raw;
      s.t = raw.t - t_first + offset;
      const MonitorOutput& a = clean.update(s);
      if (a.detection.transition == Transition::kStarted) clean_t.starts.push_back(s.t);
      const JointVector tau_clean = a.tau_ext;
      // About one sample in 2000 is preceded by a bad one (~1800 an hour).
      if (u(rng) < 5e-4) {
        Status expected;
        const Sample b = corrupt(s, static_cast<int>(rng() % 5), rng, expected);
        test::CountAllocations count;
        const MonitorOutput& o = poisoned.update(b);
        localizer.update(b, o);
        bad_t.allocations += static_cast<int>(count.count());
        ++bad_t.injected;
        bad_t.rejected_as_expected += o.status == expected;
        bad_times.push_back(s.t);
      }
      const MonitorOutput& o = poisoned.update(s);
      localizer.update(s, o);
      if (o.detection.transition == Transition::kStarted) bad_t.starts.push_back(s.t);
      ++bad_t.samples;
      if (!o.detection.in_collision && o.status == Status::kOk)
        bad_t.max_quiet_drift =
            std::max(bad_t.max_quiet_drift, (o.tau_ext - tau_clean).cwiseAbs().maxCoeff());
      ASSERT_TRUE(o.tau_ext.allFinite()) << "t = " << s.t;
    }
    offset += rec.samples.back().t - t_first + 0.001;
  }
  // Events: each clean start has a poisoned start within 5 ms, unless a bad sample fell within
  // 50 ms before it.
  int matched = 0, excused = 0;
  for (double t : clean_t.starts) {
    bool found = false;
    for (double b : bad_t.starts) found = found || std::abs(b - t) <= 0.005;
    bool near_bad = false;
    for (double b : bad_times) near_bad = near_bad || (b <= t && t - b < 0.05);
    matched += found;
    excused += !found && near_bad;
  }
  std::cout << "soak: " << bad_t.samples << " samples (" << bad_t.samples / 3.6e6
            << " h at 1 kHz), " << bad_t.injected << " bad samples injected, "
            << bad_t.rejected_as_expected << " rejected with the expected status, "
            << bad_t.allocations << " allocations; events clean " << clean_t.starts.size()
            << ", poisoned " << bad_t.starts.size() << ", matched " << matched << " (+" << excused
            << " next to a bad sample); largest quiet tau_ext difference " << bad_t.max_quiet_drift
            << " N*m\n";
  EXPECT_GT(bad_t.injected, static_cast<int>(20 * minutes));
  EXPECT_EQ(bad_t.rejected_as_expected, bad_t.injected);
  EXPECT_EQ(bad_t.allocations, 0);
  EXPECT_GT(clean_t.starts.size(), 10u);
  EXPECT_EQ(matched + excused, static_cast<int>(clean_t.starts.size()));
  EXPECT_EQ(bad_t.starts.size(), clean_t.starts.size());
  EXPECT_LT(bad_t.max_quiet_drift, 0.5);
}

}  // namespace
}  // namespace proprio
