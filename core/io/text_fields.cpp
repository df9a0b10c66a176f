#include "core/io/text_fields.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.hpp"

namespace threedro::core::text {
namespace {

bool IsBlankChar(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && IsBlankChar(s[b])) ++b;
  while (e > b && IsBlankChar(s[e - 1])) --e;
  return s.substr(b, e - b);
}

// from_chars rejects a leading '+', which some writers emit.
std::string_view StripPlus(const std::string& s) {
  std::string_view v(s);
  if (!v.empty() && v.front() == '+') v.remove_prefix(1);
  return v;
}

bool ParseDoubleRaw(const std::string& s, double* v) {
  const std::string_view sv = StripPlus(s);
  if (sv.empty()) return false;
  const auto [ptr, ec] = std::from_chars(sv.data(), sv.data() + sv.size(), *v);
  // Out-of-range magnitudes count as numbers (they become inf and are rejected as such).
  if (ec == std::errc::result_out_of_range) {
    *v = std::numeric_limits<double>::infinity();
    return ptr == sv.data() + sv.size();
  }
  return ec == std::errc() && ptr == sv.data() + sv.size();
}

std::string Quote(const std::string& s) {
  constexpr size_t kMax = 40;
  return "'" + (s.size() > kMax ? s.substr(0, kMax) + "..." : s) + "'";
}

constexpr double kNanosecondThreshold = 1e17;
constexpr double kSecondsThreshold = 1e11;
constexpr std::int64_t kMaxSeconds = 9'000'000'000'000LL;  // keeps seconds * 1e6 in int64

TimeUnit Resolve(TimeUnit unit, double magnitude) {
  if (unit == TimeUnit::kAutoApplanix) {
    if (magnitude < kSecondsThreshold) return TimeUnit::kSeconds;
    unit = TimeUnit::kAutoUsNs;
  }
  if (unit == TimeUnit::kAutoUsNs) {
    return magnitude > kNanosecondThreshold ? TimeUnit::kNanoseconds : TimeUnit::kMicroseconds;
  }
  return unit;
}

std::int64_t FloorDiv(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

}  // namespace

std::vector<std::string> ReadLines(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw DataError(path, 0, "file not found");
  if (std::filesystem::is_directory(path, ec)) {
    throw DataError(path, 0, "is a folder, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(path, 0, "cannot open file for reading");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    line.clear();
  }
  if (in.bad()) throw DataError(path, 0, "read error");
  return lines;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(
        Trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::vector<std::string> SplitWhitespace(const std::string& line) {
  std::vector<std::string> fields;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlankChar(line[i])) ++i;
    if (i >= line.size()) break;
    size_t j = i;
    while (j < line.size() && !IsBlankChar(line[j])) ++j;
    fields.push_back(line.substr(i, j - i));
    i = j;
  }
  return fields;
}

bool IsBlank(const std::string& line) {
  for (char c : line) {
    if (!IsBlankChar(c)) return false;
  }
  return true;
}

bool LooksNumeric(const std::string& field) {
  double v;
  return ParseDoubleRaw(field, &v);
}

double ParseDouble(const std::string& field, const std::string& path, long line,
                   const std::string& what) {
  if (field.empty()) throw DataError(path, line, what + ": empty field");
  double v;
  if (!ParseDoubleRaw(field, &v)) {
    throw DataError(path, line, what + ": not a number " + Quote(field));
  }
  if (!std::isfinite(v)) throw DataError(path, line, what + ": is NaN/inf " + Quote(field));
  return v;
}

Time_us ParseTime(const std::string& field, TimeUnit unit, const std::string& path, long line,
                  const std::string& what) {
  if (field.empty()) throw DataError(path, line, what + ": empty time field");
  // Exact path: [sign] digits [. digits], no exponent.
  size_t i = 0;
  bool negative = false;
  if (field[i] == '+' || field[i] == '-') negative = field[i++] == '-';
  const size_t int_begin = i;
  while (i < field.size() && std::isdigit(static_cast<unsigned char>(field[i]))) ++i;
  const size_t int_end = i;
  std::string fraction;
  bool exact = int_end > int_begin || (i < field.size() && field[i] == '.');
  if (exact && i < field.size() && field[i] == '.') {
    ++i;
    const size_t frac_begin = i;
    while (i < field.size() && std::isdigit(static_cast<unsigned char>(field[i]))) ++i;
    fraction = field.substr(frac_begin, i - frac_begin);
    if (int_end == int_begin && fraction.empty()) exact = false;
  }
  if (i != field.size()) exact = false;

  if (exact) {
    std::int64_t magnitude = 0;
    if (int_end > int_begin) {
      const auto [ptr, ec] =
          std::from_chars(field.data() + int_begin, field.data() + int_end, magnitude);
      if (ec != std::errc() || ptr != field.data() + int_end) {
        throw DataError(path, line, what + ": time out of range " + Quote(field));
      }
    }
    const TimeUnit u = Resolve(unit, static_cast<double>(magnitude));
    const int sign = negative ? -1 : 1;
    switch (u) {
      case TimeUnit::kSeconds: {
        if (magnitude > kMaxSeconds) {
          throw DataError(path, line, what + ": time out of range " + Quote(field));
        }
        std::string digits = fraction.substr(0, 7);
        digits.resize(7, '0');
        std::int64_t micro = std::stoll(digits.substr(0, 6));
        if (digits[6] >= '5') ++micro;  // round half up on the seventh decimal
        return sign * (magnitude * 1'000'000 + micro);
      }
      case TimeUnit::kMicroseconds: {
        const std::int64_t round_up = (!fraction.empty() && fraction[0] >= '5') ? 1 : 0;
        return sign * (magnitude + round_up);
      }
      default:  // nanoseconds: floor, the fraction of a nanosecond cannot change it
        return FloorDiv(negative ? -magnitude : magnitude, 1000);
    }
  }

  const double v = ParseDouble(field, path, line, what);
  const TimeUnit u = Resolve(unit, std::abs(v));
  double us = u == TimeUnit::kSeconds ? v * 1e6 : u == TimeUnit::kMicroseconds ? v : v / 1000.0;
  us = u == TimeUnit::kNanoseconds ? std::floor(us) : std::round(us);
  if (!(std::abs(us) < 9.2e18)) {
    throw DataError(path, line, what + ": time out of range " + Quote(field));
  }
  return static_cast<Time_us>(us);
}

std::string FormatDouble(double v) {
  char buf[64];
  // Shortest representation that parses back to the identical double.
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  if (ec != std::errc()) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  }
  return std::string(buf, ptr);
}

}  // namespace threedro::core::text
