// A user's URDF made ready for MuJoCo's importer and for proprio's geometry: its joint limits
// read (MuJoCo's importer drops velocity and effort), visual elements dropped (proprio draws
// none, and their meshes would have to be found), and every collision element proprio cannot
// use — a mesh, a box — replaced by a capsule (a cylinder and two spheres, as proprio's own
// URDFs write one): fitted to the mesh's vertices where its STL file is found, along the link's
// segment where it is not. A moving link without collision geometry gets the segment's capsule,
// a prismatic joint (a hand's fingers) is held fixed at 0, and so is a moving joint off the
// arm's chain (the chain of most moving joints from the root). Each change is said in `notes`.
// Not installed.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace proprio::detail {

/// A joint's <limit velocity effort>, where the file gives them.
struct UrdfLimits {
  std::optional<double> velocity, effort;
};

/// What prepareUrdf() made of a file.
struct PreparedUrdf {
  std::string xml;  ///< the URDF for MuJoCo; empty where the file serves as it is
  std::map<std::string, UrdfLimits> limits;  ///< by joint name
  std::vector<std::string> notes;            ///< each geometry proprio put in the file's place
};

/// Radius of the capsule along a link's segment where no mesh gives one, m.
inline constexpr double kSegmentCapsuleRadius = 0.05;

/// Reads a URDF and prepares it (above). Mesh files are looked for as the URDF's own tools do:
/// `package://PKG/...` under each directory of ROS_PACKAGE_PATH and in the URDF's ancestors (a
/// directory named PKG, or one holding PKG), `file://` and absolute paths as they are, other
/// paths from the URDF's directory.
/// @param file the URDF
/// @return the prepared model text, the limits and the notes
/// @throws proprio::Error naming the file and line of malformed XML, a missing <robot>, or a
///         number that does not read (a limit, an origin, a mesh's scale, a box's size)
PreparedUrdf prepareUrdf(const std::filesystem::path& file);

}  // namespace proprio::detail
