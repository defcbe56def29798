// Bag import: any file ends in a recording or a proprio::Error naming the bag — the structure
// check stands between the bytes and rosbag, which trusts the sizes it reads.
#include <dlfcn.h>

#include <cstdint>
#include <cstdio>

#include "bag_io.h"
#include "fuzz_util.h"
#include "proprio/core/error.h"

// rosbag loads its encryption plugins (class_loader's dlopen) at every Bag::open and unloads
// them after; each load runs their static initialisers again, and those register exit handlers
// that stay allocated, so every input would end with more mallocs than frees and libFuzzer
// would run a leak check after each one (four fifths of the time). Loaded once here for the
// process (RTLD_NODELETE), they are initialised once.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
#ifdef PROPRIO_ROSBAG_PLUGINS
  if (!dlopen(PROPRIO_ROSBAG_PLUGINS, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE))
    std::fprintf(stderr, "fuzz_bag: %s not kept loaded: %s\n", PROPRIO_ROSBAG_PLUGINS, dlerror());
#endif
  return 0;
}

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
