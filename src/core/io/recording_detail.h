// The recording loader without the ground truth's consistency checks, for the validator (which
// reports every violation instead of the first).
#pragma once

#include <functional>
#include <string>

#include "proprio/core/recording.h"

namespace proprio::detail {

/// meta.json and samples.csv read and checked as files (syntax, types, time order), the
/// ground truth not cross-checked.
Recording loadRecordingFiles(const std::string& dir, const std::function<void(double)>& progress);

}  // namespace proprio::detail
