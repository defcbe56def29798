#include "io/csv.h"

#include <cmath>
#include <cstdio>

namespace proprio::csv {

void splitLine(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return;
    }
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string printable(std::string_view text) {
  std::string out;
  constexpr size_t kMax = 60;
  for (size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= kMax) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", c);
      out += b;
    }
  }
  return out;
}

std::string Where::str() const {
  return file + ":" + std::to_string(line) + ":" + std::to_string(column) + " (column '" +
         printable(name) + "')";
}

namespace {
std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}
}  // namespace

double parseDouble(std::string_view text, const Where& where) {
  const std::string_view t = trim(text);
  if (t.empty()) throw Error(where.str() + ": empty value where a number is required");
  double v = 0.0;
  const char* first = t.data();
  if (*first == '+') ++first;
  const auto [ptr, ec] = std::from_chars(first, t.data() + t.size(), v);
  if (ec != std::errc() || ptr != t.data() + t.size())
    throw Error(where.str() + ": '" + printable(text) + "' is not a number");
  if (!std::isfinite(v))
    throw Error(where.str() + ": '" + printable(text) + "' is not a finite number");
  return v;
}

long long parseInt(std::string_view text, const Where& where) {
  const std::string_view t = trim(text);
  if (t.empty()) throw Error(where.str() + ": empty value where an integer is required");
  long long v = 0;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec == std::errc() && ptr == t.data() + t.size()) return v;
  // Accept integral values written as floats ("3.0"), as some loggers do.
  double d = 0.0;
  const auto [p2, ec2] = std::from_chars(t.data(), t.data() + t.size(), d);
  if (ec2 == std::errc() && p2 == t.data() + t.size() && std::isfinite(d) && d == std::floor(d) &&
      std::abs(d) < 9e15)
    return static_cast<long long>(d);
  throw Error(where.str() + ": '" + printable(text) + "' is not an integer");
}

std::string formatDouble(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, ec == std::errc() ? ptr : buf);
}

}  // namespace proprio::csv
