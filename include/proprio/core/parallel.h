// The one parallel loop of the library and its programs: long work (simulating, preparing and
// training, fitting, evaluating) runs on every core through it.
#pragma once

#include <cstddef>
#include <functional>

namespace proprio {

/// @return the number of threads parallelFor runs: one per core (at least 1)
std::size_t workerCount();

/// job(i) for every i in [0, count), on min(workerCount(), count) threads, each taking the next
/// i; returns when all are done.
/// @param count how many jobs
/// @param job the work for index i
/// @param progress when given, called after each job that finished with the number finished so
///   far, one call at a time
/// @throws std::exception the first exception a job threw, rethrown once every thread has
///   stopped (the others take no new work after it)
void parallelFor(std::size_t count, const std::function<void(std::size_t)>& job,
                 const std::function<void(std::size_t done)>& progress = {});

}  // namespace proprio
