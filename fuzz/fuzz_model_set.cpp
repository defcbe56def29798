// A model set's model.json: any text ends in checked metadata or a proprio::Error naming the
// file; what passes has scalers of the right length with finite, non-zero scales.
#include <cmath>
#include <cstdint>

#include "fuzz_util.h"
#include "learn/model_set.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const proprio::RobotModel model = proprio::RobotModel::load("iiwa14");
  const auto& dir = proprio::fuzz::scratch();
  proprio::fuzz::writeFile(dir / "model.json",
                           std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const nlohmann::json meta = proprio::learn::readModelSet(dir.string(), model);
    const auto scale = meta.at("scale").get<std::vector<double>>();
    if (scale.size() != static_cast<size_t>(2 * model.dof() + 1)) __builtin_trap();
    for (double s : scale)
      if (!std::isfinite(s) || s == 0.0) __builtin_trap();
  } catch (const proprio::Error&) {
  }
  return 0;
}
