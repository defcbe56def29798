// Bag import: any file ends in a recording or a proprio::Error naming the bag — the structure
// check stands between the bytes and rosbag, which trusts the sizes it reads.
#include <cstdint>

#include "bag_io.h"
#include "fuzz_util.h"
#include "proprio/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = proprio::fuzz::scratch() / "input.bag";
  proprio::fuzz::writeFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    proprio::bag::importBag(path.string(), {});
  } catch (const proprio::Error& e) {
    if (std::string(e.what()).find(path.string()) == std::string::npos) __builtin_trap();
  }
  return 0;
}
