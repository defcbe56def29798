#include "proprio/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "proprio/core/error.h"

namespace proprio {

namespace fs = std::filesystem;

namespace {

constexpr size_t kBufferBytes = 1 << 20;

std::string reason() { return std::strerror(errno); }

// The file a path names once symbolic links are followed (a dangling link: where it points).
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  fs::path r = p;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(r, ec)); ++hops) {
    const fs::path to = fs::read_symlink(r, ec);
    if (ec) break;
    r = to.is_absolute() ? to : r.parent_path() / to;
  }
  return r;
}

}  // namespace

// The descriptors a process reaches through /dev and /proc (/dev/stdout, /proc/self/fd/N) name
// an open file: writing through keeps whatever the shell set up behind them.
// The descriptor a path names in this process (/dev/stdout, /dev/fd/3, /proc/self/fd/3), else -1.
static int ownDescriptor(const std::string& path) {
  if (path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::string p(prefix);
    if (path.rfind(p, 0) == 0 && path.size() > p.size() &&
        path.find_first_not_of("0123456789", p.size()) == std::string::npos)
      return std::atoi(path.c_str() + p.size());
  }
  return -1;
}

static bool isDescriptorPath(const std::string& path) {
  return path.rfind("/dev/", 0) == 0 || path.rfind("/proc/", 0) == 0;
}

AtomicFile::AtomicFile(const std::string& path, Target target) : target_(path) {
  if (path.empty()) throw Error("output path is empty");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // through symbolic links
  if (fs::is_directory(st)) throw Error(path + ": is a directory, not an output file");
  const bool exists = fs::exists(st);
  const bool special = exists && !fs::is_regular_file(st);
  if (special || (exists && isDescriptorPath(path))) {
    const bool writable = fs::is_fifo(st) || fs::is_character_file(st) || !special;
    if (target == Target::kRegular || !writable)
      throw Error(path + ": not a regular file; this output must be written to a regular file");
    through_ = true;
    writing_ = path;
    // This process's own descriptors are written through themselves: a second open of a file
    // behind them would write at its own offset and be overwritten by the process's output.
    const int own = ownDescriptor(path);
    fd_ = own >= 0 ? ::dup(own) : ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd_ < 0) throw Error(path + ": cannot open for writing: " + reason());
    buffer_.reserve(kBufferBytes);
    return;
  }
  const fs::path real = exists ? fs::canonical(path, ec) : resolved(fs::path(path));
  if (real.has_parent_path()) {
    fs::create_directories(real.parent_path(), ec);
    if (ec) throw Error(path + ": cannot create its directory: " + ec.message());
  }
  final_ = real.string();
  std::string tmpl =
      (real.parent_path() / ("." + real.filename().string() + ".tmp.XXXXXX")).string();
  fd_ = ::mkstemp(tmpl.data());
  if (fd_ < 0) throw Error(path + ": cannot create a file beside it: " + reason());
  writing_ = tmpl;
  // A new file gets the usual 0666 & ~umask; a replaced file keeps its mode.
  mode_t mode = 0666;
  struct stat old {};
  if (exists && ::stat(final_.c_str(), &old) == 0) {
    mode = old.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode &= ~mask;
  }
  ::fchmod(fd_, mode);
  buffer_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (!done_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!through_ && !writing_.empty()) ::unlink(writing_.c_str());
  done_ = true;
}

void AtomicFile::flush() {
  const char* p = buffer_.data();
  size_t left = buffer_.size();
  while (left > 0) {
    const ssize_t w = ::write(fd_, p, left);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const std::string why = w < 0 ? reason() : "no progress";
      discard();
      throw Error(target_ + ": write failed: " + why);
    }
    p += w;
    left -= static_cast<size_t>(w);
  }
  buffer_.clear();
}

void AtomicFile::write(std::string_view bytes) {
  if (done_) throw Error(target_ + ": write after the file was closed");
  if (buffer_.size() + bytes.size() > kBufferBytes) {
    flush();
    if (bytes.size() > kBufferBytes) {
      buffer_.assign(bytes.data(), bytes.size());
      flush();
      return;
    }
  }
  buffer_.append(bytes.data(), bytes.size());
}

void AtomicFile::commit() {
  if (done_) throw Error(target_ + ": already closed");
  flush();
  if (through_) {
    const int fd = fd_;
    fd_ = -1;
    done_ = true;
    if (::close(fd) != 0) throw Error(target_ + ": write failed: " + reason());
    return;
  }
  // A writer that wrote the path itself may have written past our descriptor: fsync the file.
  if (::fsync(fd_) != 0 && errno != EINVAL) {
    const std::string why = reason();
    discard();
    throw Error(target_ + ": write failed: " + why);
  }
  if (::close(fd_) != 0) {
    fd_ = -1;
    const std::string why = reason();
    discard();
    throw Error(target_ + ": write failed: " + why);
  }
  fd_ = -1;
  if (::rename(writing_.c_str(), final_.c_str()) != 0) {
    const std::string why = reason();
    discard();
    throw Error(target_ + ": cannot replace: " + why);
  }
  done_ = true;
  // The rename itself is made durable with the directory.
  const fs::path dir = fs::path(final_).has_parent_path() ? fs::path(final_).parent_path() : ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void writeFileAtomically(const std::string& path, std::string_view text) {
  AtomicFile f(path);
  f.write(text);
  f.commit();
}

namespace {
bool sameFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  return fs::weakly_canonical(a, ec).lexically_normal() ==
         fs::weakly_canonical(b, ec).lexically_normal();
}
}  // namespace

void refuseInputAsOutput(const std::string& option, const std::string& output,
                         const std::vector<std::string>& inputs) {
  if (output.empty()) return;
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    std::vector<fs::path> files = {fs::path(in)};
    std::error_code ec;
    if (fs::is_directory(in, ec))
      for (const char* part : {"meta.json", "samples.csv"}) files.push_back(fs::path(in) / part);
    for (const fs::path& f : files)
      if (sameFile(output, f))
        throw Error(option + " " + output + ": is the input " + f.string() +
                    "; writing it would destroy the input (choose another path)");
  }
}

}  // namespace proprio
