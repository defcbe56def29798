// A model set's model.json: any text ends in checked metadata or a proprio::Error naming the
// file; what passes has scalers of the right length with finite, non-zero scales.
#include <cmath>
#include <cstdint>

#include "fuzz_util.h"
#include "learned/model_set.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const proprio::RobotModel model = proprio::RobotModel::load("iiwa14");
  const auto& dir = proprio::fuzz::scratch();
  proprio::fuzz::writeFile(dir / "model.json",
                           std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const auto meta = proprio::learn::ModelSetMeta::read(dir.string(), model);
    if (meta.scale.size() != static_cast<size_t>(2 * model.dof() + 1)) __builtin_trap();
    for (float s : meta.scale)
      if (!std::isfinite(s) || s == 0.0f) __builtin_trap();
    // What is read writes back and reads again as the same metadata.
    const auto again = proprio::learn::ModelSetMeta::fromJson(meta.toJson(), "again", model);
    if (again.toJson() != meta.toJson()) __builtin_trap();
  } catch (const proprio::Error&) {
  }
  return 0;
}
