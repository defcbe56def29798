// The core's option checks: every field of DetectorOptions, EstimatorOptions and ReactionOptions
// refused by name with its rule and value, beyond its sign and beyond its upper bound; the
// defaults accepted.
#include <gtest/gtest.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "proprio/core/detector.h"
#include "proprio/core/error.h"
#include "proprio/core/estimator.h"
#include "proprio/core/reaction.h"

namespace proprio {
namespace {

template <class Options>
std::string refusal(const Options& o) {
  try {
    checkOptions(o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

template <class Options>
struct Field {
  std::string name;
  std::function<void(Options&, double)> set;
  std::vector<double> bad;  // each refused
};

template <class Options>
void expectEachRefused(const std::vector<Field<Options>>& fields) {
  EXPECT_EQ(refusal(Options{}), "");
  for (const Field<Options>& f : fields)
    for (const double v : f.bad) {
      SCOPED_TRACE(f.name + " = " + std::to_string(v));
      Options o;
      f.set(o, v);
      const std::string why = refusal(o);
      EXPECT_NE(why.find("option " + f.name + " must be"), std::string::npos) << why;
    }
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(DetectorOptions, EachFieldIsRefusedByNameBeyondItsRule) {
  expectEachRefused<DetectorOptions>({
      {"thresholds of joint 2",
       [](auto& d, double v) {
         d.thresholds = JointVector::Constant(3, 1.0);
         d.thresholds[1] = v;
       },
       {0.0, -1.0, 2e6, kNaN}},
      {"collision_thresholds of joint 1",
       [](auto& d, double v) { d.collision_thresholds = JointVector::Constant(1, v); },
       {0.0, 2e6}},
      {"release_ratio", [](auto& d, double v) { d.release_ratio = v; }, {0.0, 1.5, kNaN}},
      {"collision_ratio", [](auto& d, double v) { d.collision_ratio = v; }, {0.5, 2e6}},
      {"min_duration_s", [](auto& d, double v) { d.min_duration_s = v; }, {-0.1, 4000.0}},
      {"release_hold_s", [](auto& d, double v) { d.release_hold_s = v; }, {-0.1, 4000.0}},
      {"continuous_after_s", [](auto& d, double v) { d.continuous_after_s = v; }, {0.0, 2e6}},
      {"announce_evidence_s", [](auto& d, double v) { d.announce_evidence_s = v; }, {-1.0, kNaN}},
      {"multiple", [](auto& d, double v) { d.adaptive.multiple = v; }, {0.0, 2e6}},
      {"floor_fraction", [](auto& d, double v) { d.adaptive.floor_fraction = v; }, {0.0, 1.5}},
      {"warmup_s", [](auto& d, double v) { d.adaptive.warmup_s = v; }, {-1.0, 2e6}},
      {"speed_factor", [](auto& d, double v) { d.adaptive.speed_factor = v; }, {-1.0, 2e6}},
  });
  // Collision thresholds for another number of joints.
  DetectorOptions d;
  d.thresholds = JointVector::Constant(7, 1.0);
  d.collision_thresholds = JointVector::Constant(6, 2.0);
  EXPECT_NE(refusal(d).find("6 collision thresholds for 7 joints"), std::string::npos);
}

TEST(EstimatorOptions, EachFieldIsRefusedByNameBeyondItsRule) {
  expectEachRefused<EstimatorOptions>({
      {"observer_gain", [](auto& e, double v) { e.observer_gain = v; }, {0.0, 2e5, kNaN}},
      {"acceleration_cutoff_hz",
       [](auto& e, double v) { e.acceleration_cutoff_hz = v; },
       {0.0, 2e5}},
      {"velocity_cutoff_hz", [](auto& e, double v) { e.velocity_cutoff_hz = v; }, {-1.0, 2e5}},
  });
}

TEST(ReactionOptions, EachFieldIsRefusedByNameBeyondItsRule) {
  expectEachRefused<ReactionOptions>({
      {"reflex_rad", [](auto& r, double v) { r.reflex_rad = v; }, {-0.1, 1.5, kNaN}},
      {"reflex_s", [](auto& r, double v) { r.reflex_s = v; }, {-0.1, 11.0}},
      {"hold_s", [](auto& r, double v) { r.hold_s = v; }, {-0.1, 101.0}},
      {"recover_speed", [](auto& r, double v) { r.recover_speed = v; }, {0.0, 11.0}},
      {"recover_s", [](auto& r, double v) { r.recover_s = v; }, {-1.0}},
      {"admittance_damping", [](auto& r, double v) { r.admittance_damping = v; }, {0.0}},
      {"admittance_max_speed", [](auto& r, double v) { r.admittance_max_speed = v; }, {0.0}},
      {"limit_margin", [](auto& r, double v) { r.limit_margin = v; }, {-1.0}},
  });
}

}  // namespace
}  // namespace proprio
