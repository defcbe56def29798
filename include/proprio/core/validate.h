// The recording validator behind `proprio validate`: the format of ../shared/DATASET.md and the
// consistency of its ground truth.
#pragma once

#include <string>
#include <vector>

namespace proprio {

struct ValidationReport {
  std::vector<std::string> violations;  ///< each with file and line; empty when valid
  long samples = 0;
  int events = 0;
  bool truncated = false;  ///< more violations than listed
};

/// Loads dir (syntax, types, time order: the first such error ends the check) and then checks
/// the ground truth sample by sample: contact, link, event and labels agree; point, force and s
/// only with contact; s in [0, 1] and consistent with the point and the link on the robot's
/// skeleton; each event a single stretch with start < end and one label set.
/// @param dir the recording's directory
/// @param max_violations at most this many violations are listed
/// @return the violations (empty when valid) and counts
ValidationReport validateRecording(const std::string& dir, size_t max_violations = 50);

struct Recording;
/// The ground truth's checks of validateRecording except the skeleton's (contact, link, event,
/// labels and s agree; each event one stretch): Recording::load runs them, so every command
/// refuses what validate refuses.
/// @param rec the recording
/// @param dir its directory, for messages
/// @throws proprio::Error naming the file, the line and the first violation
void requireConsistent(const Recording& rec, const std::string& dir);

}  // namespace proprio
