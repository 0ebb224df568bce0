#pragma once
// CLI11 validators for numeric options that refuse NaN and infinity (CLI11's own Range lets NaN
// through, as every comparison with it is false) and print their bounds compactly ("in (0, 100]",
// not DBL_MAX's 309 digits).
#include <CLI/CLI.hpp>
#include <string>

namespace cloudcurves::cli {

// A finite number in [min, max]; with `open_min`, in (min, max].
CLI::Validator number_in(double min, double max, bool open_min = false);
// A finite number > 0 / >= 0.
CLI::Validator positive_number();
CLI::Validator non_negative_number();
// Any finite number (for options whose range the library checks).
CLI::Validator finite_number();
// Decimal digits only: an unsigned integer, so that "-1" is refused instead of wrapping to 2^64-1.
CLI::Validator unsigned_integer();

}  // namespace cloudcurves::cli
