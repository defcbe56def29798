// Events read back from a JSON Lines file of docs/guide/formats.md, for the report.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "proprio/core/detector.h"
#include "proprio/localization/localization.h"

namespace proprio::report {

struct FileEvent {
  Event event;
  ContactEstimate estimate;  ///< valid when the line has a point and a force
  std::string hardness, motion, intent;
};

/// The events of `path` by recording: with one recording name every line is its (a line's
/// `recording`, if any, must be that name); with several, each line must name one of them.
/// Throws proprio::Error naming the file, the line and the problem.
std::map<std::string, std::vector<FileEvent>> readEventsFile(
    const std::string& path, const std::vector<std::string>& recordings, int dof);

}  // namespace proprio::report
