// ROS 2 bag import from an MCAP file: any file ends in a recording or a proprio::Error naming
// it; the reader checks every length, CRC and decompressed size before it trusts one.
#include <cstdint>

#include "fuzz_util.h"
#include "proprio/core/error.h"
#include "rosbag2.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = proprio::fuzz::scratch() / "input.mcap";
  proprio::fuzz::writeFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    proprio::bag2::importBag(path.string(), {});
  } catch (const proprio::Error& e) {
    if (std::string(e.what()).find(path.string()) == std::string::npos) __builtin_trap();
  }
  return 0;
}
