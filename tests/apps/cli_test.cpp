// The command-line program, run as a separate process on good and bad input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "apps/cli_helpers.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;
using test::runCli;

// The results object's figures by metric (rows with a number).
std::map<std::string, double> metricValues(const std::string& out) {
  std::map<std::string, double> v;
  const auto results = nlohmann::json::parse(out);  // not a temporary in the range-for
  for (const auto& row : results.at("rows"))
    if (row["value"].is_number()) v[row["metric"].get<std::string>()] = row["value"].get<double>();
  return v;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("proprio_cli_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// An unlabelled iiwa 14 recording at 100 Hz (t, traj, q, tau): `rows` of samples.csv after the
// header, each a line without its newline.
void writeBareRecording(const fs::path& rec, const std::vector<std::string>& rows) {
  fs::create_directories(rec);
  std::ofstream(rec / "meta.json")
      << R"({"format":"proprio-recording","version":1,"robot":"iiwa14","joints":7,"rate_hz":100,"source":"robot","labelled":false})";
  std::string header = "t,traj";
  for (const char* p : {"q", "tau"})
    for (int j = 1; j <= 7; ++j) header += std::string(",") + p + std::to_string(j);
  std::ofstream csv(rec / "samples.csv");
  csv << header << "\n";
  for (const std::string& row : rows) csv << row << "\n";
}

TEST_F(Cli, HelpExplainsEveryCommand) {
  const auto r = runCli("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* c : {"detect", "demo", "synth", "info"})
    EXPECT_NE(r.out.find(c), std::string::npos) << c;
  const auto d = runCli("detect --help");
  EXPECT_EQ(d.code, 0);
  for (const char* o : {"--data", "--estimator", "--events", "--json", "--thresholds"})
    EXPECT_NE(d.out.find(o), std::string::npos) << o;
}

TEST_F(Cli, SynthThenDetectFindsThePushes) {
  const std::string rec = (dir_ / "rec").string();
  ASSERT_EQ(runCli("synth --out " + rec + " --duration 30 --seed 3 --force-min 40").code, 0);
  const auto r =
      runCli("detect --data " + rec + " --json --events " + (dir_ / "ev.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::map<std::string, double> v;
  for (const auto& row : j.at("rows")) {
    for (const char* key : {"task", "method", "metric", "value", "paper"})
      ASSERT_TRUE(row.contains(key)) << row;
    if (row["value"].is_number()) v[row["metric"].get<std::string>()] = row["value"].get<double>();
  }
  EXPECT_GT(v.at("event_recall"), 0.7);
  EXPECT_LT(v.at("false_alarms_per_hour"), 200.0);
  EXPECT_GT(v.at("us_per_sample"), 0.0);
  // Events file: one JSON object per line with the contract's keys.
  std::ifstream in(dir_ / "ev.jsonl");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    const auto e = nlohmann::json::parse(line);
    for (const char* key : {"t_start", "t_end", "link", "point", "force", "s", "hardness", "motion",
                            "intent", "duration", "method"})
      EXPECT_TRUE(e.contains(key)) << key;
    ++n;
  }
  EXPECT_GT(n, 0);
  // Without --json, stdout carries the same events.
  const auto plain = runCli("detect --data " + rec);
  EXPECT_EQ(plain.out, test::slurp(dir_ / "ev.jsonl"));
  EXPECT_NE(plain.err.find("event recall"), std::string::npos);
}

// Two levels: each event says whether it reached the collision level; a stricter level leaves
// more of them contacts; one level (the default) writes neither key.
TEST_F(Cli, TwoLevelsMarkEachEventAContactOrACollision) {
  const std::string rec = (dir_ / "rec").string();
  ASSERT_EQ(runCli("synth --out " + rec + " --duration 30 --seed 3 --force-min 20").code, 0);
  auto levels = [&](const std::string& flags) {
    const auto r = runCli("detect --data " + rec + " " + flags);
    EXPECT_EQ(r.code, 0) << r.err;
    std::map<std::string, int> count;
    std::istringstream lines(r.out);
    std::string line;
    while (std::getline(lines, line)) {
      const auto e = nlohmann::json::parse(line);
      if (!e.contains("level")) {
        ++count["none"];
        continue;
      }
      const std::string level = e["level"];
      ++count[level];
      EXPECT_EQ(e["t_collision"].is_null(), level == "contact") << line;
      if (level == "collision") {
        EXPECT_GE(e["t_collision"].get<double>(), e["t_detect"].get<double>());
        EXPECT_GT(e["peak_ratio"].get<double>(), 5.0);
      }
    }
    return count;
  };
  const auto one = levels("");
  EXPECT_GT(one.at("none"), 0);
  EXPECT_EQ(one.size(), 1u);
  const auto two = levels("--collision-ratio 5");
  EXPECT_EQ(two.count("none"), 0u);
  EXPECT_GT(two.count("collision") ? two.at("collision") : 0, 0);
  EXPECT_GT(two.count("contact") ? two.at("contact") : 0, 0);
  const auto r = runCli("detect --data " + rec + " --collision-thresholds 1,2");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--collision-thresholds"), std::string::npos) << r.err;
}

// localize: the events with a point and force on stdout, the results rows with --json (with
// the noise measured on the recording), and a wrong --joint-noise named.
TEST_F(Cli, LocalizeEstimatesEachEventAndNamesBadOptions) {
  const std::string rec = (dir_ / "rec").string();
  ASSERT_EQ(runCli("synth --out " + rec + " --duration 30 --seed 3 --force-min 40").code, 0);
  const auto r =
      runCli("localize --data " + rec + " --json --events " + (dir_ / "ev.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("tau_ext noise per joint"), std::string::npos) << r.err;
  std::map<std::string, double> v;
  const auto results = nlohmann::json::parse(r.out);  // not a temporary in the range-for
  for (const auto& row : results.at("rows"))
    if (row["method"] == "surface" && row["value"].is_number())
      v[row["metric"].get<std::string>()] = row["value"].get<double>();
  EXPECT_GT(v.at("link_accuracy"), 0.5);
  EXPECT_TRUE(results.dump().find("link_accuracy_unambiguous") != std::string::npos);
  EXPECT_GT(v.at("us_per_estimate"), 0.0);
  EXPECT_GE(v.at("tau_error_rms_nm_joint1"), 0.0);
  EXPECT_GT(v.at("tau_contact_rms_nm_joint1"), v.at("tau_error_rms_nm_joint1"));
  // The confusion matrix: its cells add up to the evaluated events.
  double cells = 0.0;
  for (const auto& [metric, value] : v)
    if (metric.rfind("link_confusion_true", 0) == 0) cells += value;
  EXPECT_EQ(cells, results.at("rows")[0].at("n").get<double>());
  // The point's spread: a share of the events with a spread.
  EXPECT_GE(v.at("point_within_2sd"), 0.0);
  EXPECT_LE(v.at("point_within_2sd"), 1.0);
  std::ifstream in(dir_ / "ev.jsonl");
  std::string line;
  int with_point = 0, with_rise = 0;
  while (std::getline(in, line)) {
    const auto e = nlohmann::json::parse(line);
    EXPECT_EQ(e.at("method"), "surface");
    // No learned models in localize: the hardness is the rise's (hard under 40 ms), or none.
    if (e.contains("rise_s")) {
      EXPECT_EQ(e.at("hardness"), e.at("rise_s").get<double>() < 0.04 ? "hard" : "soft") << line;
      EXPECT_EQ(e.at("hardness_from"), "rise") << line;
    } else {
      EXPECT_TRUE(e.at("hardness").is_null()) << line;
      EXPECT_FALSE(e.contains("hardness_from")) << line;
    }
    if (!e.at("point").is_array()) continue;
    ++with_point;
    // The spread of the points that fit, m (the surface method's posterior mean is on).
    EXPECT_GE(e.at("point_sd").get<double>(), 0.0) << line;
    EXPECT_LT(e.at("point_sd").get<double>(), 1.0) << line;
    // The time the point holds: within the event.
    EXPECT_GE(e.at("t_peak").get<double>(), e.at("t_start").get<double>());
    EXPECT_LE(e.at("t_peak").get<double>(), e.at("t_end").get<double>());
    // How fast its torque rose (10-90 %): no longer than the event had before its peak + 80 ms.
    if (!e.contains("rise_s")) continue;
    ++with_rise;
    EXPECT_GE(e.at("rise_s").get<double>(), 0.0);
    EXPECT_LT(e.at("rise_s").get<double>(),
              e.at("t_end").get<double>() - e.at("t_start").get<double>() + 1.0);
  }
  EXPECT_GT(with_point, 0);
  EXPECT_GT(with_rise, with_point / 2);
  // A user's definition of hard (--hard-rise, ms) is the one the events' hardness follows.
  const std::string all_hard = (dir_ / "hard.jsonl").string();
  ASSERT_EQ(runCli("localize --data " + rec + " --hard-rise 10000 --events " + all_hard).code, 0);
  std::ifstream hard_in(all_hard);
  int hard = 0, rated = 0;
  while (std::getline(hard_in, line)) {
    const auto e = nlohmann::json::parse(line);
    if (!e.contains("rise_s")) continue;
    ++rated;
    hard += e.at("hardness") == "hard" ? 1 : 0;
  }
  EXPECT_EQ(rated, with_rise);
  EXPECT_EQ(hard, rated);
  const auto bad = runCli("localize --data " + rec + " --joint-noise 0.1,0.2");
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--joint-noise: 2 values for a 7-joint robot"), std::string::npos)
      << bad.err;
  EXPECT_EQ(bad.out, "");
  const auto bad_rise = runCli("localize --data " + rec + " --hard-rise -1");
  EXPECT_NE(bad_rise.code, 0);
  EXPECT_NE(bad_rise.err.find("--hard-rise"), std::string::npos) << bad_rise.err;
}

// false-alarms: fitted on one free-motion recording, checked on another; the design rate is
// tiny at the default thresholds, and at thresholds 0.35 of them the detector alarms and the
// design rate says so.
TEST_F(Cli, FalseAlarmsFitsTheAlarmScaleAndChecksIt) {
  const std::string a = (dir_ / "free_a").string(), b = (dir_ / "free_b").string();
  ASSERT_EQ(runCli("simulate --scenario free --duration 40 --seed 1 --out " + a).code, 0);
  ASSERT_EQ(runCli("simulate --scenario free --duration 40 --seed 2 --out " + b).code, 0);
  const auto run = runCli("false-alarms --json --fit " + a + " --data " + b);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("design false-alarm rate"), std::string::npos) << run.err;
  std::map<std::string, double> v = metricValues(run.out);
  EXPECT_EQ(v.at("false_alarms"), 0.0);
  EXPECT_GT(v.at("hours"), 0.009);
  EXPECT_LT(v.at("design_false_alarms_per_hour"), 1.0);
  EXPECT_GT(v.at("blocks_over_0.4_predicted"), 0.0);
  const auto low = runCli("false-alarms --json --fit " + a + " --data " + b +
                          " --thresholds 0.875,0.875,0.7,0.7,0.35,0.35,0.35");
  ASSERT_EQ(low.code, 0) << low.err;
  v = metricValues(low.out);
  EXPECT_GT(v.at("false_alarms"), 0.0);
  EXPECT_GT(v.at("design_false_alarms_per_hour"), 100.0);
}

// localize runs the streaming pipeline; --batch localizes the same events over their recorded
// samples (the evaluation path), --causal-noise lets the stream measure its own noise; both scored
// the same way; --causal-noise refused with the event method and the oracle.
TEST_F(Cli, LocalizeThroughTheStreamAndInBatchLocalizesTheSameEvents) {
  const std::string rec = (dir_ / "rec").string();
  ASSERT_EQ(runCli("synth --out " + rec + " --duration 30 --seed 3 --force-min 40").code, 0);
  const std::string batch_file = (dir_ / "batch.jsonl").string(),
                    stream_file = (dir_ / "stream.jsonl").string();
  const auto batch = runCli("localize --batch --data " + rec + " --events " + batch_file);
  ASSERT_EQ(batch.code, 0) << batch.err;
  const auto stream = runCli("localize --json --data " + rec + " --events " + stream_file);
  ASSERT_EQ(stream.code, 0) << stream.err;
  const auto causal = runCli("localize --causal-noise --data " + rec);
  ASSERT_EQ(causal.code, 0) << causal.err;
  EXPECT_NE(causal.err.find("(causal noise) localize (surface)"), std::string::npos) << causal.err;
  auto lines = [](const std::string& file) {
    std::ifstream in(file);
    std::vector<nlohmann::json> v;
    for (std::string line; std::getline(in, line);) v.push_back(nlohmann::json::parse(line));
    return v;
  };
  const auto b = lines(batch_file), st = lines(stream_file);
  ASSERT_EQ(b.size(), st.size());
  ASSERT_GT(st.size(), 2u);
  int same_link = 0;
  for (size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(b[i].at("t_start"), st[i].at("t_start"));
    EXPECT_EQ(b[i].at("t_end"), st[i].at("t_end"));
    EXPECT_EQ(st[i].at("method"), "surface");
    same_link += b[i].at("link") == st[i].at("link");
  }
  EXPECT_GE(same_link, static_cast<int>(b.size()) - 2);
  const std::map<std::string, double> v = metricValues(stream.out);
  EXPECT_GT(v.at("link_accuracy"), 0.5);
  const auto event = runCli("localize --causal-noise --method event --data " + rec);
  EXPECT_NE(event.code, 0);
  EXPECT_NE(event.err.find("--causal-noise"), std::string::npos) << event.err;
  EXPECT_NE(runCli("localize --causal-noise --oracle-torque --data " + rec).code, 0);
}

// localize --method track: a simulated person's touches (the arm holding its pose, the force's
// direction wandering), each event with its link set and its point in the link's frame, and the
// tracker's cost per sample among the results; refused through the stream.
TEST_F(Cli, LocalizeTrackGivesLinkSetsAndLinkFramePoints) {
  const std::string rec = (dir_ / "touch").string();
  ASSERT_EQ(runCli("simulate --scenario touch --duration 90 --seed 5 --out " + rec).code, 0);
  const std::string events = (dir_ / "track.jsonl").string();
  const auto run = runCli("localize --method track --json --data " + rec + " --events " + events);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("link sets at 0.90"), std::string::npos) << run.err;
  const std::map<std::string, double> v = metricValues(run.out);
  EXPECT_GT(v.at("us_per_sample_median"), 0.0);
  EXPECT_GE(v.at("link_set_coverage"), 0.5);
  std::ifstream in(events);
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    const auto e = nlohmann::json::parse(line);
    EXPECT_EQ(e.at("method"), "track");
    ASSERT_TRUE(e.contains("link_set")) << line;
    ASSERT_FALSE(e.at("link_set").empty());
    EXPECT_EQ(e.at("point_link").size(), 3u);
  }
  EXPECT_GT(lines, 2);
  const auto streaming = runCli("localize --causal-noise --method track --data " + rec);
  EXPECT_NE(streaming.code, 0);
  EXPECT_NE(streaming.err.find("--causal-noise"), std::string::npos) << streaming.err;
}

// localize --method track on two pushes at once: events reported with two contacts carry the
// contract's `contacts` array (ids in the order they began, each with its times) and whether the
// torques can tell them apart; the results count them; --max-contacts 1 turns it off.
TEST_F(Cli, LocalizeTrackReportsTwoContactsAtOnce) {
  const std::string rec = (dir_ / "two").string();
  // 120 s: 6 to 10 observable episodes (the simulation's trajectory differs by compiler).
  ASSERT_EQ(runCli("simulate --scenario two_push --duration 120 --seed 5 --out " + rec).code, 0);
  const std::string events = (dir_ / "two.jsonl").string();
  const auto run = runCli("localize --method track --json --data " + rec + " --events " + events);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.err.find("several contacts:"), std::string::npos) << run.err;
  const std::map<std::string, double> v = metricValues(run.out);
  EXPECT_GE(v.at("several_reported_fraction"), 0.5);
  std::ifstream in(events);
  int two = 0;
  for (std::string line; std::getline(in, line);) {
    const auto e = nlohmann::json::parse(line);
    if (!e.contains("contacts")) continue;
    ++two;
    const auto& c = e.at("contacts");
    ASSERT_EQ(c.size(), 2u) << line;
    EXPECT_EQ(c[0].at("id"), 1);
    EXPECT_EQ(c[1].at("id"), 2);
    for (const char* key : {"link", "point", "force", "t_start", "t_end", "t_peak"})
      EXPECT_TRUE(c[1].contains(key)) << key << " in " << line;
    EXPECT_LE(c[0].at("t_start").get<double>(), c[1].at("t_start").get<double>());
    EXPECT_TRUE(e.at("separable").is_boolean());
    EXPECT_EQ(c[1].at("point").is_null(), !e.at("separable").get<bool>()) << line;
  }
  EXPECT_GE(two, 4);
  const auto off = runCli("localize --method track --max-contacts 1 --data " + rec);
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_EQ(off.out.find("\"contacts\""), std::string::npos);
}

// localize over several recordings: one set of rows per scenario, the recordings combined
// (counts add up, the figures are over all events), and each event names its recording.
TEST_F(Cli, LocalizeCombinesTheRecordingsOfAScenario) {
  std::vector<std::string> recs;
  for (const char* seed : {"3", "4"}) {
    recs.push_back((dir_ / (std::string("rec") + seed)).string());
    ASSERT_EQ(
        runCli("synth --out " + recs.back() + " --duration 30 --force-min 40 --seed " + seed).code,
        0);
  }
  auto rowsOf = [](const std::string& out) {
    std::map<std::string, std::pair<double, long>> v;  // metric -> (value, n)
    const auto results = nlohmann::json::parse(out);
    for (const auto& row : results.at("rows"))
      if (row["method"] == "surface" && row["value"].is_number())
        v[row["metric"].get<std::string>()] = {row["value"].get<double>(), row["n"].get<long>()};
    return v;
  };
  const auto one = runCli("localize --json --data " + recs[0]);
  const auto two = runCli("localize --json --data " + recs[1]);
  const auto both = runCli("localize --json --data " + recs[0] + " " + recs[1] + " --events " +
                           (dir_ / "ev.jsonl").string());
  ASSERT_EQ(both.code, 0) << both.err;
  const auto a = rowsOf(one.out), b = rowsOf(two.out), ab = rowsOf(both.out);
  const auto [acc_a, n_a] = a.at("link_accuracy");
  const auto [acc_b, n_b] = b.at("link_accuracy");
  EXPECT_EQ(ab.at("link_accuracy").second, n_a + n_b);
  EXPECT_NEAR(ab.at("link_accuracy").first, (acc_a * n_a + acc_b * n_b) / (n_a + n_b), 1e-9);
  const auto [rms_a, m_a] = a.at("rmse_point_cm");
  const auto [rms_b, m_b] = b.at("rmse_point_cm");
  EXPECT_NEAR(ab.at("rmse_point_cm").first,
              std::sqrt((rms_a * rms_a * m_a + rms_b * rms_b * m_b) / (m_a + m_b)), 1e-6);
  EXPECT_NE(both.err.find("2 recordings"), std::string::npos) << both.err;
  std::ifstream in(dir_ / "ev.jsonl");
  std::string line;
  std::map<std::string, int> per_recording;
  while (std::getline(in, line)) ++per_recording[nlohmann::json::parse(line).at("recording")];
  EXPECT_EQ(per_recording.size(), 2u);
  EXPECT_GT(per_recording[recs[0]], 0);
  // Leave one recording out: each localized with a calibration fitted on the other.
  const auto held =
      runCli("localize --json --calibrate-held-out --data " + recs[0] + " " + recs[1]);
  ASSERT_EQ(held.code, 0) << held.err;
  EXPECT_NE(held.err.find("calibrating without " + recs[0]), std::string::npos) << held.err;
  EXPECT_NE(held.err.find("calibrating without " + recs[1]), std::string::npos) << held.err;
  EXPECT_EQ(rowsOf(held.out).at("link_accuracy").second, n_a + n_b);
  const auto alone = runCli("localize --calibrate-held-out --data " + recs[0]);
  EXPECT_NE(alone.code, 0);
  EXPECT_NE(alone.err.find("needs two or more --data recordings"), std::string::npos) << alone.err;
  // A missing recording among several is named, and nothing is written.
  const auto bad = runCli("localize --data " + recs[0] + " " + (dir_ / "nope").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("nope"), std::string::npos) << bad.err;
  EXPECT_EQ(bad.out, "");
}

// localize --relative-noise-held-out: each recording's events are those of a plain run with the
// value chosen on the other recordings, and the choice is printed with its scores.
TEST_F(Cli, LocalizeChoosesTheRelativeNoiseOnTheOtherRecordings) {
  std::vector<std::string> recs;
  for (const char* seed : {"3", "4", "5"}) {
    recs.push_back((dir_ / (std::string("rec") + seed)).string());
    ASSERT_EQ(
        runCli("synth --out " + recs.back() + " --duration 30 --force-min 40 --seed " + seed).code,
        0);
  }
  const auto held = runCli("localize --relative-noise-held-out 0,0.5 --data " + recs[0] + " " +
                           recs[1] + " " + recs[2]);
  ASSERT_EQ(held.code, 0) << held.err;
  // The held-out run's events by recording, without the tag.
  std::map<std::string, std::vector<nlohmann::json>> events;
  std::istringstream lines(held.out);
  for (std::string line; std::getline(lines, line);) {
    auto j = nlohmann::json::parse(line);
    const std::string rec = j.at("recording");
    j.erase("recording");
    events[rec].push_back(j);
  }
  for (const std::string& rec : recs) {
    const std::string tag = "localize: " + rec + ": relative noise ";
    const size_t at = held.err.find(tag);
    ASSERT_NE(at, std::string::npos) << held.err;
    const std::string chosen =
        held.err.substr(at + tag.size(), held.err.find(' ', at + tag.size()) - at - tag.size());
    ASSERT_TRUE(chosen == "0" || chosen == "0.5") << chosen;
    const auto plain = runCli("localize --relative-noise " + chosen + " --data " + rec);
    ASSERT_EQ(plain.code, 0) << plain.err;
    std::vector<nlohmann::json> expected;
    std::istringstream plain_lines(plain.out);
    for (std::string line; std::getline(plain_lines, line);)
      expected.push_back(nlohmann::json::parse(line));
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(events[rec], expected) << rec << " at " << chosen;
  }
  // Refused: one recording, or a fixed value beside the choice.
  const auto alone = runCli("localize --relative-noise-held-out 0,0.5 --data " + recs[0]);
  EXPECT_NE(alone.code, 0);
  EXPECT_NE(alone.err.find("needs two or more --data recordings"), std::string::npos) << alone.err;
  const auto both = runCli("localize --relative-noise 0.1 --relative-noise-held-out 0,0.5 --data " +
                           recs[0] + " " + recs[1]);
  EXPECT_NE(both.code, 0);
  EXPECT_EQ(both.out, "");
  const auto negative =
      runCli("localize --relative-noise-held-out 0,-1 --data " + recs[0] + " " + recs[1]);
  EXPECT_NE(negative.code, 0);
  EXPECT_NE(negative.err.find("-1"), std::string::npos) << negative.err;
  // An unlabelled recording is refused, naming its meta.json, before any recording is
  // localized (no candidate's pass starts), and nothing is written.
  const fs::path bare = dir_ / "bare";
  std::vector<std::string> rows;
  for (int i = 0; i < 300; ++i)
    rows.push_back(std::to_string(0.01 * i) + ",1,0,0,0,0,0,0,0,0,0,0,0,0,0,0");
  writeBareRecording(bare, rows);
  const fs::path held_events = dir_ / "held.jsonl";
  const auto unlabelled = runCli("localize --relative-noise-held-out 0,0.5 --events " +
                                 held_events.string() + " --data " + recs[0] + " " + bare.string());
  EXPECT_NE(unlabelled.code, 0);
  EXPECT_NE(unlabelled.err.find((bare / "meta.json").string()), std::string::npos)
      << unlabelled.err;
  EXPECT_EQ(unlabelled.err.find("relative noise 0 ("), std::string::npos) << unlabelled.err;
  EXPECT_EQ(unlabelled.out, "");
  EXPECT_FALSE(fs::exists(held_events));
}

// calibrate on free motion, then detect with it; a bad calibration file is named, and no
// output is written.
TEST_F(Cli, CalibrateThenDetectWithTheCalibration) {
  const std::string free = (dir_ / "free").string(), rec = (dir_ / "rec").string();
  ASSERT_EQ(
      runCli("simulate --scenario free --duration 40 --rate 200 --payload 1 --out " + free).code,
      0);
  ASSERT_EQ(
      runCli("simulate --scenario mixed --duration 40 --rate 200 --payload 1 --seed 4 --out " + rec)
          .code,
      0);
  const std::string cal = (dir_ / "cal.json").string();
  const auto c = runCli("calibrate --data " + free + " --out " + cal);
  ASSERT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("held out"), std::string::npos) << c.out;
  const auto j = nlohmann::json::parse(test::slurp(cal));
  EXPECT_EQ(j.at("format"), "proprio-calibration");
  EXPECT_EQ(j.at("robot"), "iiwa14");
  // With the unknown 1 kg payload the uncorrected observer sits over the thresholds from the
  // start; calibrated, the detector finds contacts and few false alarms.
  auto figures = [&](const std::string& extra) {
    const auto r = runCli("detect --data " + rec + " --json " + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    std::map<std::string, double> v;
    const auto j =
        nlohmann::json::parse(r.out);  // kept: a range-for over a temporary's member dangles
    for (const auto& row : j.at("rows"))
      if (row["value"].is_number()) v[row["metric"].get<std::string>()] = row["value"];
    return v;
  };
  const auto raw = figures(""), calibrated = figures("--calibration " + cal);
  EXPECT_GT(calibrated.at("accuracy"), raw.at("accuracy") + 0.1);
  EXPECT_GT(calibrated.at("event_recall"), 0.5);
  // Missing, and for another robot: named, nothing written.
  const auto missing =
      runCli("detect --data " + rec + " --calibration " + (dir_ / "no.json").string() +
             " --events " + (dir_ / "ev.jsonl").string());
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("no.json"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir_ / "ev.jsonl"));
  const auto other = runCli("detect --data " + rec + " --robot panda --calibration " + cal);
  EXPECT_NE(other.code, 0);
}

TEST_F(Cli, BadRecordingFailsCleanlyWithoutPartialOutput) {
  const fs::path rec = dir_ / "bad";
  writeBareRecording(rec,
                     {"0,1,0,0,0,0,0,0,0,0,0,0,0,0,0,0", "0.01,1,0,0,0,0,0,0,0,0,0,0,0,0,0,x"});
  const fs::path events = dir_ / "events.jsonl";
  const auto r = runCli("detect --data " + rec.string() + " --events " + events.string());
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("samples.csv:3:16"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'tau7'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(events));
}

TEST_F(Cli, WrongRobotForTheRecordingIsNamed) {
  const std::string rec = (dir_ / "rec").string();
  ASSERT_EQ(runCli("synth --out " + rec + " --duration 2").code, 0);
  const auto r = runCli("detect --data " + rec + " --robot /nowhere/arm.urdf");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("/nowhere/arm.urdf"), std::string::npos) << r.err;
  const auto t = runCli("detect --data " + rec + " --thresholds 1,2,3");
  EXPECT_NE(t.code, 0);
  EXPECT_NE(t.err.find("3 values given"), std::string::npos) << t.err;
}

TEST_F(Cli, SameSeedGivesIdenticalFiles) {
  const std::string a = (dir_ / "a").string(), b = (dir_ / "b").string(), c = (dir_ / "c").string();
  ASSERT_EQ(runCli("synth --out " + a + " --duration 5 --seed 9").code, 0);
  ASSERT_EQ(runCli("synth --out " + b + " --duration 5 --seed 9").code, 0);
  ASSERT_EQ(runCli("synth --out " + c + " --duration 5 --seed 10").code, 0);
  EXPECT_EQ(test::slurp(dir_ / "a" / "samples.csv"), test::slurp(dir_ / "b" / "samples.csv"));
  EXPECT_EQ(test::slurp(dir_ / "a" / "meta.json"), test::slurp(dir_ / "b" / "meta.json"));
  EXPECT_NE(test::slurp(dir_ / "a" / "samples.csv"), test::slurp(dir_ / "c" / "samples.csv"));
}

TEST_F(Cli, UnknownRobotInARecordingIsNamed) {
  const std::string rec = (dir_ / "rec").string();
  ASSERT_EQ(runCli("synth --out " + rec + " --duration 1").code, 0);
  std::string meta = test::slurp(dir_ / "rec" / "meta.json");
  meta.replace(meta.find("\"iiwa14\""), 8, "\"ur5\"");
  std::ofstream(dir_ / "rec" / "meta.json") << meta;
  const auto r = runCli("detect --data " + rec);
  EXPECT_NE(r.code, 0);
  EXPECT_TRUE(r.out.empty());
  EXPECT_NE(r.err.find("unknown robot 'ur5'"), std::string::npos) << r.err;
}

TEST_F(Cli, MissingRecordingIsNamed) {
  const auto r = runCli("detect --data " + (dir_ / "none").string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("not a directory"), std::string::npos) << r.err;
}

TEST_F(Cli, DemoPrintsDetectionsAndTheComparison) {
  const auto r = runCli("demo --duration 20");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("collision: link"), std::string::npos);
  EXPECT_NE(r.out.find("Comparison with ground truth"), std::string::npos);
  EXPECT_NE(r.out.find("false alarms"), std::string::npos);
  // Where and how hard, per collision and summed up against the truth.
  EXPECT_NE(r.out.find("where (surface method, at the torque peak"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" m +- "), std::string::npos) << r.out;  // the point's spread
  EXPECT_NE(r.out.find("point error median"), std::string::npos) << r.out;
}

// demo --react: the closed loop runs and says what the contacts did; a reaction lowers the
// force-time integral the same seed's open loop has (physics: the simulator's own forces).
TEST_F(Cli, DemoReactsInClosedLoop) {
  auto integral = [&](const std::string& strategy) {
    const auto r = runCli("demo --duration 30 --seed 2 --report \"\" --react " + strategy);
    EXPECT_EQ(r.code, 0) << r.err;
    const size_t at = r.out.find("force-time integral median ");
    EXPECT_NE(at, std::string::npos) << r.out;
    EXPECT_NE(r.out.find("closed loop: the " + strategy + " reaction drives"), std::string::npos);
    return at == std::string::npos ? 0.0 : std::stod(r.out.substr(at + 27));
  };
  const double stop = integral("stop"), none = integral("none");
  EXPECT_GT(none, 0.0);
  EXPECT_LT(stop, none);
  EXPECT_NE(runCli("demo --duration 1 --react dodge").code, 0);
}

// react-eval --classes on a robot without a shipped model set (the Panda): each event's
// hardness comes from its rise, as in the ROS node, and the policy acts on it. A stop holds the
// arm where it hit (one contact in the minute); a policy giving every hardness no reaction ends
// each stop once its rise is measured, so the arm goes on along its plan and meets the posts
// again. Without --classes the policy sees nothing and no contact is classified.
TEST_F(Cli, ReactEvalClassifiesByTheRiseWithoutAModelSet) {
  auto figures = [&](const std::string& extra) {
    const auto r = runCli(
        "react-eval --robot panda --scenarios hard_static --strategies stop --duration 60 "
        "--seed 2 --json --policy hardness=hard:none hardness=soft:none " +
        extra);
    EXPECT_EQ(r.code, 0) << r.err;
    std::map<std::string, double> v;
    if (r.code != 0) return v;
    const auto j = nlohmann::json::parse(r.out);
    for (const auto& row : j.at("rows"))
      if (row["value"].is_number()) v[row["metric"].get<std::string>()] = row["value"];
    return v;
  };
  const auto with = figures("--classes"), without = figures("");
  ASSERT_GT(with.count("contacts"), 0u);
  ASSERT_GT(without.count("contacts"), 0u);
  auto classified = [](const std::map<std::string, double>& v) {
    return v.at("contacts_classified_hard") + v.at("contacts_classified_soft");
  };
  EXPECT_GE(classified(with), 0.8 * with.at("contacts"))
      << classified(with) << " of " << with.at("contacts");
  EXPECT_EQ(classified(without), 0.0);
  EXPECT_GE(with.at("contacts"), 3.0 * without.at("contacts"))
      << with.at("contacts") << " contacts with the classes, " << without.at("contacts")
      << " without";
}

}  // namespace
}  // namespace proprio
