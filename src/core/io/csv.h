// Strict CSV reading for recordings: comma-separated, '.' decimal point, RFC 4180 quoting within
// a line. Every error names the file, the line, the column and the offending text.
#pragma once

#include <charconv>
#include <string>
#include <string_view>
#include <vector>

#include "proprio/core/error.h"

namespace proprio::csv {

/// Splits one line at commas: a trailing '\r' is dropped, and spaces and tabs around a field; a
/// field in double quotes may hold commas and, doubled (""), quotes (RFC 4180; a quoted line
/// break is not read). The fields are views into `line` or, where quoted, into `scratch`.
/// @param line The line, without its '\n'.
/// @param fields Receives the fields.
/// @param scratch Holds the unquoted text of quoted fields (its old content is dropped).
/// @return nullptr, or what is wrong with field fields.size() + 1 (a quote left open, text after
///         a closing quote).
const char* splitLine(std::string_view line, std::vector<std::string_view>& fields,
                      std::string& scratch);

/// Whether a field of a column that may be empty holds no value: empty, or a word loggers write
/// for none ("nan", "NA", "N/A", "null", "None"; any case).
/// @param field The field as splitLine gives it.
/// @return true for no value.
bool isMissing(std::string_view field);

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
