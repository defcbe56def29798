#include "proprio/core/recording.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <fstream>

#include "proprio/core/error.h"
#include "proprio/core/robot_model.h"
#include "proprio/sim/synthetic.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;

class RecordingFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("proprio_rec_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void writeMeta(int joints = 2, bool labelled = false) {
    std::ofstream(dir_ / "meta.json")
        << R"({"format":"proprio-recording","version":1,"robot":"iiwa14","joints":)" << joints
        << R"(,"rate_hz":100,"source":"robot","scenario":"test","seed":null,"labelled":)"
        << (labelled ? "true" : "false") << "}";
  }
  void writeCsv(const std::string& text) { std::ofstream(dir_ / "samples.csv") << text; }

  // The error message of loading the recording (fails the test if it loads).
  std::string loadError() {
    try {
      Recording::load(dir_.string());
    } catch (const Error& e) {
      return e.what();
    }
    ADD_FAILURE() << "expected an error";
    return "";
  }
  fs::path dir_;
};

constexpr const char* kHeader2 = "t,traj,q1,q2,dq1,dq2,tau1,tau2\n";

TEST_F(RecordingFiles, LoadsAValidRecordingWithEmptyVelocity) {
  writeMeta();
  writeCsv(std::string(kHeader2) + "0.0,1,0.1,0.2,,,1,2\n0.01,1,0.1,0.2,0.5,0.6,1,2\n");
  const Recording r = Recording::load(dir_.string());
  ASSERT_EQ(r.samples.size(), 2u);
  EXPECT_FALSE(r.samples[0].has_dq);
  EXPECT_TRUE(r.samples[1].has_dq);
  EXPECT_DOUBLE_EQ(r.samples[1].dq[1], 0.6);
  EXPECT_FALSE(r.samples[0].has_tau_ext_robot);
}

TEST_F(RecordingFiles, MalformedNumberNamesFileLineColumnAndValue) {
  writeMeta();
  writeCsv(std::string(kHeader2) + "0.0,1,0.1,0.2,0,0,1,2\n0.01,1,0.1,abc,0,0,1,2\n");
  const std::string msg = loadError();
  EXPECT_NE(msg.find("samples.csv:3:4"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'q2'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'abc'"), std::string::npos) << msg;
}

TEST_F(RecordingFiles, NanIsRejected) {
  writeMeta();
  writeCsv(std::string(kHeader2) + "0.0,1,0.1,0.2,0,0,nan,2\n");
  const std::string msg = loadError();
  EXPECT_NE(msg.find("samples.csv:2:7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a finite number"), std::string::npos) << msg;
}

TEST_F(RecordingFiles, NonIncreasingTimeIsRejected) {
  writeMeta();
  writeCsv(std::string(kHeader2) + "0.0,1,0,0,0,0,0,0\n0.02,1,0,0,0,0,0,0\n0.02,1,0,0,0,0,0,0\n");
  const std::string msg = loadError();
  EXPECT_NE(msg.find("samples.csv:4:1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("strictly increase"), std::string::npos) << msg;
}

TEST_F(RecordingFiles, WrongJointCountIsRejected) {
  writeMeta(3);
  writeCsv(std::string(kHeader2) + "0.0,1,0,0,0,0,0,0\n");
  const std::string msg = loadError();
  EXPECT_NE(msg.find("missing column 'q3'"), std::string::npos) << msg;
}

TEST_F(RecordingFiles, ExtraJointColumnsAreRejected) {
  writeMeta(1);
  writeCsv("t,traj,q1,q2,tau1,tau2\n0,1,0,0,0,0\n");
  EXPECT_NE(loadError().find("'q2' present but meta.json says joints = 1"), std::string::npos);
}

TEST_F(RecordingFiles, RaggedRowIsRejected) {
  writeMeta();
  writeCsv(std::string(kHeader2) + "0.0,1,0,0,0,0,0\n");
  const std::string msg = loadError();
  EXPECT_NE(msg.find("samples.csv:2: 7 fields, the header has 8"), std::string::npos) << msg;
}

TEST_F(RecordingFiles, PartlyEmptyVelocityIsRejected) {
  writeMeta();
  writeCsv(std::string(kHeader2) + "0.0,1,0,0,0.1,,0,0\n");
  const std::string msg = loadError();
  EXPECT_NE(msg.find("(column 'dq2')"), std::string::npos) << msg;
}

TEST_F(RecordingFiles, BadMetaIsNamed) {
  std::ofstream(dir_ / "meta.json") << R"({"format":"proprio-recording","version":2})";
  writeCsv(kHeader2);
  const std::string msg = loadError();
  EXPECT_NE(msg.find("meta.json: key 'version' must be 1"), std::string::npos) << msg;
  std::ofstream(dir_ / "meta.json") << "{not json";
  EXPECT_NE(loadError().find("malformed JSON"), std::string::npos);
  fs::remove(dir_ / "meta.json");
  EXPECT_NE(loadError().find("cannot open"), std::string::npos);
}

TEST_F(RecordingFiles, LabelledValuesAreChecked) {
  writeMeta(2, true);
  writeCsv("t,traj,q1,q2,tau1,tau2,contact,link,event,hardness\n0,1,0,0,0,0,1,3,1,hard\n");
  EXPECT_NE(loadError().find("(column 'link'): must be in 0..2, got 3"), std::string::npos);
  writeCsv("t,traj,q1,q2,tau1,tau2,contact,link,event,hardness\n0,1,0,0,0,0,1,2,1,squishy\n");
  EXPECT_NE(loadError().find("unknown value 'squishy'"), std::string::npos);
}

// What other tools write loads as the plain file does: R's write.csv (a byte-order mark, CRLF, a
// quoted header and row names, quoted words, NA), numpy's savetxt (nan for none), spaces after
// the commas, a quoted cell holding commas and quotes in a column proprio does not read.
TEST_F(RecordingFiles, FilesOfOtherToolsLoadAsThePlainFile) {
  writeMeta(2, true);
  writeCsv(
      "t,traj,q1,q2,dq1,dq2,tau1,tau2,tau_ext_robot1,tau_ext_robot2,contact,link,event,px,py,pz,"
      "hardness\n"
      "0,1,0.1,0.2,,,1,2,,,0,0,0,,,,\n"
      "0.01,1,0.1,0.25,0.5,0.6,1,2,0.3,0.4,1,2,1,0.5,0,0.3,hard\n");
  const Recording plain = Recording::load(dir_.string());
  const std::string r_style =
      "\xEF\xBB\xBF\"\",\"t\",\"traj\",\"q1\",\"q2\",\"dq1\",\"dq2\",\"tau1\",\"tau2\","
      "\"tau_ext_robot1\",\"tau_ext_robot2\",\"contact\",\"link\",\"event\",\"px\",\"py\",\"pz\","
      "\"hardness\"\r\n"
      "\"1\",0,1,0.1,0.2,NA,NA,1,2,NA,NA,0,0,0,NA,NA,NA,NA\r\n"
      "\"2\",0.01,1,0.1,0.25,0.5,0.6,1,2,0.3,0.4,1,2,1,0.5,0,0.3,\"hard\"\r\n";
  const std::string numpy_style =
      "t, traj, q1, q2, dq1, dq2, tau1, tau2, tau_ext_robot1, tau_ext_robot2, contact, link, "
      "event, px, py, pz, hardness, note\n"
      "0.0, 1, 1e-1, 2e-1, nan, nan, 1, 2, NaN, NaN, 0, 0, 0, nan, nan, nan, , \"a, \"\"b\"\"\"\n"
      "1e-2, 1, 0.1, 0.25, 0.5, 0.6, 1, 2, 0.3, 0.4, 1, 2, 1, 0.5, 0, 0.3, hard, \"\"\n";
  for (const std::string& text : {r_style, numpy_style}) {
    writeCsv(text);
    const Recording r = Recording::load(dir_.string());
    ASSERT_EQ(r.samples.size(), 2u) << text;
    for (size_t i = 0; i < 2; ++i) {
      EXPECT_EQ(r.samples[i].t, plain.samples[i].t);
      EXPECT_EQ(r.samples[i].q, plain.samples[i].q);
      EXPECT_EQ(r.samples[i].has_dq, plain.samples[i].has_dq);
      EXPECT_EQ(r.samples[i].has_tau_ext_robot, plain.samples[i].has_tau_ext_robot);
      EXPECT_EQ(r.truth[i].has_point, plain.truth[i].has_point);
      EXPECT_EQ(r.truth[i].hardness, plain.truth[i].hardness);
      EXPECT_EQ(r.truth[i].link, plain.truth[i].link);
    }
    EXPECT_EQ(r.samples[1].dq, plain.samples[1].dq);
    EXPECT_EQ(r.samples[1].tau_ext_robot, plain.samples[1].tau_ext_robot);
    EXPECT_EQ(r.truth[1].point, plain.truth[1].point);
  }
}

// Quoting that breaks the line, a word for "none" where a value is required, and a group with
// a value for one joint and none for the other are named with their line and column.
TEST_F(RecordingFiles, BadQuotingAndMissingRequiredValuesAreNamed) {
  writeMeta();
  writeCsv(std::string(kHeader2) + "0,1,0,0,0,0,0,0\n0.01,1,0,\"0,0,0,0,0\n");
  std::string msg = loadError();
  EXPECT_NE(msg.find("samples.csv:3:4: a quoted field is not closed"), std::string::npos) << msg;
  writeCsv(std::string(kHeader2) + "0,1,0,\"0\"x,0,0,0,0\n");
  msg = loadError();
  EXPECT_NE(msg.find("samples.csv:2:4: text after a quoted field"), std::string::npos) << msg;
  writeCsv(std::string(kHeader2) + "0,1,NA,0,0,0,0,0\n");
  msg = loadError();
  EXPECT_NE(msg.find("samples.csv:2:3 (column 'q1'): 'NA' is not a number"), std::string::npos)
      << msg;
  writeCsv(std::string(kHeader2) + "0,1,0,0,0.5,nan,0,0\n");
  msg = loadError();
  EXPECT_NE(msg.find("samples.csv:2:6 (column 'dq2')"), std::string::npos) << msg;
}

TEST_F(RecordingFiles, SaveThenLoadGivesTheSameSamples) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 3.0;
  so.rate_hz = 200.0;
  so.push_interval_s = 0.5;
  const Recording a = makeSyntheticRecording(model, "iiwa14", so);
  a.save((dir_ / "rec").string());
  EXPECT_FALSE(fs::exists(dir_ / "rec" / ".samples.csv.tmp"));
  const Recording b = Recording::load((dir_ / "rec").string());
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(b.meta.seed, a.meta.seed);
  EXPECT_TRUE(b.meta.labelled);
  bool any_contact = false;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    // Shortest round-trip formatting: bit-exact.
    ASSERT_EQ(a.samples[i].t, b.samples[i].t);
    ASSERT_EQ(a.samples[i].q, b.samples[i].q);
    ASSERT_EQ(a.samples[i].dq, b.samples[i].dq);
    ASSERT_EQ(a.samples[i].tau, b.samples[i].tau);
    ASSERT_EQ(a.samples[i].tau_ext_robot, b.samples[i].tau_ext_robot);
    ASSERT_EQ(a.truth[i].contact, b.truth[i].contact);
    ASSERT_EQ(a.truth[i].event, b.truth[i].event);
    ASSERT_EQ(a.truth[i].force, b.truth[i].force);
    ASSERT_EQ(a.truth[i].s, b.truth[i].s);
    any_contact = any_contact || b.truth[i].contact;
  }
  EXPECT_TRUE(any_contact);
}

// Several contacts (DATASET.md §4): link_2 … fz_2 and the ids load, save and load again; a
// second contact with a link but no force is named; files without them keep their columns.
TEST_F(RecordingFiles, SeveralContactsRoundTripAndAreChecked) {
  writeMeta(2, true);
  const std::string header =
      "t,traj,q1,q2,tau1,tau2,contact,n_contacts,link,px,py,pz,fx,fy,fz,event,link_2,px_2,py_2,"
      "pz_2,fx_2,fy_2,fz_2,contact_id,contact_id_2\n";
  writeCsv(header +
           "0,1,0,0,0,0,1,2,2,0.1,0.2,0.3,0,0,-30,1,1,0.4,0.5,0.6,10,0,0,2,1\n"
           "0.01,1,0,0,0,0,1,1,2,0.1,0.2,0.3,0,0,-20,1,,,,,,,,2,\n");
  const Recording a = Recording::load(dir_.string());
  ASSERT_EQ(a.truth.size(), 2u);
  ASSERT_EQ(a.truth[0].further.size(), 1u);
  EXPECT_EQ(a.truth[0].contact_id, 2);
  EXPECT_EQ(a.truth[0].further[0].link, 1);
  EXPECT_EQ(a.truth[0].further[0].id, 1);
  EXPECT_EQ(a.truth[0].further[0].point, Eigen::Vector3d(0.4, 0.5, 0.6));
  EXPECT_EQ(a.truth[0].further[0].force, Eigen::Vector3d(10, 0, 0));
  EXPECT_TRUE(a.truth[1].further.empty());
  a.save((dir_ / "again").string());
  std::ifstream in(dir_ / "again" / "samples.csv");
  std::string first_line;
  std::getline(in, first_line);
  EXPECT_NE(first_line.find(",link_2,px_2,py_2,pz_2,fx_2,fy_2,fz_2,contact_id,contact_id_2"),
            std::string::npos)
      << first_line;
  const Recording b = Recording::load((dir_ / "again").string());
  ASSERT_EQ(b.truth[0].further.size(), 1u);
  EXPECT_EQ(b.truth[0].further[0].force, a.truth[0].further[0].force);
  EXPECT_EQ(b.truth[0].further[0].id, 1);
  EXPECT_EQ(b.truth[1].contact_id, 2);

  writeCsv(header + "0,1,0,0,0,0,1,2,2,0.1,0.2,0.3,0,0,-30,1,1,0.4,0.5,0.6,,,,2,1\n");
  EXPECT_NE(loadError().find(":2:17 (column 'link_2'): contact 2 has a link but no point"),
            std::string::npos);
  writeCsv(header + "0,1,0,0,0,0,1,2,2,0.1,0.2,0.3,0,0,-30,1,3,0.4,0.5,0.6,1,0,0,2,1\n");
  EXPECT_NE(loadError().find("(column 'link_2'): must be in 1..2, got 3"), std::string::npos);
}

// meta.json's randomization (an extension) goes out and comes back; a value that is not a number
// is named.
TEST(RecordingMeta, RandomizationRoundTripsAndBadValuesAreNamed) {
  RecordingMeta m;
  m.scenario = "mixed";
  m.randomization = {{"force_scale", 0.75}, {"stiffness", 250.0}};
  const RecordingMeta back = RecordingMeta::fromJson(m.toJson(), "meta.json");
  EXPECT_EQ(back.randomization, m.randomization);
  EXPECT_TRUE(RecordingMeta::fromJson(RecordingMeta{}.toJson(), "m").randomization.empty());
  std::string text = m.toJson();
  text.replace(text.find("0.75"), 4, "\"x\"");
  try {
    RecordingMeta::fromJson(text, "dir/meta.json");
    FAIL() << "accepted a string";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("dir/meta.json: key 'randomization'.force_scale"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace proprio
