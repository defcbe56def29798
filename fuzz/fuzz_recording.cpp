// The recording loader (meta.json + samples.csv): any input ends in a Recording or a
// proprio::Error, never a crash, hang or other exception. Input: meta.json, a NUL byte,
// samples.csv.
#include <cstdint>

#include "fuzz_util.h"
#include "proprio/core/error.h"
#include "proprio/core/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [meta, csv] = proprio::fuzz::splitAtNul(data, size);
  const auto& dir = proprio::fuzz::scratch();
  proprio::fuzz::writeFile(dir / "meta.json", meta);
  proprio::fuzz::writeFile(dir / "samples.csv", csv);
  try {
    const proprio::Recording rec = proprio::Recording::load(dir.string());
    // What loads must satisfy the loader's own promises.
    if (rec.samples.empty() || rec.traj.size() != rec.samples.size()) __builtin_trap();
    for (std::size_t i = 1; i < rec.samples.size(); ++i)
      if (!(rec.samples[i].t > rec.samples[i - 1].t)) __builtin_trap();
  } catch (const proprio::Error&) {
  }
  return 0;
}
