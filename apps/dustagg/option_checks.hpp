// Checks of whole-number options with messages that name the allowed range in words (CLI11's own
// checks print the range of the type, hundreds of digits long).
#pragma once

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdlib>
#include <string>

namespace dustagg::app {

// A whole number >= minimum, written without sign tricks ("-1" is not a huge unsigned number).
inline CLI::Validator whole_number_from(long long minimum) {
  const std::string description = minimum == 0 ? "a whole number >= 0" : "a whole number >= " + std::to_string(minimum);
  return CLI::Validator(
      [minimum, description](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const long long value = std::strtoll(text.c_str(), &end, 10);
        if (text.empty() || *end != '\0' || errno == ERANGE || value < minimum)
          return "must be " + description + ", got '" + text + "'";
        return {};
      },
      description);
}

inline const CLI::Validator positive_whole_number = whole_number_from(1);
inline const CLI::Validator non_negative_whole_number = whole_number_from(0);

}  // namespace dustagg::app
