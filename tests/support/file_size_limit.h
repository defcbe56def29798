// A full disk, as the tests make one: a file size limit for this process while the guard lives
// (SIGXFSZ ignored, so a write past it fails with EFBIG instead of killing the process).
#pragma once

#include <sys/resource.h>

#include <csignal>
#include <cstddef>

namespace proprio::test {

class FileSizeLimit {
 public:
  explicit FileSizeLimit(std::size_t bytes) : previous_(std::signal(SIGXFSZ, SIG_IGN)) {
    ::getrlimit(RLIMIT_FSIZE, &old_);
    struct rlimit small = old_;
    small.rlim_cur = bytes;
    ok_ = ::setrlimit(RLIMIT_FSIZE, &small) == 0;
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, previous_);
  }
  FileSizeLimit(const FileSizeLimit&) = delete;
  FileSizeLimit& operator=(const FileSizeLimit&) = delete;
  /// Whether the limit is in force.
  bool ok() const { return ok_; }

 private:
  void (*previous_)(int);
  struct rlimit old_ {};
  bool ok_ = false;
};

}  // namespace proprio::test
