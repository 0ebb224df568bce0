#include "number_checks.h"

#include <cloudcurves/core/format.h>

#include <cmath>
#include <cstdio>

namespace cloudcurves::cli {

namespace {


CLI::Validator finite_check(const std::string& description, double min, double max, bool open_min) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v)) return text + " is not a number";  // as CLI11 converts it
        if (!std::isfinite(v)) return text + " is not a finite number";
        const bool low = open_min ? !(v > min) : !(v >= min);
        if (low || v > max) return text + " is outside " + description;
        return {};
      },
      description);
}

}  // namespace

CLI::Validator number_in(double min, double max, bool open_min) {
  return finite_check((open_min ? "(" : "[") + format_number(min) + ", " + format_number(max) + "]", min, max, open_min);
}

CLI::Validator positive_number() { return finite_check("(0, inf)", 0, HUGE_VAL, true); }

CLI::Validator non_negative_number() { return finite_check("[0, inf)", 0, HUGE_VAL, false); }

CLI::Validator finite_number() { return finite_check("(-inf, inf)", -HUGE_VAL, HUGE_VAL, false); }

CLI::Validator unsigned_integer() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos)
          return text + " is not an unsigned integer (digits only)";
        return {};
      },
      "UINT");
}

}  // namespace cloudcurves::cli
