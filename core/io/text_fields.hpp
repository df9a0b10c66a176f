// Strict field parsing shared by the text readers (csv_io.cpp, sequence.cpp). Every parse
// failure becomes a DataError naming the file and line, so readers stay short and uniform.
#pragma once

#include <string>
#include <vector>

#include "core/types.hpp"

namespace threedro::core::text {

// Unit a time field is written in. kAutoUsNs: microseconds unless |t| > 1e17, then
// nanoseconds (a microsecond epoch time reaches 1e17 only in the year 5138; a nanosecond one
// has been above 1e18 since 2001). kAutoApplanix: as kAutoUsNs, but a value below 1e11 (or one
// with a decimal point and |t| < 1e11) is in seconds.
enum class TimeUnit { kSeconds, kMicroseconds, kNanoseconds, kAutoUsNs, kAutoApplanix };

// One file's lines, without line terminators ("\r\n" accepted). Throws DataError when the file
// is missing or unreadable.
std::vector<std::string> ReadLines(const std::string& path);

// Splits on commas and trims blanks around each field ("a, b" -> {"a", "b"}).
std::vector<std::string> SplitCsv(const std::string& line);
// Splits on runs of blanks (spaces, tabs); leading/trailing blanks give no empty fields.
std::vector<std::string> SplitWhitespace(const std::string& line);

bool IsBlank(const std::string& line);
// True when the field parses completely as a number (finite or not).
bool LooksNumeric(const std::string& field);

// A finite double; otherwise DataError("path:line: <what>: not a number '...'") or "... is
// NaN/inf".
double ParseDouble(const std::string& field, const std::string& path, long line,
                   const std::string& what);

// A time field converted exactly (integers and plain decimals are parsed digit by digit, so no
// precision is lost to double). Nanoseconds go to microseconds by floor division (the exact
// inverse of writing t_us * 1000); seconds and decimal microseconds round to the nearest us.
Time_us ParseTime(const std::string& field, TimeUnit unit, const std::string& path, long line,
                  const std::string& what);

// Formats a double so that parsing it back gives the identical value.
std::string FormatDouble(double v);

}  // namespace threedro::core::text
