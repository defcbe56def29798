// MuJoCo keeps the last model its XML parser loaded for mj_saveLastXML, one per process: a
// load and the save that follows it must not be interleaved with another thread's load.
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <mutex>
#include <string>

namespace proprio::detail {

/// @return the lock every mj_loadXML of proprio holds (and mj_saveLastXML after its load)
std::mutex& mujocoXmlMutex();

/// mj_loadXML under mujocoXmlMutex().
/// @param file the model file (in vfs when given)
/// @param vfs MuJoCo's virtual file system, or null
/// @param error MuJoCo's message when it fails
/// @param error_size its capacity
/// @return the model (the caller deletes it), or null
mjModel* loadXml(const char* file, const mjVFS* vfs, char* error, int error_size);

/// mj_loadXML of a robot model file, or of `text` in its place (a URDF prepared by
/// prepareUrdf(), model/urdf.h) as a virtual file of the same name. The caller holds
/// mujocoXmlMutex(), so that an mj_saveLastXML after it saves this model.
/// @param file the model file
/// @param text what to load in its place; empty: the file itself
/// @param error MuJoCo's message when it fails
/// @param error_size its capacity
/// @return the model (the caller deletes it), or null
mjModel* loadModelFileLocked(const std::filesystem::path& file, const std::string& text,
                             char* error, int error_size);

}  // namespace proprio::detail
