// MuJoCo keeps the last model its XML parser loaded for mj_saveLastXML, one per process: a
// load and the save that follows it must not be interleaved with another thread's load.
#pragma once

#include <mutex>

namespace proprio::detail {

/// @return the lock every mj_loadXML of proprio holds (and mj_saveLastXML after its load)
std::mutex& mujocoXmlMutex();

}  // namespace proprio::detail
