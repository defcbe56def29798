#include "core/io/csv.h"

#include <cmath>
#include <cstdio>

namespace proprio::csv {

namespace {

constexpr bool isBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

// One quoted field from line[i] (the opening quote) to the comma after it or the line's end;
// its text is appended to scratch. Advances i past the field; nullptr or what is wrong.
const char* quotedField(std::string_view line, size_t& i, std::string& scratch) {
  ++i;
  while (true) {
    if (i >= line.size()) return "a quoted field is not closed on its line";
    if (line[i] == '"') {
      if (i + 1 < line.size() && line[i + 1] == '"') {
        scratch += '"';
        i += 2;
        continue;
      }
      ++i;
      break;
    }
    scratch += line[i++];
  }
  while (i < line.size() && isBlank(line[i])) ++i;
  if (i < line.size() && line[i] != ',') return "text after a quoted field's closing quote";
  return nullptr;
}

}  // namespace

const char* splitLine(std::string_view line, std::vector<std::string_view>& fields,
                      std::string& scratch) {
  fields.clear();
  scratch.clear();
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  // Quoted fields' text goes to scratch, never outgrowing this, so views into it stay valid.
  if (line.find('"') != std::string_view::npos) scratch.reserve(line.size());
  size_t i = 0;
  while (true) {
    while (i < line.size() && isBlank(line[i])) ++i;
    if (i < line.size() && line[i] == '"') {
      const size_t from = scratch.size();
      if (const char* why = quotedField(line, i, scratch)) return why;
      fields.emplace_back(scratch.data() + from, scratch.size() - from);
    } else {
      const size_t comma = line.find(',', i);
      fields.push_back(trim(line.substr(i, comma == line.npos ? line.npos : comma - i)));
      i = comma == std::string_view::npos ? line.size() : comma;
    }
    if (i >= line.size()) return nullptr;
    ++i;  // the comma
  }
}

bool isMissing(std::string_view field) {
  auto is = [field](std::string_view word) {  // word in lower case
    if (field.size() != word.size()) return false;
    for (size_t i = 0; i < word.size(); ++i) {
      const char c = field[i];
      if ((c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c) != word[i]) return false;
    }
    return true;
  };
  return field.empty() || is("nan") || is("na") || is("n/a") || is("null") || is("none");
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
