// The one writer of every output: nothing half-written, nothing destroyed, every write checked.
#include "proprio/core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "proprio/core/error.h"
#include "support/file_size_limit.h"

namespace proprio {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("proprio_atomic_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Every entry of the folder (temporary files included).
  std::vector<std::string> entries() {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, ReplacesARegularFileWholeAndKeepsItsMode) {
  const fs::path p = dir_ / "out.txt";
  { std::ofstream(p) << "old"; }
  ::chmod(p.c_str(), 0640);
  writeFileAtomically(p.string(), "new text");
  EXPECT_EQ(read(p), "new text");
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u);
  EXPECT_EQ(entries(), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, UncommittedLeavesTheTargetAndNoTemporaryFile) {
  const fs::path p = dir_ / "out.txt";
  { std::ofstream(p) << "old"; }
  {
    AtomicFile f(p.string());
    f.write("half of it");
  }
  EXPECT_EQ(read(p), "old");
  EXPECT_EQ(entries(), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, FollowsASymbolicLinkAndKeepsIt) {
  const fs::path target = dir_ / "real.jsonl", link = dir_ / "link.jsonl";
  { std::ofstream(target) << "old"; }
  fs::create_symlink("real.jsonl", link);
  writeFileAtomically(link.string(), "through the link");
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(read(target), "through the link");
  EXPECT_EQ(entries(), (std::vector<std::string>{"link.jsonl", "real.jsonl"}));
}

TEST_F(AtomicFileTest, WritesThroughAFifo) {
  const fs::path fifo = dir_ / "pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = read(fifo); });
  writeFileAtomically(fifo.string(), "streamed");
  reader.join();
  EXPECT_EQ(got, "streamed");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(entries(), std::vector<std::string>{"pipe"});
}

TEST_F(AtomicFileTest, ADeviceThatFailsIsAnErrorNamingIt) {
  try {
    writeFileAtomically("/dev/full", std::string(4096, 'x'));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: write failed"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
}

TEST_F(AtomicFileTest, RefusesADirectoryAndRegularOnlyTargets) {
  fs::create_directories(dir_ / "d");
  EXPECT_THROW(AtomicFile((dir_ / "d").string()), Error);
  EXPECT_THROW(AtomicFile("/dev/null", AtomicFile::Target::kRegular), Error);
  EXPECT_EQ(entries(), std::vector<std::string>{"d"});
}

// A full disk, as a file size limit: the write fails, the old file stays, no temporary file.
TEST_F(AtomicFileTest, AFailedWriteLeavesTheOldFileAndNoTemporaryFile) {
  const fs::path p = dir_ / "out.txt";
  { std::ofstream(p) << "old"; }
  bool threw = false;
  std::string what;
  {
    test::FileSizeLimit full(1024);
    ASSERT_TRUE(full.ok());
    try {
      writeFileAtomically(p.string(), std::string(1 << 21, 'x'));  // past the 1 MiB buffer too
    } catch (const Error& e) {
      threw = true;
      what = e.what();
    }
  }
  EXPECT_TRUE(threw);
  EXPECT_NE(what.find("write failed"), std::string::npos) << what;
  EXPECT_EQ(read(p), "old");
  EXPECT_EQ(entries(), std::vector<std::string>{"out.txt"});
}

TEST_F(AtomicFileTest, AnOutputThatIsAnInputIsRefused) {
  const fs::path rec = dir_ / "rec";
  fs::create_directories(rec);
  { std::ofstream(rec / "samples.csv") << "t\n"; }
  fs::create_symlink(rec / "samples.csv", dir_ / "alias.csv");
  EXPECT_THROW(refuseInputAsOutput("--events", (rec / "samples.csv").string(), {rec.string()}),
               Error);
  EXPECT_THROW(refuseInputAsOutput("--events", (dir_ / "alias.csv").string(), {rec.string()}),
               Error);
  EXPECT_THROW(refuseInputAsOutput("--out", (dir_ / "rec" / ".." / "rec" / "meta.json").string(),
                                   {rec.string()}),
               Error);
  EXPECT_NO_THROW(refuseInputAsOutput("--events", (rec / "events.jsonl").string(), {rec.string()}));
  EXPECT_NO_THROW(refuseInputAsOutput("--events", "", {rec.string()}));
}

}  // namespace
}  // namespace proprio
