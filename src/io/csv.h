// Minimal strict CSV reading for recordings: comma-separated, no quoting, '.' decimal point.
// Every error names the file, the line, the column and the offending text.
#pragma once

#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "proprio/error.h"

namespace proprio::csv {

/// Splits one line at commas (a trailing '\r' is dropped).
void splitLine(std::string_view line, std::vector<std::string_view>& fields);

/// Where a value came from, for error messages: "file:line:column (column 'name')".
struct Where {
  const std::string& file;
  long line;
  int column;  // 1-based field index
  std::string_view name;
  std::string str() const;
};

/// A finite double; throws proprio::Error naming the place otherwise.
double parseDouble(std::string_view text, const Where& where);
/// An integer; throws proprio::Error naming the place otherwise.
long long parseInt(std::string_view text, const Where& where);

/// Text from a file made safe to print: control and non-ASCII bytes as \xNN, cut after 60
/// characters ("...").
std::string printable(std::string_view text);

/// Shortest text that reads back to the same double.
std::string formatDouble(double v);

}  // namespace proprio::csv
