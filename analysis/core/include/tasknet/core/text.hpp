#pragma once
// Number formatting and parsing shared by every reader and writer, so a value read back from a
// file TaskNet wrote is the same double.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tasknet {

// Shortest decimal text that reads back as exactly the same double ("0.1", "1e-06", "3").
std::string format_double(double value);

// Strict parses of a whole token (no trailing characters, no leading '+').
std::optional<double> parse_double(std::string_view text);
std::optional<long long> parse_integer(std::string_view text);
// Decimal digits only, 0 .. 2^64 − 1 (a seed): no sign, nothing that wraps around.
std::optional<std::uint64_t> parse_unsigned(std::string_view text);

// A command-line check (a CLI11 Validator, given as the template argument so that this header
// needs no CLI11) refusing anything parse_unsigned refuses: "--seed: error: must be …".
template <class Validator>
Validator unsigned_check(const std::string& what) {
  return Validator(
      [what](std::string& text) -> std::string {
        if (parse_unsigned(text)) return {};
        return "error: must be " + what + ", a whole number from 0 to 18446744073709551615; not '" +
               text + "'";
      },
      "", "");
}

// A command-line check of a time in seconds: a finite number in (0, max] ([0, max] with
// `zero`) — a timeout of 1e308 s or nan would overflow the clock it is added to.
template <class Validator>
Validator seconds_check(double max, bool zero = false) {
  return Validator(
      [max, zero](std::string& text) -> std::string {
        const std::optional<double> v = parse_double(text);
        if (v && (zero ? *v >= 0 : *v > 0) && *v <= max) return {};
        return "error: must be a number of seconds " + std::string(zero ? "from 0" : "above 0") +
               " to " + format_double(max) + "; not '" + text + "'";
      },
      "", "");
}

std::string_view trim(std::string_view text);

// The text with every control byte shown as \xNN, for quoting user input in a message.
std::string printable(std::string_view text);

// Levenshtein distance, for "did you mean".
std::size_t edit_distance(std::string_view a, std::string_view b);
// The candidate closest to `name` within one edit per three characters (at least one, fewer than
// the name's length), or empty: for " (did you mean X?)".
std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates);

}  // namespace tasknet
