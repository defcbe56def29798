// Calibration files: any text ends in a Calibration for the model or a proprio::Error; what
// loads has a full, finite, bounded parameter vector.
#include <cmath>
#include <cstdint>
#include <string>

#include "proprio/core/calibration.h"
#include "proprio/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const proprio::RobotModel model = proprio::RobotModel::load("iiwa14");
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const proprio::Calibration c = proprio::Calibration::fromJson(text, "fuzz.json", model);
    if (c.parameters.size() != proprio::Calibration::parameterCount(model.dof())) __builtin_trap();
    for (Eigen::Index i = 0; i < c.parameters.size(); ++i)
      if (!std::isfinite(c.parameters[i]) || std::abs(c.parameters[i]) > 1e4) __builtin_trap();
  } catch (const proprio::Error&) {
  }
  return 0;
}
