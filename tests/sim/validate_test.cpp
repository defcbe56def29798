#include "proprio/core/validate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "proprio/sim/simulator.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;

// Breaks a good simulated recording one way at a time; the validator names each break.
TEST(Validate, NamesEachKindOfViolation) {
  SimulationOptions o;
  o.scenario = "soft_dynamic";
  o.duration_s = 15.0;
  o.output_rate_hz = 100.0;
  const RobotModel model = RobotModel::load("iiwa14");
  const Recording good = simulate(model, "iiwa14", o);
  const fs::path dir =
      fs::temp_directory_path() / ("proprio_validate_" + std::to_string(::getpid()));
  good.save(dir.string());
  const ValidationReport clean = validateRecording(dir.string());
  ASSERT_TRUE(clean.violations.empty()) << clean.violations[0];
  size_t first = 0;
  while (!good.truth[first].contact) ++first;

  auto expectViolation = [&](Recording r, const std::string& text) {
    r.save(dir.string());
    const ValidationReport rep = validateRecording(dir.string());
    bool found = false;
    for (const auto& v : rep.violations) found = found || v.find(text) != std::string::npos;
    EXPECT_TRUE(found) << "expected '" << text << "', got " << rep.violations.size()
                       << " violations" << (rep.violations.empty() ? "" : ": " + rep.violations[0]);
  };
  Recording r = good;
  r.truth[first].link = 0;
  expectViolation(r, "contact = 1 but link = 0");
  r = good;
  r.truth[first].s = 0.99;
  expectViolation(r, "but the point projects to s =");
  r = good;
  r.truth[first + 1].hardness = "hard";
  expectViolation(r, "changes its labels");
  r = good;
  r.truth[0].hardness = "soft";
  expectViolation(r, "given without contact");
  r = good;
  size_t end = first;
  while (good.truth[end + 1].event == good.truth[first].event) ++end;
  r.truth[end + 5] = r.truth[first];  // the first event's id again, after a gap
  expectViolation(r, "resumes after other samples");
  r = good;
  r.meta.source = "lab";
  expectViolation(r, "'source' must be");
  // Several contacts: counted, by decreasing force, with distinct ids.
  ContactLabel second;
  second.link = good.truth[first].link;
  second.point = good.truth[first].point;
  second.force = 0.5 * good.truth[first].force;
  r = good;
  r.truth[first].further.push_back(second);
  expectViolation(r, "n_contacts = 1 but 2 contacts are given");
  r.truth[first].n_contacts = 2;
  r.truth[first].further[0].force =
      (good.truth[first].force.norm() + 10.0) * Eigen::Vector3d::UnitX();
  expectViolation(r, "exceeds the one before it");
  r.truth[first].further[0].force = second.force;
  r.truth[first].contact_id = 1;
  r.truth[first].further[0].id = 1;
  expectViolation(r, "has the id of the first (1)");
  r.truth[first].further[0].id = 2;
  r.save(dir.string());
  const ValidationReport two = validateRecording(dir.string());
  EXPECT_TRUE(two.violations.empty()) << two.violations[0];
  fs::remove_all(dir);
}

}  // namespace
}  // namespace proprio
