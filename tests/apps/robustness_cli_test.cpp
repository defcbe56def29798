// The CLI on bad input and faults, as a careful user and a tester try them: a clear error and a
// non-zero exit, never a crash, an exit 0 with invalid output, a destroyed input or a left-over
// temporary file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "apps/cli_helpers.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;
using test::runCli;
using test::slurp;

class CliRobustness : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("proprio_cli_robust_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    rec_ = (root_ / "rec").string();
    ASSERT_EQ(runCli("synth --out " + rec_ + " --duration 12 --seed 3 --force-min 40").code, 0);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  void SetUp() override {
    dir_ = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::create_directories(dir_);
  }
  // Names in dir_ (temporary files included).
  std::vector<std::string> entries() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  // A fresh copy of the recording inside dir_.
  std::string copyOfRecording() const {
    const fs::path to = dir_ / "rec";
    fs::copy(rec_, to, fs::copy_options::recursive);
    return to.string();
  }
  static fs::path root_;
  static std::string rec_;
  fs::path dir_;
};
fs::path CliRobustness::root_;
std::string CliRobustness::rec_;

TEST_F(CliRobustness, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const std::string rec = copyOfRecording();
  const std::string before = slurp(fs::path(rec) / "samples.csv");
  const auto r = runCli("detect --data " + rec + " --events " + rec + "/samples.csv");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("would destroy the input"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(fs::path(rec) / "samples.csv"), before);
  EXPECT_EQ(runCli("localize --data " + rec + " --events " + rec + "/meta.json").code, 2);
  EXPECT_EQ(runCli("calibrate --data " + rec + " --out " + rec + "/samples.csv").code, 2);
  EXPECT_EQ(slurp(fs::path(rec) / "samples.csv"), before);
}

TEST_F(CliRobustness, OutputsThroughLinksAndDevices) {
  { std::ofstream(dir_ / "real.jsonl") << "old"; }
  fs::create_symlink("real.jsonl", dir_ / "link.jsonl");
  ASSERT_EQ(runCli("detect --data " + rec_ + " --events " + (dir_ / "link.jsonl").string()).code,
            0);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link.jsonl")));
  EXPECT_NE(slurp(dir_ / "real.jsonl").find("\"t_start\""), std::string::npos);
  // /dev/stdout is written through: the events reach the command's stdout.
  const auto out = runCli("detect --data " + rec_ + " --json --events /dev/stdout");
  EXPECT_EQ(out.code, 0) << out.err;
  EXPECT_NE(out.out.find("\"t_start\""), std::string::npos);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status("/dev/stdout")) ||
              fs::is_character_file("/dev/stdout"));
  // A device that fails, and a directory as the target.
  const auto full = runCli("detect --data " + rec_ + " --events /dev/full");
  EXPECT_EQ(full.code, 2);
  EXPECT_NE(full.err.find("/dev/full: write failed"), std::string::npos) << full.err;
  fs::create_directories(dir_ / "d");
  EXPECT_EQ(runCli("detect --data " + rec_ + " --events " + (dir_ / "d").string()).code, 2);
  EXPECT_EQ(entries(), (std::vector<std::string>{"d", "link.jsonl", "real.jsonl"}));
}

// A full disk, as a file size limit (SIGXFSZ ignored, so writes fail with EFBIG): every writer
// exits non-zero, the old output stays and no temporary file is left.
TEST_F(CliRobustness, AFullDiskFailsEveryWriterCleanly) {
  { std::ofstream(dir_ / "ev.jsonl") << "old"; }
  const std::string limit = "sh -c 'ulimit -f 2; trap \"\" XFSZ; exec \"$0\" \"$@\"' ";
  auto limited = [&](const std::string& args) {
    const std::string cmd =
        limit + PROPRIO_CLI + " " + args + " >/dev/null 2>" + (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    const std::string err = slurp(dir_ / "err.txt");
    fs::remove(dir_ / "err.txt");
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, err);
  };
  const auto [code, err] =
      limited("detect --data " + rec_ + " --trace " + (dir_ / "ev.jsonl").string());
  EXPECT_EQ(code, 2) << err;
  EXPECT_NE(err.find("write failed"), std::string::npos) << err;
  EXPECT_EQ(slurp(dir_ / "ev.jsonl"), "old");
  EXPECT_EQ(limited("synth --duration 5 --out " + (dir_ / "s").string()).first, 2);
  EXPECT_EQ(limited("simulate --duration 2 --out " + (dir_ / "m").string()).first, 2);
  for (const auto& e : fs::recursive_directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(CliRobustness, OptionsOutOfRangeAreRefusedUpFront) {
  const std::string out = (dir_ / "o").string();
  for (const std::string args :
       {"simulate --torque-noise nan --duration 1", "simulate --seed 18446744073709551616",
        "simulate --duration 0", "simulate --friction 1", "synth --duration 1e12",
        "simulate --stiffness -5 --duration 1"}) {
    const auto r = runCli(args + " --out " + out);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
  for (const std::string args :
       {"localize --friction -1", "thresholds --margin -2", "detect --acc-cutoff 600",
        "detect --thresholds 1,2,nan,1,1,1,1", "calibrate --holdout 2 --out x.json"}) {
    const auto r = runCli(args + " --data " + rec_);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(
        r.err.find(args.substr(args.find("--"), args.find(' ', args.find("--")) - args.find("--"))),
        std::string::npos)
        << args << ": " << r.err;
  }
  // A recording too short to hold a sample is not written, and says so.
  const auto r = runCli("simulate --duration 0.0005 --out " + out);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("no samples"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(fs::path(out) / "samples.csv"));
}

TEST_F(CliRobustness, AnAbsurdSampleIsFlaggedAndDoesNotBlindTheDetector) {
  const std::string rec = copyOfRecording();
  const auto clean = runCli("detect --data " + rec);
  ASSERT_EQ(clean.code, 0);
  std::string csv = slurp(fs::path(rec) / "samples.csv");
  // Row 3000: its dq3 (column 12) becomes 1e160.
  size_t at = 0;
  for (int line = 0; line < 3000; ++line) at = csv.find('\n', at) + 1;
  size_t col = at;
  for (int c = 0; c < 11; ++c) col = csv.find(',', col) + 1;
  csv.replace(col, csv.find(',', col) - col, "1e160");
  { std::ofstream(fs::path(rec) / "samples.csv", std::ios::binary) << csv; }
  const auto v = runCli("validate " + rec);
  EXPECT_EQ(v.code, 1);
  EXPECT_NE(v.out.find("dq3 = 1e+160"), std::string::npos) << v.out;
  const auto d = runCli("detect --data " + rec);
  EXPECT_EQ(d.code, 0);
  EXPECT_EQ(d.out, clean.out);  // the same events as without it
  EXPECT_NE(d.err.find("1 samples rejected"), std::string::npos) << d.err;
}

TEST_F(CliRobustness, RecordingsOfTwoRobotsAreRefusedByCalibrate) {
  const std::string panda = (dir_ / "panda").string();
  ASSERT_EQ(runCli("synth --robot panda --duration 3 --out " + panda).code, 0);
  const auto r =
      runCli("calibrate --data " + rec_ + " " + panda + " --out " + (dir_ / "cal.json").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("differs from the first recording"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "cal.json"));
}

// A model set whose files are swapped or whose model.json is damaged: refused with the file
// named (the MLP's reader on the regression's file crashed evaluate).
TEST_F(CliRobustness, ADamagedModelSetIsRefusedWithTheFileNamed) {
  const fs::path shipped = fs::path(PROPRIO_TEST_MODELS_DIR) / "iiwa14" / "learned";
  const fs::path set = dir_ / "set";
  fs::copy(shipped, set, fs::copy_options::recursive);
  fs::copy_file(set / "svm.yml.gz", set / "point_nn1.yml.gz", fs::copy_options::overwrite_existing);
  auto evaluate = [&]() {
    return runCli("evaluate --all-test --data " + rec_ + " --models " + set.string());
  };
  const auto swapped = evaluate();
  EXPECT_EQ(swapped.code, 2) << swapped.err;
  EXPECT_NE(swapped.err.find("point_nn1.yml.gz: holds a model 'opencv_ml_svm'"), std::string::npos)
      << swapped.err;
  fs::copy_file(shipped / "point_nn1.yml.gz", set / "point_nn1.yml.gz",
                fs::copy_options::overwrite_existing);
  fs::copy_file(shipped / "iso_dtree.yml.gz", set / "svm.yml.gz",
                fs::copy_options::overwrite_existing);
  const auto tree = evaluate();
  EXPECT_EQ(tree.code, 2);
  EXPECT_NE(tree.err.find("svm.yml.gz: holds a model 'opencv_ml_dtree'"), std::string::npos)
      << tree.err;
  fs::copy_file(shipped / "svm.yml.gz", set / "svm.yml.gz", fs::copy_options::overwrite_existing);
  std::string meta = slurp(set / "model.json");
  const size_t at = meta.rfind("\"scale\": [");  // the top-level key, after "hardness"
  ASSERT_NE(at, std::string::npos);
  const size_t num = at + std::string("\"scale\": [").size();
  const size_t end = meta.find_first_of(",]", num);
  meta.replace(num, end - num, "\n    0");
  { std::ofstream(set / "model.json") << meta; }
  const auto zero = evaluate();
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.err.find("model.json: 'scale'[0]"), std::string::npos) << zero.err;
}

// train that fails half-way leaves the existing set as it was.
TEST_F(CliRobustness, AFailedTrainLeavesTheExistingSetWhole) {
  const fs::path shipped = fs::path(PROPRIO_TEST_MODELS_DIR) / "iiwa14" / "learned";
  const fs::path set = dir_ / "set";
  fs::copy(shipped, set, fs::copy_options::recursive);
  const std::string before = slurp(set / "model.json") + slurp(set / "svm.yml.gz");
  // Free motion only: the learners see one class and training stops half-way.
  const std::string free = (dir_ / "free").string();
  ASSERT_EQ(runCli("simulate --scenario free --duration 10 --out " + free).code, 0);
  const auto r = runCli("train --data " + free + " --out " + set.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("at least 2 classes"), std::string::npos) << r.err;
  EXPECT_TRUE(slurp(set / "model.json") + slurp(set / "svm.yml.gz") == before);
  for (const auto& e : fs::directory_iterator(dir_)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "set" || name == "free") << "left over: " << e.path();
  }
  // A directory that is not a model set is not replaced.
  fs::create_directories(dir_ / "mine");
  { std::ofstream(dir_ / "mine" / "notes.txt") << "keep"; }
  const auto mine = runCli("train --data " + rec_ + " --out " + (dir_ / "mine").string());
  EXPECT_EQ(mine.code, 2);
  EXPECT_NE(mine.err.find("not a model set"), std::string::npos) << mine.err;
  EXPECT_EQ(slurp(dir_ / "mine" / "notes.txt"), "keep");
}

}  // namespace
}  // namespace proprio
