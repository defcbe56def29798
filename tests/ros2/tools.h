// What the ROS 2 tests share to talk to the independent implementations in tests/ros2/js and
// tests/ros2/db3_check.py: running a command for its output, and bytes as hex.
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <string>
#include <vector>

namespace proprio::ros2test {

/// Runs `cmd` through the shell, its stdout and stderr into `out`.
/// @return its exit code, -1 when it did not exit by itself
inline int runCommand(const std::string& cmd, std::string& out) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return -1;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  const int status = ::pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Runs tests/ros2/js/`script` with Node.js (`args` after it).
inline int runNode(const std::string& script, const std::string& args, std::string& out) {
  return runCommand(std::string(PROPRIO_NODEJS) + " " + PROPRIO_SOURCE_DIR + "/tests/ros2/js/" +
                        script + " " + args,
                    out);
}

/// Bytes (any container of char or unsigned char, or a pointer and a size) as lowercase hex.
inline std::string toHex(const unsigned char* p, size_t n) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    s += kDigits[p[i] >> 4];
    s += kDigits[p[i] & 15];
  }
  return s;
}
template <typename Bytes>
std::string toHex(const Bytes& b) {
  return toHex(reinterpret_cast<const unsigned char*>(b.data()), b.size());
}

/// Hex back to bytes.
inline std::vector<unsigned char> fromHex(const std::string& h) {
  std::vector<unsigned char> b(h.size() / 2);
  for (size_t i = 0; i < b.size(); ++i)
    b[i] = static_cast<unsigned char>(std::stoi(h.substr(2 * i, 2), nullptr, 16));
  return b;
}

}  // namespace proprio::ros2test
