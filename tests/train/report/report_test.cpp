#include "proprio/train/report.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "proprio/core/error.h"
#include "proprio/sim/simulator.h"

namespace proprio {
namespace {

namespace fs = std::filesystem;

const Recording& mixed() {
  static const Recording rec = [] {
    SimulationOptions o;
    o.scenario = "mixed";
    o.duration_s = 20.0;
    o.seed = 4;
    return simulate(RobotModel::load("iiwa14"), "iiwa14", o);
  }();
  return rec;
}

// The data object the page carries (between "const DATA = " and the next statement).
nlohmann::json pageData(const std::string& html) {
  const std::string start = "const DATA = ";
  const size_t a = html.find(start);
  const size_t b = html.find(";\nconst errors", a);
  EXPECT_NE(a, std::string::npos);
  EXPECT_NE(b, std::string::npos);
  return nlohmann::json::parse(html.substr(a + start.size(), b - a - start.size()));
}

TEST(Report, CarriesTheDetectionTheTruthAndAViewPerEvent) {
  const RobotModel model = RobotModel::load("iiwa14");
  ReportOptions o;
  o.models_dir = "none";
  o.max_points = 1000;
  const std::string html = makeReport({{"mixed", &mixed(), model}}, o);
  const nlohmann::json d = pageData(html);
  ASSERT_EQ(d["recordings"].size(), 1u);
  const nlohmann::json& r = d["recordings"][0];
  OfflineOptions off;
  off.keep_tau_ext = true;
  const OfflineResult det = runOffline(model, mixed(), off);
  ASSERT_GT(det.events.size(), 2u);
  ASSERT_EQ(r["events"].size(), det.events.size());
  for (size_t i = 0; i < det.events.size(); ++i) {
    EXPECT_NEAR(r["events"][i]["t_start"].get<double>(), det.events[i].t_start, 1e-4);
    EXPECT_EQ(r["events"][i]["link"].get<int>(), det.events[i].link);
    EXPECT_GE(r["events"][i]["scene"]["capsules"].size(), 7u);
    EXPECT_EQ(r["events"][i]["scene"]["skeleton"].size(), 9u);  // base, 7 joints, flange
  }
  // At most about max_points per joint, each stretch's extremes kept.
  const auto& tau = r["trace"]["tau"];
  ASSERT_EQ(tau.size(), 7u);
  EXPECT_LE(r["trace"]["t"].size(), 1002u);
  EXPECT_EQ(tau[0].size(), r["trace"]["t"].size());
  double peak = 0.0, peak_trace = 0.0;
  for (const JointVector& v : det.tau_ext) peak = std::max(peak, std::abs(v[0]));
  for (const auto& v : tau[0]) peak_trace = std::max(peak_trace, std::abs(v.get<double>()));
  EXPECT_NEAR(peak_trace, peak, 1e-3);  // decimation keeps the peaks
  // The fixed thresholds: one step per joint and the last sample.
  EXPECT_EQ(r["bands"][0].size(), 2u);
  EXPECT_NEAR(r["bands"][0][0][2].get<double>(), model.defaults().thresholds[0], 1e-9);
  int truth_events = 0;
  for (const TruthSample& t : mixed().truth) truth_events = std::max(truth_events, t.event);
  EXPECT_EQ(static_cast<int>(r["truth"].size()), truth_events);
  ASSERT_EQ(d["summary"].size(), 1u);  // one scenario: the "all" row
  EXPECT_EQ(d["summary"][0]["truth_events"].get<int>(), truth_events);
}

TEST(Report, NoNameClosesThePagesScript) {
  const RobotModel model = RobotModel::load("iiwa14");
  ReportOptions o;
  o.models_dir = "none";
  const std::string name = "</script><script>alert(1)</script>";
  const std::string html = makeReport({{name, &mixed(), model}}, o);
  EXPECT_EQ(html.find(name), std::string::npos);
  EXPECT_EQ(pageData(html)["recordings"][0]["name"], name);  // still there, escaped
}

TEST(Report, EventsFileErrorsNameTheFileAndLine) {
  const RobotModel model = RobotModel::load("iiwa14");
  const fs::path dir = fs::temp_directory_path() / ("proprio_report_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto expectError = [&](const std::string& text, const std::string& what) {
    const fs::path f = dir / "events.jsonl";
    std::ofstream(f) << text;
    ReportOptions o;
    o.models_dir = "none";
    o.events_file = f.string();
    try {
      makeReport({{"mixed", &mixed(), model}}, o);
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expectError("{\"t_start\": 1}\nnot json\n", "events.jsonl:2: not JSON");
  expectError("{\"t_start\": 2, \"t_end\": 1}\n", "events.jsonl:1: 't_end' is before 't_start'");
  expectError("{\"t_start\": 2, \"link\": 9}\n", "'link' 9 is not a whole number in 0..7");
  // Found by fuzz_report_events: a link too large for an int, and a key of the wrong type that
  // escaped as nlohmann's own exception.
  expectError("{\"t_start\": 2, \"link\": 3.6e20}\n", "is not a whole number in 0..7");
  expectError(
      "{\"t_start\": 2, \"point\": [0, 0, 0], \"force\": [0, 0, 1], "
      "\"ambiguous\": \"yes\"}\n",
      "events.jsonl:1: 'ambiguous' is not true or false");
  expectError("{\"t_start\": 2, \"id\": 1e12}\n", "'id' is not a whole number");
  expectError("{\"t_start\": 2, \"recording\": \"other\"}\n", "'recording' other is none of");
  expectError("{\"t_start\": 2, \"point\": [1, 2], \"force\": [0, 0, 1]}\n", "'point' is not 3");
  const std::string head = "{\"t_start\": 2, \"point\": [0, 0, 0], \"force\": [0, 0, 1], ";
  expectError(head + "\"contacts\": 3}\n", "events.jsonl:1: 'contacts' is not an array");
  expectError(head + "\"contacts\": [{\"link\": 2}]}\n", "'contacts' entry 1: missing 'id'");
  expectError(head + "\"contacts\": [{\"id\": 1, \"link\": 8}]}\n",
              "'contacts' entry 1: 'link' is not in 1..7");
  expectError(head + "\"contacts\": [{\"id\": 1}, {\"id\": 2}, {\"id\": 3}]}\n",
              "'contacts' holds 3 contacts");
  expectError(head + "\"contacts\": [{\"id\": 1, \"point\": [1]}]}\n", "'point' is not 3");
  expectError(head + "\"link_probabilities\": [1]}\n", "'link_probabilities' is not 7 numbers");
  expectError(head + "\"link_probabilities\": [0, 0, 0, 0, 0, 2, 0]}\n",
              "'link_probabilities' entry 6 2 is not a probability");
  fs::remove_all(dir);
}

// Several contacts in an events file (as `proprio localize --method track` writes them): every
// contact reaches the page, with its point where the torques gave one.
TEST(Report, DrawsEveryContactOfAnEvent) {
  const RobotModel model = RobotModel::load("iiwa14");
  const fs::path dir =
      fs::temp_directory_path() / ("proprio_report2_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path f = dir / "events.jsonl";
  std::ofstream(f)
      << "{\"t_start\": 2, \"t_end\": 3, \"link\": 7, \"point\": [0.1, 0, 1], "
         "\"force\": [0, 0, -20], \"separable\": true, \"link_probabilities\": [0, 0, 0, "
         "0.05, 0.15, 0.3, 0.5], \"contacts\": [{\"id\": 1, "
         "\"link\": 7, \"point\": [0.1, 0, 1], \"force\": [0, 0, -20], \"t_start\": 2}, "
         "{\"id\": 2, \"link\": 4, \"point\": [0.2, 0, 0.5], \"force\": [5, 0, 0], "
         "\"t_start\": 2.3, \"t_peak\": 2.6}]}\n";
  ReportOptions o;
  o.models_dir = "none";
  o.events_file = f.string();
  const nlohmann::json d = pageData(makeReport({{"mixed", &mixed(), model}}, o));
  const auto& est = d["recordings"][0]["events"][0]["estimate"];
  ASSERT_EQ(est["contacts"].size(), 2u);
  EXPECT_EQ(est["contacts"][1]["link"], 4);
  EXPECT_NEAR(est["contacts"][1]["point"][2].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(est["contacts"][1]["t_start"].get<double>(), 2.3, 1e-9);
  EXPECT_TRUE(est["separable"].get<bool>());
  // The links holding 0.9 of the probability, most probable first: 7, 6, 5 (0.95), not 4.
  EXPECT_EQ(est["link_set"], nlohmann::json::array({7, 6, 5}));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace proprio
