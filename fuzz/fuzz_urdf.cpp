// A user's URDF through proprio's preparation of it (src/core/model/urdf.cpp: limits read, visuals
// dropped, meshes and boxes as capsules): any input ends in a prepared model or a
// proprio::Error, never a crash, hang or other exception. Input: the URDF's text; an STL mesh
// after a NUL byte, which the URDF may name as "m.stl". MuJoCo's own importer is not run here
// (its parser is MuJoCo's to fuzz).
#include <tinyxml2.h>

#include <cstdint>

#include "core/model/urdf.h"
#include "fuzz_util.h"
#include "proprio/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [urdf, stl] = proprio::fuzz::splitAtNul(data, size);
  const auto& dir = proprio::fuzz::scratch();
  proprio::fuzz::writeFile(dir / "robot.urdf", urdf);
  proprio::fuzz::writeFile(dir / "m.stl", stl);
  try {
    const proprio::detail::PreparedUrdf p = proprio::detail::prepareUrdf(dir / "robot.urdf");
    // What it prepares must be XML again.
    tinyxml2::XMLDocument doc;
    if (!p.xml.empty() && doc.Parse(p.xml.data(), p.xml.size()) != tinyxml2::XML_SUCCESS)
      __builtin_trap();
  } catch (const proprio::Error&) {
  }
  return 0;
}
