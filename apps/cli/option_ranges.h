// The ranges of every numeric option, in one table, checked by CLI11 before a command runs: a
// value out of range, NaN, Inf or an integer that overflows is refused with the option named.
#pragma once

#include <CLI/CLI.hpp>

namespace proprio::cli {

/// Adds the range checks of the table in option_ranges.cpp to every option of `app` and its
/// subcommands that the table names.
void addRangeChecks(CLI::App& app);

}  // namespace proprio::cli
