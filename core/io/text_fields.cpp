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

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsBlankChar(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlankChar(s.back())) s.remove_suffix(1);
  return s;
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

bool ParseDoubleRaw(std::string_view sv, double* v) {
  // from_chars rejects a leading '+', which some writers emit.
  if (!sv.empty() && sv.front() == '+') sv.remove_prefix(1);
  if (sv.empty()) return false;
  const auto [ptr, ec] = std::from_chars(sv.data(), sv.data() + sv.size(), *v);
  // Out-of-range magnitudes count as numbers (they become inf and are rejected as such).
  if (ec == std::errc::result_out_of_range) {
    *v = std::numeric_limits<double>::infinity();
    return ptr == sv.data() + sv.size();
  }
  return ec == std::errc() && ptr == sv.data() + sv.size();
}

std::string Quote(std::string_view s) {
  constexpr size_t kMax = 40;
  return "'" + (s.size() > kMax ? std::string(s.substr(0, kMax)) + "..." : std::string(s)) + "'";
}

std::string What(std::string_view what, const char* message) { return std::string(what) + message; }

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

TextFile ReadTextFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw DataError(path, 0, "file not found");
  if (std::filesystem::is_directory(path, ec)) {
    throw DataError(path, 0, "is a folder, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DataError(path, 0, "cannot open file for reading");
  TextFile file;
  // One read of the whole file: streaming it through rdbuf() is ten times slower.
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw DataError(path, 0, "cannot determine the file size");
  file.content_.resize(static_cast<size_t>(size));
  in.read(file.content_.data(), size);
  if (in.gcount() != size) throw DataError(path, 0, "read error");
  const std::string_view all(file.content_);
  size_t start = 0;
  while (start < all.size()) {
    size_t end = all.find('\n', start);
    if (end == std::string_view::npos) end = all.size();
    size_t length = end - start;
    if (length > 0 && all[start + length - 1] == '\r') --length;
    file.lines_.emplace_back(start, length);
    start = end + 1;
  }
  return file;
}

void SplitCsv(std::string_view line, std::vector<std::string_view>* out) {
  out->clear();
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out->push_back(Trim(line.substr(start)));
      return;
    }
    out->push_back(Trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

void SplitWhitespace(std::string_view line, std::vector<std::string_view>* out) {
  out->clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlankChar(line[i])) ++i;
    if (i >= line.size()) break;
    size_t j = i;
    while (j < line.size() && !IsBlankChar(line[j])) ++j;
    out->push_back(line.substr(i, j - i));
    i = j;
  }
}

bool IsBlank(std::string_view line) {
  for (char c : line) {
    if (!IsBlankChar(c)) return false;
  }
  return true;
}

bool LooksNumeric(std::string_view field) {
  double v;
  return ParseDoubleRaw(field, &v);
}

double ParseDouble(std::string_view field, const std::string& path, long line,
                   std::string_view what) {
  double v = 0.0;
  const bool number = ParseDoubleRaw(field, &v);
  if (number && std::isfinite(v)) return v;  // the hot path
  if (field.empty()) throw DataError(path, line, What(what, ": empty field"));
  if (number) throw DataError(path, line, What(what, ": is NaN/inf ") + Quote(field));
  throw DataError(path, line, What(what, ": not a number ") + Quote(field));
}

Time_us ParseTime(std::string_view field, TimeUnit unit, const std::string& path, long line,
                  std::string_view what) {
  if (field.empty()) throw DataError(path, line, What(what, ": empty time field"));
  // Exact path: [sign] digits [. digits], no exponent.
  size_t i = 0;
  bool negative = false;
  if (field[i] == '+' || field[i] == '-') negative = field[i++] == '-';
  const size_t int_begin = i;
  while (i < field.size() && IsDigit(field[i])) ++i;
  const size_t int_end = i;
  std::string_view fraction;
  bool exact = int_end > int_begin || (i < field.size() && field[i] == '.');
  if (exact && i < field.size() && field[i] == '.') {
    ++i;
    const size_t frac_begin = i;
    while (i < field.size() && IsDigit(field[i])) ++i;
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
        throw DataError(path, line, What(what, ": time out of range ") + Quote(field));
      }
    }
    const TimeUnit u = Resolve(unit, static_cast<double>(magnitude));
    const int sign = negative ? -1 : 1;
    switch (u) {
      case TimeUnit::kSeconds: {
        if (magnitude > kMaxSeconds) {
          throw DataError(path, line, What(what, ": time out of range ") + Quote(field));
        }
        std::int64_t micro = 0;
        for (size_t k = 0; k < 6; ++k)
          micro = micro * 10 + (k < fraction.size() ? fraction[k] - '0' : 0);
        if (fraction.size() > 6 && fraction[6] >= '5') ++micro;  // round half up on the 7th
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
    throw DataError(path, line, What(what, ": time out of range ") + Quote(field));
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
