// Bad input the library refuses with a clear message, and absurd samples that never enter the
// estimator's state (issue: no crash, no hang, no silent poison).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "proprio/core/calibration.h"
#include "proprio/core/error.h"
#include "proprio/core/monitor.h"
#include "proprio/core/recording.h"
#include "proprio/sim/synthetic.h"

namespace proprio {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("proprio_robust_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

const Recording& pushes() {
  static const Recording rec = [] {
    SyntheticOptions so;
    so.duration_s = 8.0;
    so.seed = 3;
    so.force_min_n = 40.0;
    return makeSyntheticRecording(RobotModel::load("iiwa14"), "iiwa14", so);
  }();
  return rec;
}

// The message of the load error of a recording whose file `name` is replaced by `text`.
std::string loadError(const std::string& test, const std::string& name, const std::string& text) {
  const fs::path d = scratch(test);
  pushes().save(d.string());
  spit(d / name, text);
  try {
    Recording::load(d.string());
  } catch (const Error& e) {
    fs::remove_all(d);
    return e.what();
  }
  fs::remove_all(d);
  return "(loaded)";
}

TEST(Robustness, HeaderProblemsSayWhatWasFound) {
  const fs::path d = scratch("header");
  pushes().save(d.string());
  const std::string csv = slurp(d / "samples.csv");
  fs::remove_all(d);
  // A UTF-8 byte-order mark (Excel's "CSV UTF-8") is read past.
  EXPECT_EQ(loadError("bom", "samples.csv", "\xEF\xBB\xBF" + csv), "(loaded)");
  std::string tabbed = csv.substr(0, csv.find('\n'));
  for (char& c : tabbed)
    if (c == ',') c = '\t';
  const std::string tab = loadError("tab", "samples.csv", tabbed + csv.substr(csv.find('\n')));
  EXPECT_NE(tab.find("separated by tabs"), std::string::npos) << tab;
  // A control byte in a cell is escaped, not echoed.
  std::string bad = csv;
  bad.replace(bad.find('\n') + 1, 1, "\x1b[31m");
  const std::string esc = loadError("escape", "samples.csv", bad);
  EXPECT_NE(esc.find("\\x1B"), std::string::npos) << esc;
  EXPECT_EQ(esc.find('\x1b'), std::string::npos) << esc;
}

TEST(Robustness, MetaValuesOutOfRangeAreNamed) {
  const std::string meta = pushes().meta.toJson();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string m = meta;
    const size_t at = m.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return m.replace(at, from.size(), to);
  };
  const std::string big =
      loadError("joints", "meta.json", with("\"joints\": 7", "\"joints\": 4294967303"));
  EXPECT_NE(big.find("meta.json: key 'joints'"), std::string::npos) << big;
  const std::string inf =
      loadError("overflow", "meta.json", with("\"joints\": 7", "\"joints\": 1e400"));
  EXPECT_NE(inf.find("meta.json"), std::string::npos) << inf;
  const std::string nul =
      loadError("nul", "meta.json", with("\"robot\": \"iiwa14\"", "\"robot\": \"iiwa\\u0000x\""));
  EXPECT_NE(nul.find("control characters"), std::string::npos) << nul;
  const std::string src =
      loadError("source", "meta.json", with("\"source\": \"simulation\"", "\"source\": \"sim\""));
  EXPECT_NE(src.find("key 'source'"), std::string::npos) << src;
  const std::string seed =
      loadError("seed", "meta.json", with("\"seed\": 3", "\"seed\": 18446744073709551615"));
  EXPECT_NE(seed.find("key 'seed'"), std::string::npos) << seed;
}

TEST(Robustness, SaveRefusesWhatWouldNotLoadAndWritesNothing) {
  const fs::path d = scratch("save");
  Recording empty = pushes();
  empty.samples.clear();
  empty.traj.clear();
  empty.truth.clear();
  EXPECT_THROW(empty.save((d / "a").string()), Error);
  Recording nan = pushes();
  nan.samples[10].tau[2] = std::nan("");
  EXPECT_THROW(nan.save((d / "b").string()), Error);
  EXPECT_FALSE(fs::exists(d / "a"));
  EXPECT_FALSE(fs::exists(d / "b"));
  fs::remove_all(d);
}

// One absurd but finite sample: rejected with a status, the estimate stays finite, and the
// pushes after it are found as without it.
TEST(Robustness, AbsurdSamplesNeverEnterTheEstimator) {
  const RobotModel model = RobotModel::load("iiwa14");
  for (const auto& [field, value] :
       std::vector<std::pair<int, double>>{{0, 1e160}, {0, -1e308}, {1, 1e308}, {2, 1e12}}) {
    CollisionMonitor clean(model), poisoned(model);
    int events_clean = 0, events_poisoned = 0, rejected = 0;
    const auto& samples = pushes().samples;
    for (size_t i = 0; i < samples.size(); ++i) {
      const auto& a = clean.update(samples[i]);
      events_clean += a.detection.transition == Transition::kStarted;
      Sample s = samples[i];
      if (i == 500) (field == 0 ? s.dq : field == 1 ? s.tau : s.q)[3] = value;
      const auto& b = poisoned.update(s);
      if (i == 500) {
        EXPECT_EQ(b.status, Status::kImplausible) << value;
        ++rejected;
      }
      events_poisoned += b.detection.transition == Transition::kStarted;
      ASSERT_TRUE(b.tau_ext.allFinite()) << "sample " << i;
      if (i > 600) EXPECT_NEAR((a.tau_ext - b.tau_ext).norm(), 0.0, 1.0) << i;
    }
    EXPECT_EQ(rejected, 1);
    EXPECT_GT(events_clean, 0);
    EXPECT_EQ(events_poisoned, events_clean) << value;
  }
}

TEST(Robustness, ATimeGlitchIsDroppedAndARealJumpRestarts) {
  const RobotModel model = RobotModel::load("iiwa14");
  CollisionMonitor mon(model);
  Sample s = pushes().samples[0];
  for (int i = 0; i < 100; ++i) {
    s.t = 0.001 * i;
    mon.update(s);
  }
  Sample glitch = s;
  glitch.t = 1e6;
  EXPECT_EQ(mon.update(glitch).status, Status::kTimeJump);
  s.t = 0.1;  // the stream goes on where it was: the glitch is forgotten
  EXPECT_EQ(mon.update(s).status, Status::kOk);
  s.t = 50.0;  // a real jump: held, then a restart when the next sample continues from it
  EXPECT_EQ(mon.update(s).status, Status::kTimeJump);
  s.t = 50.001;
  const Status after = mon.update(s).status;
  EXPECT_TRUE(after == Status::kOk || after == Status::kWarmingUp) << toString(after);
  s.t = 50.002;
  EXPECT_NE(mon.update(s).status, Status::kNonIncreasingTime);
}

TEST(Robustness, CalibrationValuesBeyondAnyModelErrorAreRefused) {
  const RobotModel model = RobotModel::load("iiwa14");
  Calibration c;
  c.robot = "iiwa14";
  c.joints = 7;
  c.estimator = "momentum";
  c.parameters = Eigen::VectorXd::Zero(Calibration::parameterCount(7));
  c.parameters[3] = 1e200;
  const fs::path d = scratch("cal");
  EXPECT_THROW(c.save((d / "cal.json").string()), Error);
  EXPECT_FALSE(fs::exists(d / "cal.json"));
  c.parameters[3] = 0.0123456;
  std::string text = c.toJson();
  EXPECT_NO_THROW(Calibration::fromJson(text, "cal.json", model));
  const size_t at = text.rfind("0.0123456");  // in "parameters", after "links"
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 9, "1e200");
  try {
    Calibration::fromJson(text, "cal.json", model);
    FAIL() << "1e200 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cal.json"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

}  // namespace
}  // namespace proprio
