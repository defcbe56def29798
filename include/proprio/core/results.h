// The results object of ../shared/DATASET.md: rows of {task, method, metric, value, paper}.
#pragma once

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace proprio {

/// A row of the results object: {task, method, metric, value, paper} plus optional extras.
struct ResultRow {
  std::string task, method, metric;
  double value = 0.0;
  std::optional<double> paper;
  std::string scenario;   ///< extra key, written when not empty
  std::optional<long> n;  ///< extra key "n"
  std::string split;      ///< extra key, written when not empty
};

/// Writes the results object {"rows": [...]} (../shared/DATASET.md).
/// @param os where to write
/// @param rows the rows
void writeResults(std::ostream& os, const std::vector<ResultRow>& rows);

}  // namespace proprio
