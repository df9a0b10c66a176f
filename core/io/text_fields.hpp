// Strict field parsing shared by the text readers (csv_io.cpp, sequence.cpp). Every parse
// failure becomes a DataError naming the file and line, so readers stay short and uniform.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/types.hpp"

namespace threedro::core::text {

// Unit a time field is written in. kAutoUsNs: microseconds unless |t| > 1e17, then
// nanoseconds (a microsecond epoch time reaches 1e17 only in the year 5138; a nanosecond one
// has been above 1e18 since 2001). kAutoApplanix: as kAutoUsNs, but a value below 1e11 (or one
// with a decimal point and |t| < 1e11) is in seconds.
enum class TimeUnit { kSeconds, kMicroseconds, kNanoseconds, kAutoUsNs, kAutoApplanix };

// A whole text file in memory, split into lines (without "\n" or "\r\n"). Lines are kept as
// offsets, so copies and moves stay valid.
class TextFile {
 public:
  size_t num_lines() const { return lines_.size(); }
  std::string_view line(size_t i) const {
    return std::string_view(content_).substr(lines_[i].first, lines_[i].second);
  }

 private:
  friend TextFile ReadTextFile(const std::string& path);
  std::string content_;
  std::vector<std::pair<size_t, size_t>> lines_;  // (offset, length)
};

// Reads a file in one go. Throws DataError when it is missing or unreadable.
TextFile ReadTextFile(const std::string& path);

// Splits on commas and trims blanks around each field ("a, b" -> {"a", "b"}); `out` is reused.
void SplitCsv(std::string_view line, std::vector<std::string_view>* out);
// Splits on runs of blanks (spaces, tabs); leading/trailing blanks give no empty fields.
void SplitWhitespace(std::string_view line, std::vector<std::string_view>* out);

bool IsBlank(std::string_view line);
// True when the field parses completely as a number (finite or not).
bool LooksNumeric(std::string_view field);

// A finite double; otherwise DataError("path:line: <what>: not a number '...'") or "... is
// NaN/inf".
double ParseDouble(std::string_view field, const std::string& path, long line,
                   std::string_view what);

// A time field converted exactly (integers and plain decimals are parsed digit by digit, so no
// precision is lost to double). Nanoseconds go to microseconds by floor division (the exact
// inverse of writing t_us * 1000); seconds and decimal microseconds round to the nearest us.
Time_us ParseTime(std::string_view field, TimeUnit unit, const std::string& path, long line,
                  std::string_view what);

// Formats a double so that parsing it back gives the identical value.
std::string FormatDouble(double v);

}  // namespace threedro::core::text
