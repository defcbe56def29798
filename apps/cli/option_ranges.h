// The checks of every numeric option, run by CLI11 before a command runs: an option of a library
// struct by the library's own checkOptions (the value in that struct), the CLI's own options by
// their ranges; NaN, Inf or an integer that overflows is refused with the option named.
#pragma once

#include <CLI/CLI.hpp>

namespace proprio::cli {

/// Adds the checks of option_ranges.cpp's tables to every option of `app` and its subcommands
/// that they name.
void addRangeChecks(CLI::App& app);

}  // namespace proprio::cli
