// The one check behind every options struct's checkOptions: a field's value against its rule,
// refused with the field's name, the rule and the value (proprio::Error).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "proprio/core/error.h"

namespace proprio::detail {

/// A value in print, as the CLI's range checks show it (%g: "nan", "inf", "-5").
inline std::string shown(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

/// Requires lo <= v <= hi (lo < v with lo_open), v finite.
/// @param owner the options' owner, first in the message ("localizer", "simulate")
/// @param field the field's name as in the header
/// @param v its value
/// @param lo the least value allowed
/// @param hi the largest value allowed
/// @param lo_open true: lo itself is refused
/// @throws proprio::Error "<owner> option <field> must be ..., got <v>"
inline void requireIn(const char* owner, const std::string& field, double v, double lo, double hi,
                      bool lo_open = false) {
  if (std::isfinite(v) && v >= lo && v <= hi && !(lo_open && v == lo)) return;
  std::string rule = "finite and ";
  if (std::isfinite(hi))
    rule += std::string("in ") + (lo_open ? "(" : "[") + shown(lo) + ", " + shown(hi) + "]";
  else
    rule += (lo_open ? "> " : ">= ") + shown(lo);
  throw Error(std::string(owner) + " option " + field + " must be " + rule + ", got " + shown(v));
}

/// Requires a finite v >= 0.
inline void requireNonNegative(const char* owner, const std::string& field, double v) {
  requireIn(owner, field, v, 0.0, HUGE_VAL);
}

/// Requires a finite v > 0.
inline void requirePositive(const char* owner, const std::string& field, double v) {
  requireIn(owner, field, v, 0.0, HUGE_VAL, true);
}

}  // namespace proprio::detail
